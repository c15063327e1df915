#!/usr/bin/python3
"""Independent reader for the tet-mesh files labelmesh writes; prints JSON for the C++ tests.

Usage: check_tets.py <kind> <path> (dihedral: [LO_DEG HI_DEG], the "outside" count's bounds)
kinds: vtu (vtkXMLUnstructuredGridReader), vtu-meshio, dihedral (meshio + numpy: dihedral angles),
edges (meshio + numpy: edge lengths per label), msh (meshio), gmsh (the gmsh binary:
-check, then re-save with -0 and read that with meshio), medit (meshio), inp (meshio), feb
(xml.etree), tetgen (meshio for .node/.ele, a plain parse of .face; path = base name),
conform <tets.vtu> <surface.vtp> (meshio + VTK: tet faces between labels against the surface).
Common output: points, tets, volume_per_label {label: volume}, min_tet_volume (signed, > 0 for
positive tets), tets_per_label, tri_groups {tag or name: {count, signed_volume}} where
signed_volume is the sum over the group's triangles of det(a, b, c) / 6.
Run with the system python (/usr/bin/python3: vtk 9.1, meshio 5).
"""
import json
import subprocess
import sys
import tempfile
import os

import numpy as np


def tet_volumes(points, tets):
    p = np.asarray(points, dtype=float)
    t = np.asarray(tets, dtype=np.int64).reshape(-1, 4)
    if len(t) == 0:
        return np.zeros(0)
    a, b, c, d = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]], p[t[:, 3]]
    return np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a) / 6.0


def tri_signed_volume(points, tris):
    p = np.asarray(points, dtype=float)
    t = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
    if len(t) == 0:
        return 0.0
    a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def summarize(points, tet_blocks, tri_blocks):
    """tet_blocks: list of (label, tets); tri_blocks: list of (key, tris)."""
    out = {"points": int(len(points)), "tets": 0, "volume_per_label": {}, "tets_per_label": {},
           "tri_groups": {}, "min_tet_volume": None}
    mins = []
    for label, tets in tet_blocks:
        vols = tet_volumes(points, tets)
        key = str(int(label))
        out["tets"] += int(len(vols))
        out["volume_per_label"][key] = out["volume_per_label"].get(key, 0.0) + float(vols.sum())
        out["tets_per_label"][key] = out["tets_per_label"].get(key, 0) + int(len(vols))
        if len(vols):
            mins.append(float(vols.min()))
    for key, tris in tri_blocks:
        g = out["tri_groups"].setdefault(str(key), {"count": 0, "signed_volume": 0.0})
        g["count"] += int(len(tris))
        g["signed_volume"] += tri_signed_volume(points, tris)
    out["min_tet_volume"] = min(mins) if mins else None
    return out


def split_by(cells, labels):
    cells = np.asarray(cells)
    labels = np.asarray(labels).reshape(-1)
    return [(l, cells[labels == l]) for l in np.unique(labels)]


def check_vtu(path):
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        raise RuntimeError("vtkXMLUnstructuredGridReader error %d" % r.GetErrorCode())
    g = r.GetOutput()
    points = vtk_to_numpy(g.GetPoints().GetData())
    types = [g.GetCellType(i) for i in range(g.GetNumberOfCells())]
    tets = []
    for i in range(g.GetNumberOfCells()):
        ids = g.GetCell(i).GetPointIds()
        tets.append([ids.GetId(k) for k in range(ids.GetNumberOfIds())])
    material = vtk_to_numpy(g.GetCellData().GetArray("material"))
    out = summarize(points, split_by(tets, material), [])
    out["cell_types"] = sorted(set(types))
    out["labels"] = material.tolist()
    out["material_type"] = g.GetCellData().GetArray("material").GetDataTypeAsString()
    out["first_points"] = points[:4].tolist()
    return out


def check_vtu_meshio(path):
    import meshio
    m = meshio.read(path)
    tets = np.concatenate([c.data for c in m.cells if c.type == "tetra"])
    material = np.concatenate([d for c, d in zip(m.cells, m.cell_data["material"])
                               if c.type == "tetra"])
    out = summarize(m.points, split_by(tets, material), [])
    out["block_types"] = [c.type for c in m.cells]
    out["labels"] = material.tolist()
    return out


def summarize_gmsh_mesh(m):
    tet_blocks, tri_blocks = [], []
    for c, phys in zip(m.cells, m.cell_data["gmsh:physical"]):
        if c.type == "tetra":
            tet_blocks += split_by(c.data, phys)
        elif c.type == "triangle":
            tri_blocks += split_by(c.data, phys)
    out = summarize(m.points, tet_blocks, tri_blocks)
    out["block_types"] = [c.type for c in m.cells]
    names = {"2": {}, "3": {}}
    for name, (tag, dim) in m.field_data.items():
        names[str(int(dim))][str(int(tag))] = name
    out["physical_names"] = names
    return out


def check_msh(path):
    import meshio
    return summarize_gmsh_mesh(meshio.read(path, file_format="gmsh"))


def check_gmsh(path):
    import meshio
    check = subprocess.run(["gmsh", "-check", path], capture_output=True, text=True, timeout=120)
    out = {"check_returncode": check.returncode,
           "check_errors": [l for l in (check.stdout + check.stderr).splitlines() if "Error" in l]}
    with tempfile.TemporaryDirectory() as d:
        resaved = os.path.join(d, "resaved.msh")
        save = subprocess.run(["gmsh", path, "-0", "-format", "msh41", "-save_all", "-o", resaved],
                              capture_output=True, text=True, timeout=120)
        out["save_returncode"] = save.returncode
        out["save_errors"] = [l for l in (save.stdout + save.stderr).splitlines() if "Error" in l]
        if save.returncode == 0 and os.path.exists(resaved):
            try:
                out["resaved"] = summarize_gmsh_mesh(meshio.read(resaved, file_format="gmsh"))
            except BaseException as e:  # meshio sys.exit()s, e.g. on gmsh's empty output
                out["resaved_error"] = "%s: %s" % (type(e).__name__, e)
    return out


def check_medit(path):
    import meshio
    m = meshio.read(path, file_format="medit")
    tet_blocks, tri_blocks = [], []
    for c, ref in zip(m.cells, m.cell_data["medit:ref"]):
        if c.type == "tetra":
            tet_blocks += split_by(c.data, ref)
        elif c.type == "triangle":
            tri_blocks += split_by(c.data, ref)
    out = summarize(m.points, tet_blocks, tri_blocks)
    out["block_types"] = [c.type for c in m.cells]
    return out


def check_inp(path):
    import meshio
    m = meshio.read(path, file_format="abaqus")
    out = summarize(m.points, [], [])
    out["block_types"] = [c.type for c in m.cells]
    out["tets"] = int(sum(len(c.data) for c in m.cells if c.type == "tetra"))
    sets = {}
    for name, per_block in m.cell_sets.items():
        tets = np.concatenate([c.data[ids] for c, ids in zip(m.cells, per_block)
                               if c.type == "tetra" and len(ids)] or [np.zeros((0, 4), int)])
        vols = tet_volumes(m.points, tets)
        sets[name] = {"count": int(len(tets)), "volume": float(vols.sum()),
                      "min_volume": float(vols.min()) if len(vols) else None}
    out["cell_sets"] = sets
    out["point_sets"] = {name: sorted(int(i) for i in ids) for name, ids in m.point_sets.items()}
    return out


def check_feb(path):
    import xml.etree.ElementTree as ET
    root = ET.parse(path).getroot()
    mesh = root.find("Mesh")
    ids, coords = [], []
    for node in mesh.find("Nodes").findall("node"):
        ids.append(int(node.get("id")))
        coords.append([float(x) for x in node.text.split(",")])
    index = {i: k for k, i in enumerate(ids)}
    points = np.array(coords)
    tet_blocks, elem_ids, names = [], [], []
    for el in mesh.findall("Elements"):
        if el.get("type") != "tet4":
            raise RuntimeError("unexpected element type " + str(el.get("type")))
        tets = []
        for e in el.findall("elem"):
            elem_ids.append(int(e.get("id")))
            tets.append([index[int(x)] for x in e.text.split(",")])
        names.append(el.get("name"))
        tet_blocks.append((len(names) - 1, tets))
    tri_blocks = []
    for s in mesh.findall("Surface"):
        tris = [[index[int(x)] for x in t.text.split(",")] for t in s.findall("tri3")]
        tri_blocks.append((s.get("name"), tris))
    out = summarize(points, tet_blocks, tri_blocks)
    # Re-key the volumes by element block name.
    out["volume_per_name"] = {names[int(k)]: v for k, v in out.pop("volume_per_label").items()}
    out["tets_per_name"] = {names[int(k)]: v for k, v in out.pop("tets_per_label").items()}
    out["spec_version"] = root.get("version")
    out["element_ids_sequential"] = sorted(elem_ids) == list(range(1, len(elem_ids) + 1))
    out["domains"] = [(d.get("name"), d.get("mat")) for d in root.find("MeshDomains")]
    out["materials"] = [m.get("name") for m in root.find("Material").findall("material")]
    return out


def check_tetgen(base):
    import meshio
    m = meshio.read(base + ".node", file_format="tetgen")
    tets = np.concatenate([c.data for c in m.cells if c.type == "tetra"])
    ref = np.concatenate(m.cell_data["tetgen:ref"])
    with open(base + ".face") as f:
        rows = [l.split() for l in f if l.strip() and not l.lstrip().startswith("#")]
    n, markers = int(rows[0][0]), int(rows[0][1])
    faces = np.array([[int(x) for x in r[:5]] for r in rows[1:1 + n]], dtype=np.int64)
    tri_blocks = []
    if len(faces):
        tri_blocks = split_by(faces[:, 1:4] - 1, faces[:, 4])
    out = summarize(m.points, split_by(tets, ref), tri_blocks)
    out["face_rows"] = len(rows) - 1
    out["face_markers"] = markers
    return out


def dihedral_angles(p, t):
    """(n, 6) interior dihedral angles (degrees) of the tets t over points p, from the inward
    normals of the faces; independent of labelmesh's own code."""
    a, b, c, d = (p[t[:, k]] for k in range(4))
    sign = np.sign(np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a))[:, None]
    def unit(n):
        return n / np.linalg.norm(n, axis=1)[:, None]
    # outward normals of the faces opposite a, b, c, d for a positive tet
    ns = [unit(np.cross(c - b, d - b)) * sign, unit(np.cross(d - a, c - a)) * sign,
          unit(np.cross(b - a, d - a)) * sign, unit(np.cross(c - a, b - a)) * sign]
    out = [180.0 - np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", ns[i], ns[j]), -1, 1)))
           for i in range(4) for j in range(i + 1, 4)]
    return np.stack(out, axis=1)


def check_dihedral(path, lo_deg=10.0, hi_deg=165.0):
    """Quality of a tets.vtu read with meshio: min/max dihedral overall and per label, counts of
    tets with a dihedral angle under 5/10 degrees or over 165/170 degrees."""
    import meshio
    m = meshio.read(path, file_format="vtu")
    p = np.asarray(m.points, dtype=float)
    idx = [i for i, c in enumerate(m.cells) if c.type == "tetra"]
    t = np.concatenate([np.asarray(m.cells[i].data) for i in idx]).astype(np.int64)
    mat = np.concatenate([np.asarray(m.cell_data["material"][i]).reshape(-1) for i in idx])
    dh = dihedral_angles(p, t)
    lo, hi = dh.min(axis=1), dh.max(axis=1)
    per = {str(int(l)): {"min": float(lo[mat == l].min()), "max": float(hi[mat == l].max()),
                         "tets": int((mat == l).sum())} for l in np.unique(mat)}
    return {"tets": int(len(t)), "min_dihedral_deg": float(lo.min()), "max_dihedral_deg": float(hi.max()),
            "under_5": int((lo < 5).sum()), "under_10": int((lo < 10).sum()),
            "over_165": int((hi > 165).sum()), "over_170": int((hi > 170).sum()),
            "outside_10_165": int(((lo < 10) | (hi > 165)).sum()),
            "outside": int(((lo < lo_deg) | (hi > hi_deg)).sum()), "per_label": per}


def check_edges(path):
    """Edge lengths of a tets.vtu read with meshio: per label, the median, min and max length of
    the distinct edges of that label's tets."""
    import meshio
    m = meshio.read(path, file_format="vtu")
    p = np.asarray(m.points, dtype=float)
    idx = [i for i, c in enumerate(m.cells) if c.type == "tetra"]
    t = np.concatenate([np.asarray(m.cells[i].data) for i in idx]).astype(np.int64)
    mat = np.concatenate([np.asarray(m.cell_data["material"][i]).reshape(-1) for i in idx])
    per = {}
    for l in np.unique(mat):
        tl = t[mat == l]
        e = np.concatenate([tl[:, [i, j]] for i in range(4) for j in range(i + 1, 4)])
        e = np.unique(np.sort(e, axis=1), axis=0)
        length = np.linalg.norm(p[e[:, 0]] - p[e[:, 1]], axis=1)
        per[str(int(l))] = {"median": float(np.median(length)), "min": float(length.min()),
                            "max": float(length.max()), "edges": int(len(e)), "tets": int(len(tl))}
    return {"tets": int(len(t)), "per_label": per}


def check_conform(path, surface_path):
    """The tets conform to the surface: every tet face between two labels, or of one label with
    no tet beyond it, is a triangle of surface_path (a .vtp, read with VTK), and every surface
    triangle is such a face; matched by corner coordinates."""
    import meshio
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
    m = meshio.read(path)
    p = np.asarray(m.points, dtype=np.float64)
    tets = np.concatenate([c.data for c in m.cells if c.type == "tetra"])
    labels = np.concatenate([np.asarray(m.cell_data["material"][i]).ravel()
                             for i, c in enumerate(m.cells) if c.type == "tetra"])
    faces = np.concatenate([tets[:, [1, 2, 3]], tets[:, [0, 2, 3]], tets[:, [0, 1, 3]], tets[:, [0, 1, 2]]])
    owner = np.tile(labels, 4)
    faces.sort(axis=1)
    order = np.lexsort(faces.T[::-1])
    faces, owner = faces[order], owner[order]
    same = np.all(faces[1:] == faces[:-1], axis=1)
    keep = np.ones(len(faces), bool)
    # a face shared by two tets of one label is interior; shared by two labels: one interface face
    inner = same & (owner[1:] == owner[:-1])
    keep[1:][inner] = False
    keep[:-1][inner] = False
    keep[1:][same & (owner[1:] != owner[:-1])] = False  # count the interface face once
    iface = faces[keep]
    rd = vtk.vtkXMLPolyDataReader()
    rd.SetFileName(surface_path)
    rd.Update()
    pd = rd.GetOutput()
    sp = vtk_to_numpy(pd.GetPoints().GetData()).astype(np.float64)
    st = vtk_to_numpy(pd.GetPolys().GetConnectivityArray()).reshape(-1, 3)
    def keys(points, tris):
        c = np.round(points[tris], 6)  # (n, 3, 3)
        return {tuple(sorted(map(tuple, t))) for t in c}
    a, b = keys(p, iface), keys(sp, st)
    return {"interface_faces": len(iface), "surface_triangles": int(len(st)),
            "faces_not_on_surface": len(a - b), "surface_triangles_not_faces": len(b - a)}


def main():
    kind, path = sys.argv[1], sys.argv[2]
    fn = {"vtu": check_vtu, "vtu-meshio": check_vtu_meshio, "msh": check_msh,
          "gmsh": check_gmsh, "medit": check_medit, "inp": check_inp, "feb": check_feb,
          "tetgen": check_tetgen, "dihedral": check_dihedral, "edges": check_edges,
          "conform": check_conform}[kind]
    try:
        if kind == "dihedral":
            out = fn(path, *[float(x) for x in sys.argv[3:5]])
        elif kind == "conform":
            out = fn(path, sys.argv[3])
        else:
            out = fn(path)
        out["ok"] = True
    except BaseException as e:  # meshio may sys.exit; report, the test fails on ok == false
        out = {"ok": False, "error": "%s: %s" % (type(e).__name__, e)}
    # On a line of its own: readers may print warnings to stdout before it.
    print()
    print(json.dumps(out))


if __name__ == "__main__":
    main()
