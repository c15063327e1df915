#!/usr/bin/python3
"""Writes the atlas-sized benchmark phantom: a brain-sized volume (default 318 x 388 x 310 voxels,
38 M voxels, spacing 1 mm, the size of the brain atlas in issue 10) holding an ellipsoid split
into LABELS parcels (default 140, labels 1..LABELS, background 0). The parcels are the Voronoi
cells of seeds spread through the ellipsoid, with their boundaries bent by a smooth random
displacement (a sum of a few sines), so that interfaces are curved and junctions are irregular
as in a real parcellation. Written as an uncompressed MetaImage (.mha), little-endian uint8.
    make_atlas_phantom.py OUT.mha [LABELS] [NX NY NZ] [SEED]
"""
import sys

import numpy as np
from scipy.spatial import cKDTree

from make_phantom import write_mha  # the same uncompressed .mha writer as the ball phantom


def atlas(nx, ny, nz, labels, seed):
    rng = np.random.default_rng(seed)
    centre = np.array([(nx - 1) / 2.0, (ny - 1) / 2.0, (nz - 1) / 2.0])
    radii = 0.46 * np.array([nx, ny, nz], dtype=float)
    # Seeds uniformly inside the ellipsoid (rejection sampling).
    pts = []
    while len(pts) < labels:
        p = rng.uniform(-1.0, 1.0, size=3)
        if p @ p <= 0.95:
            pts.append(centre + p * radii)
    tree = cKDTree(np.array(pts))
    out = np.zeros((nz, ny, nx), dtype=np.uint8)
    x = np.arange(nx, dtype=np.float32)
    y = np.arange(ny, dtype=np.float32)
    waves = [(rng.normal(size=3) / 25.0, rng.uniform(0, 2 * np.pi), 4.0) for _ in range(3)]
    for k in range(nz):
        yy, xx = np.meshgrid(y, x, indexing="ij")
        zz = np.full_like(xx, k)
        q = np.stack([xx, yy, zz], axis=-1).reshape(-1, 3)
        r = (q - centre) / radii
        inside = (r * r).sum(axis=1) <= 1.0
        # A smooth displacement field bends the Voronoi walls.
        disp = np.zeros_like(q)
        for axis, (w, phase, amp) in enumerate(waves):
            disp[:, axis] = amp * np.sin(q @ w + phase)
        _, idx = tree.query(q[inside] + disp[inside], workers=2)
        sl = np.zeros(q.shape[0], dtype=np.uint8)
        sl[inside] = (idx + 1).astype(np.uint8)
        out[k] = sl.reshape(ny, nx)
    return out


if __name__ == "__main__":
    out_path = sys.argv[1]
    n_labels = int(sys.argv[2]) if len(sys.argv) > 2 else 140
    if not 1 <= n_labels <= 255:
        sys.exit("make_atlas_phantom.py: LABELS must be 1..255 (uint8)")
    dims = [int(v) for v in sys.argv[3:6]] if len(sys.argv) > 5 else [318, 388, 310]
    seed = int(sys.argv[6]) if len(sys.argv) > 6 else 1
    write_mha(out_path, atlas(*dims, n_labels, seed))
