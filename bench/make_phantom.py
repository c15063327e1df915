#!/usr/bin/python3
"""Writes the benchmark phantom: an N^3 uint8 volume holding a ball (radius 0.45 N) cut by three
oblique planes into 8 labels (1..8), background 0, spacing 1 mm, as an uncompressed MetaImage
(.mha). The same file feeds labelmesh and the VTK anchors in bench/compare.sh.
    make_phantom.py N OUT.mha
"""
import sys

import numpy as np


def phantom(n):
    c = (n - 1) / 2.0
    z, y, x = np.meshgrid(*(np.arange(n, dtype=np.float32) - c,) * 3, indexing="ij")
    inside = x * x + y * y + z * z <= (0.45 * n) ** 2
    label = np.ones((n, n, n), dtype=np.uint8)
    # Oblique planes through points off the centre, so no cut is axis-aligned or symmetric.
    planes = [((0.8, 0.5, 0.33), 0.05), ((-0.3, 0.9, 0.31), -0.07), ((0.4, -0.2, 0.89), 0.11)]
    for bit, (nrm, off) in enumerate(planes):
        a = np.array(nrm, dtype=np.float32)
        a /= np.linalg.norm(a)
        side = a[0] * x + a[1] * y + a[2] * z > off * n
        label += (side.astype(np.uint8) << bit)
    label[~inside] = 0
    return label


def write_mha(path, vol):
    nz, ny, nx = vol.shape
    header = (
        "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
        "CompressedData = False\nTransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = 0 0 0\n"
        "CenterOfRotation = 0 0 0\nElementSpacing = 1 1 1\n"
        f"DimSize = {nx} {ny} {nz}\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n"
    )
    with open(path, "wb") as f:
        f.write(header.encode())
        f.write(np.ascontiguousarray(vol).tobytes())


if __name__ == "__main__":
    n = int(sys.argv[1])
    write_mha(sys.argv[2], phantom(n))
