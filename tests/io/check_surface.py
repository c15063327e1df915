#!/usr/bin/python3
"""Independent reader for the surface files labelmesh writes; prints JSON for the C++ tests.

Usage: check_surface.py <kind> <path>
kinds: vtp (vtkXMLPolyDataReader), vtk (vtkPolyDataReader), vtk-plain (a hand parse of
legacy binary; meshio 5.0 cannot read POLYDATA), vtk-meshio, obj (meshio + a plain
parse of the "g" lines + vtkOBJReader), ply (vtkPLYReader + a struct parse of the face
properties), stl (vtkSTLReader, vtkFeatureEdges, vtkMassProperties).
Run with the system python (/usr/bin/python3: vtk 9.1, meshio 5).
"""
import json
import struct
import sys

import vtk


def signed_volume(points, triangles):
    vol = 0.0
    for a, b, c in triangles:
        pa, pb, pc = points[a], points[b], points[c]
        vol += (pa[0] * (pb[1] * pc[2] - pb[2] * pc[1])
                - pa[1] * (pb[0] * pc[2] - pb[2] * pc[0])
                + pa[2] * (pb[0] * pc[1] - pb[1] * pc[0])) / 6.0
    return vol


def vtk_polys(poly):
    from vtk.util.numpy_support import vtk_to_numpy
    points = vtk_to_numpy(poly.GetPoints().GetData()).tolist() if poly.GetPoints() else []
    n = poly.GetNumberOfCells()
    cell_types = sorted({poly.GetCellType(i) for i in range(n)}) if n < 1000 else None
    if cell_types is None:
        types = vtk.vtkCellTypes()
        poly.GetCellTypes(types)
        cell_types = sorted(types.GetCellType(i) for i in range(types.GetNumberOfTypes()))
    if poly.GetNumberOfPolys() == n:  # polys only: take the connectivity arrays directly
        polys = poly.GetPolys()
        conn = vtk_to_numpy(polys.GetConnectivityArray()).tolist()
        offs = vtk_to_numpy(polys.GetOffsetsArray()).tolist()
        triangles = [conn[offs[i]:offs[i + 1]] for i in range(n)]
    else:
        triangles = []
        for i in range(n):
            ids = poly.GetCell(i).GetPointIds()
            triangles.append([ids.GetId(k) for k in range(ids.GetNumberOfIds())])
    return points, triangles, cell_types


def read_vtk_dataset(poly):
    from vtk.util.numpy_support import vtk_to_numpy
    points, triangles, types = vtk_polys(poly)
    out = {"points": points, "triangles": triangles, "cell_types": types,
           "num_polys": poly.GetNumberOfPolys()}
    labels = poly.GetCellData().GetArray("labels")
    if labels is not None:
        out["labels"] = vtk_to_numpy(labels).reshape(-1, labels.GetNumberOfComponents()).tolist()
        out["labels_type"] = labels.GetDataTypeAsString()
        out["labels_components"] = labels.GetNumberOfComponents()
    nc = poly.GetPointData().GetArray("node_class")
    if nc is not None:
        out["node_class"] = vtk_to_numpy(nc).tolist()
        out["node_class_type"] = nc.GetDataTypeAsString()
    fd = poly.GetFieldData()
    names = fd.GetAbstractArray("label_names")
    values = fd.GetArray("label_values")
    if names is not None and values is not None:
        out["label_names"] = {str(int(values.GetValue(i))): names.GetValue(i)
                              for i in range(names.GetNumberOfValues())}
    return out


def check_vtp(path):
    import vtk
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        raise RuntimeError("vtkXMLPolyDataReader error %d" % r.GetErrorCode())
    return read_vtk_dataset(r.GetOutput())


def check_vtk(path):
    import vtk
    r = vtk.vtkPolyDataReader()
    r.SetFileName(path)
    r.ReadAllScalarsOn()
    r.Update()
    if r.GetErrorCode() != 0:
        raise RuntimeError("vtkPolyDataReader error %d" % r.GetErrorCode())
    return read_vtk_dataset(r.GetOutput())


def check_vtk_meshio(path):
    import meshio
    m = meshio.read(path)
    blocks = [c for c in m.cells]
    out = {"points": m.points.tolist(), "block_types": [c.type for c in blocks]}
    out["triangles"] = [t for c in blocks for t in c.data.tolist()]
    if "labels" in m.cell_data:
        out["labels"] = [l for arr in m.cell_data["labels"] for l in arr.reshape(-1, 2).tolist()]
    if "node_class" in m.point_data:
        out["node_class"] = m.point_data["node_class"].reshape(-1).tolist()
    return out


def check_vtk_plain(path):
    """Legacy binary POLYDATA parsed by hand (meshio 5.0 has no POLYDATA reader)."""
    with open(path, "rb") as f:
        data = f.read()
    pos = 0

    def line():
        nonlocal pos
        end = data.index(b"\n", pos)
        s = data[pos:end].decode("ascii")
        pos = end + 1
        return s

    sizes = {"double": 8, "float": 4, "int": 4, "unsigned_char": 1}
    codes = {"double": "d", "float": "f", "int": "i", "unsigned_char": "B"}
    out = {}
    header = [line(), line(), line(), line()]
    if not header[0].startswith("# vtk DataFile") or header[2] != "BINARY" or \
            header[3] != "DATASET POLYDATA":
        raise RuntimeError("unexpected header %r" % header)
    while pos < len(data):
        s = line().split()
        if not s:
            continue
        if s[0] == "POINTS":
            n, t = int(s[1]), s[2]
            vals = struct.unpack_from(">%d%s" % (3 * n, codes[t]), data, pos)
            pos += 3 * n * sizes[t]
            out["points"] = [list(vals[3 * i:3 * i + 3]) for i in range(n)]
        elif s[0] == "POLYGONS":
            n, size = int(s[1]), int(s[2])
            vals = struct.unpack_from(">%di" % size, data, pos)
            pos += 4 * size
            tris, i = [], 0
            while i < size:
                k = vals[i]
                tris.append(list(vals[i + 1:i + 1 + k]))
                i += 1 + k
            out["triangles"] = tris
        elif s[0] in ("CELL_DATA", "POINT_DATA"):
            count = int(s[1])
        elif s[0] == "SCALARS":
            name, t = s[1], s[2]
            comps = int(s[3]) if len(s) > 3 else 1
            if line().split()[0] != "LOOKUP_TABLE":
                raise RuntimeError("expected LOOKUP_TABLE")
            vals = struct.unpack_from(">%d%s" % (count * comps, codes[t]), data, pos)
            pos += count * comps * sizes[t]
            if comps == 1:
                out[name] = list(vals)
            else:
                out[name] = [list(vals[comps * i:comps * i + comps]) for i in range(count)]
        else:
            raise RuntimeError("unexpected keyword %r" % s[0])
    return out


def check_obj(path):
    import meshio
    import vtk
    m = meshio.read(path, file_format="obj")
    out = {"points": m.points.tolist(), "block_types": [c.type for c in m.cells]}
    out["meshio_block_sizes"] = [len(c.data) for c in m.cells]
    # Groups by a plain parse: name -> list of triangles (0-based).
    groups = {}
    order = []
    current = None
    with open(path) as f:
        for line in f:
            s = line.split()
            if not s:
                continue
            if s[0] == "g":
                current = s[1] if len(s) > 1 else ""
                order.append(current)
                groups.setdefault(current, [])
            elif s[0] == "f":
                groups.setdefault(current, []).append([int(x.split("/")[0]) - 1 for x in s[1:]])
    out["groups"] = groups
    out["group_order"] = order
    r = vtk.vtkOBJReader()
    r.SetFileName(path)
    r.Update()
    out["vtk_points"] = r.GetOutput().GetNumberOfPoints()
    out["vtk_polys"] = r.GetOutput().GetNumberOfPolys()
    return out


def check_ply(path):
    import vtk
    r = vtk.vtkPLYReader()
    r.SetFileName(path)
    r.Update()
    points, triangles, types = vtk_polys(r.GetOutput())
    out = {"points": points, "triangles": triangles, "cell_types": types}
    # Face properties by hand, from the header.
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    out["header"] = header
    fmt = {"double": "d", "float": "f", "uchar": "B", "int": "i", "uint": "I"}
    elements = []
    for line in header:
        s = line.split()
        if s[0] == "element":
            elements.append([s[1], int(s[2]), []])
        elif s[0] == "property":
            elements[-1][2].append(s[1:])
    pos = end
    labels = []
    node_class = []
    raw_points = []
    for name, count, props in elements:
        for _ in range(count):
            row = {}
            for p in props:
                if p[0] == "list":
                    (n,) = struct.unpack_from("<" + fmt[p[1]], data, pos)
                    pos += struct.calcsize(fmt[p[1]])
                    row[p[3]] = list(struct.unpack_from("<%d%s" % (n, fmt[p[2]]), data, pos))
                    pos += n * struct.calcsize(fmt[p[2]])
                else:
                    (row[p[1]],) = struct.unpack_from("<" + fmt[p[0]], data, pos)
                    pos += struct.calcsize(fmt[p[0]])
            if name == "face":
                labels.append([row["label0"], row["label1"]])
            elif name == "vertex":
                raw_points.append([row["x"], row["y"], row["z"]])
                if "node_class" in row:
                    node_class.append(row["node_class"])
    out["labels"] = labels
    out["raw_points"] = raw_points
    if node_class:
        out["node_class"] = node_class
    out["trailing_bytes"] = len(data) - pos
    return out


def check_stl(path):
    import vtk
    with open(path, "rb") as f:
        head = f.read(84)
    r = vtk.vtkSTLReader()
    r.SetFileName(path)
    r.Update()
    poly = r.GetOutput()
    fe = vtk.vtkFeatureEdges()
    fe.SetInputData(poly)
    fe.BoundaryEdgesOn()
    fe.FeatureEdgesOff()
    fe.ManifoldEdgesOff()
    fe.NonManifoldEdgesOff()
    fe.Update()
    tri = vtk.vtkTriangleFilter()
    tri.SetInputData(poly)
    tri.Update()
    mp = vtk.vtkMassProperties()
    mp.SetInputData(tri.GetOutput())
    mp.Update()
    points, triangles, types = vtk_polys(poly)
    return {
        "header_count": struct.unpack_from("<I", head, 80)[0],
        "header_starts_with_solid": head[:5] == b"solid",
        "triangles": poly.GetNumberOfPolys(),
        "points": poly.GetNumberOfPoints(),
        "boundary_edges": fe.GetOutput().GetNumberOfLines(),
        "volume": mp.GetVolume(),
        "signed_volume": signed_volume(points, triangles),
        "area": mp.GetSurfaceArea(),
    }


def main():
    kind, path = sys.argv[1], sys.argv[2]
    fn = {"vtp": check_vtp, "vtk": check_vtk, "vtk-meshio": check_vtk_meshio, "vtk-plain": check_vtk_plain, "obj": check_obj,
          "ply": check_ply, "stl": check_stl}[kind]
    try:
        out = fn(path)
        out["ok"] = True
    except BaseException as e:  # meshio may sys.exit; report, the test fails on ok == false
        out = {"ok": False, "error": "%s: %s" % (type(e).__name__, e)}
    # On a line of its own: readers may print warnings to stdout before it.
    print()
    print(json.dumps(out))


if __name__ == "__main__":
    main()
