#!/usr/bin/python3
# What moving surface vertices along the surface would do to the worst tets of an output folder
# (tets.vtu + surface.vtp): an analysis for issue 9, not a pipeline stage, and nothing is written.
#
# The tets that stay bad after the sliver pass nearly all have all four vertices on the surface
# (report.json quality.bad_tets: "2 faces on the surface"), so no interior change can help them.
# This probe moves, one at a time, each free vertex of a bad tet (min dihedral < 10 or max > 165
# degrees): a patch vertex (node class 0 or 1) towards a point of one of its surface triangles
# (a corner, an edge mid-point, the centroid; steps of 5-45%), so that it stays on the surface as
# it was; with --curves also a junction vertex (class 2 or 3, two curve neighbours) along one of
# its two curve edges. A move is kept when every tet around the vertex keeps its orientation, no
# surface triangle around it gets a smallest angle under min(15 degrees, what it had), and the
# worst of (smallest dihedral, 180 - largest) over its tets rises. Four rounds. It prints the
# dihedral figures per round and the largest change of a label's tet volume.
# In floating point (numpy), for measuring only: a stage would use exact orientation tests.
# --interior-only leaves the vertices on the background (label 0) where they are: elsewhere the
# tets fill a ball around a vertex, so tets that keep their orientation prove that the moved
# triangles meet nothing.
#   /usr/bin/python3 bench/probe_surface_moves.py OUT_DIR [--curves] [--interior-only]
import collections
import itertools
import sys

import meshio
import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

out_dir = sys.argv[1]
allowed = {0, 1, 2, 3} if '--curves' in sys.argv[2:] else {0, 1}
mesh = meshio.read(out_dir + '/tets.vtu')
P = mesh.points.astype(float).copy()
T = mesh.cells_dict['tetra']
labels = next(v['tetra'] for v in mesh.cell_data_dict.values() if 'tetra' in v)
reader = vtk.vtkXMLPolyDataReader()
reader.SetFileName(out_dir + '/surface.vtp')
reader.Update()
poly = reader.GetOutput()
surface_points = vtk_to_numpy(poly.GetPoints().GetData()).astype(float)
surface_tris = vtk_to_numpy(poly.GetPolys().GetData()).reshape(-1, 4)[:, 1:]
node_class = vtk_to_numpy(poly.GetPointData().GetArray('node_class'))
tri_labels = vtk_to_numpy(poly.GetCellData().GetArray('labels')).reshape(-1, 2)
# Surface points are tet points with the same coordinates (the tets conform to the surface).
index = {tuple(p): i for i, p in enumerate(P)}
to_tet = np.array([index[tuple(p)] for p in surface_points])
cls = np.full(len(P), -1)
cls[to_tet] = node_class
if '--interior-only' in sys.argv[2:]:
    # Only vertices with tets all around them (no triangle of theirs on the background, label 0).
    for t, l in zip(to_tet[surface_tris], tri_labels):
        if 0 in l:
            cls[t] = -1
tris = to_tet[surface_tris]
tets_of = collections.defaultdict(list)
for i, t in enumerate(T):
    for v in t:
        tets_of[v].append(i)
tris_of = collections.defaultdict(list)
for i, t in enumerate(tris):
    for v in t:
        tris_of[v].append(i)
edge_count = collections.Counter()
for t in tris:
    for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
        edge_count[(min(a, b), max(a, b))] += 1
curve_neighbours = collections.defaultdict(set)
for (a, b), n in edge_count.items():
    if n >= 3:
        curve_neighbours[a].add(b)
        curve_neighbours[b].add(a)


def dihedrals(x):  # (n, 4, 3) -> (n, 6), degrees
    out = []
    for i, j in itertools.combinations(range(4), 2):
        k, l = [q for q in range(4) if q not in (i, j)]
        e = x[:, j] - x[:, i]
        e /= np.linalg.norm(e, axis=1)[:, None]
        u = x[:, k] - x[:, i]
        u -= e * (u * e).sum(1)[:, None]
        w = x[:, l] - x[:, i]
        w -= e * (w * e).sum(1)[:, None]
        c = (u * w).sum(1) / np.linalg.norm(u, axis=1) / np.linalg.norm(w, axis=1)
        out.append(np.degrees(np.arccos(np.clip(c, -1, 1))))
    return np.stack(out, 1)


def volumes(x):
    return np.einsum('ij,ij->i', x[:, 1] - x[:, 0], np.cross(x[:, 2] - x[:, 0], x[:, 3] - x[:, 0])) / 6


def smallest_angle(x):  # (n, 3, 3) -> (n,), degrees
    angles = []
    for i in range(3):
        u = x[:, (i + 1) % 3] - x[:, i]
        w = x[:, (i + 2) % 3] - x[:, i]
        c = (u * w).sum(1) / np.linalg.norm(u, axis=1) / np.linalg.norm(w, axis=1)
        angles.append(np.degrees(np.arccos(np.clip(c, -1, 1))))
    return np.min(np.stack(angles, 1), 1)


def worst(dh):
    return np.minimum(dh.min(1), 180 - dh.max(1))


def show(tag):
    dh = dihedrals(P[T])
    lo, hi = dh.min(1), dh.max(1)
    print(f'{tag}: min {lo.min():.2f} max {hi.max():.2f} under 5: {(lo < 5).sum()} under 10: {(lo < 10).sum()} '
          f'over 165: {(hi > 165).sum()}')


def label_volumes():
    total = collections.Counter()
    for label, v in zip(labels, volumes(P[T])):
        total[label] += v
    return total


before = label_volumes()
show('before')
moved = set()
for round_ in range(4):
    dh = dihedrals(P[T])
    bad = np.where((dh.min(1) < 10) | (dh.max(1) > 165))[0]
    for v in sorted(set(v for t in bad for v in T[t] if cls[v] in allowed)):
        ts = np.array(tets_of[v])
        ts_tris = np.array(tris_of[v])
        sign = np.sign(volumes(P[T[ts]]))
        angle_floor = min(smallest_angle(P[tris[ts_tris]]).min(), 15.0)
        if cls[v] in (2, 3):
            if len(curve_neighbours[v]) != 2:
                continue  # curve ends and branch points stay
            targets = [P[w].copy() for w in curve_neighbours[v]]
        else:
            targets = []
            for tr in tris[ts_tris]:
                a, b = [q for q in tr if q != v]
                targets += [P[a].copy(), P[b].copy(), (P[a] + P[b]) / 2, P[tr].mean(0)]
        best, best_p = worst(dihedrals(P[T[ts]])).min(), None
        home = P[v].copy()
        for target in targets:
            for step in (0.05, 0.1, 0.2, 0.3, 0.45):
                P[v] = (1 - step) * home + step * target
                x = P[T[ts]]
                if np.all(np.sign(volumes(x)) == sign) and smallest_angle(P[tris[ts_tris]]).min() >= angle_floor:
                    score = worst(dihedrals(x)).min()
                    if score > best + 1e-9:
                        best, best_p = score, P[v].copy()
        P[v] = home if best_p is None else best_p
        if best_p is not None:
            moved.add(v)
    show(f'round {round_ + 1} ({len(moved)} vertices moved)')
after = label_volumes()
print('largest change of a label\'s tet volume: %.4f%%' % max(abs(after[l] / before[l] - 1) * 100 for l in before))
