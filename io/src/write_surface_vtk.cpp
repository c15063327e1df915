// VTK writers for the labelled surface: XML PolyData (.vtp) and legacy POLYDATA (.vtk).
//
// .vtp uses raw appended binary data (header_type UInt64, little endian): the XML header lists
// each array with its offset into the appended section, then the arrays follow as
// [UInt64 byte count][bytes]. The points, triangles and label pairs are written straight from
// the SurfaceMesh arrays (they are packed), so writing is one pass at disk speed.
// .vtk is legacy format 4.2 in BINARY mode, which is big endian: every number is byte-swapped.
#include <cstdint>
#include <string>

#include "labelmesh/io/write_surface.h"
#include "write_common.h"

namespace labelmesh::io {

namespace {

using detail::FileWriter;

void put_attr(FileWriter& w, const char* name, std::uint64_t value) {
  w.put(' ');
  w.put(name);
  w.put("=\"");
  w.put_int(static_cast<std::int64_t>(value));
  w.put('"');
}

}  // namespace

Status write_surface_vtp(const std::string& path, const SurfaceMesh& mesh, const LabelTable& table) {
  LABELMESH_RETURN_IF_ERROR(detail::check_surface(path, mesh));
  const std::uint64_t np = mesh.points.size();
  const std::uint64_t nt = mesh.triangles.size();
  const bool classes = !mesh.node_classes.empty();
  const std::vector<Label> labels = detail::labels_of_pairs(mesh.labels);

  detail::AppendedLayout layout;
  const std::uint64_t off_class = classes ? layout.add(np) : 0;
  const std::uint64_t off_labels = layout.add(nt * 2 * sizeof(std::int32_t));
  const std::uint64_t off_points = layout.add(np * 3 * sizeof(double));
  const std::uint64_t off_conn = layout.add(nt * 3 * sizeof(std::int32_t));
  const std::uint64_t off_offsets = layout.add(nt * sizeof(std::int64_t));

  FileWriter w(path);
  LABELMESH_RETURN_IF_ERROR(w.open());
  w.put(
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n"
      "  <PolyData>\n"
      "    <FieldData>\n");
  w.put("      <DataArray type=\"Int32\" Name=\"label_values\" NumberOfTuples=\"");
  w.put_int(static_cast<std::int64_t>(labels.size()));
  w.put("\" format=\"ascii\">\n       ");
  for (Label l : labels) {
    w.put(' ');
    w.put_int(l);
  }
  w.put("\n      </DataArray>\n");
  w.put("      <Array type=\"String\" Name=\"label_names\" NumberOfTuples=\"");
  w.put_int(static_cast<std::int64_t>(labels.size()));
  w.put("\" format=\"ascii\">\n       ");
  for (Label l : labels) {
    // VTK's ASCII string arrays: each byte as a number, every string terminated by 0.
    for (unsigned char c : detail::display_name(table, l)) {
      w.put(' ');
      w.put_int(c);
    }
    w.put(" 0");
  }
  w.put("\n      </Array>\n");
  w.put("    </FieldData>\n    <Piece");
  put_attr(w, "NumberOfPoints", np);
  w.put(" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\"");
  put_attr(w, "NumberOfPolys", nt);
  w.put(">\n");
  if (classes) {
    w.put("      <PointData Scalars=\"node_class\">\n");
    w.put("        <DataArray type=\"UInt8\" Name=\"node_class\" format=\"appended\"");
    put_attr(w, "offset", off_class);
    w.put("/>\n      </PointData>\n");
  } else {
    w.put("      <PointData>\n      </PointData>\n");
  }
  w.put("      <CellData>\n");
  w.put("        <DataArray type=\"Int32\" Name=\"labels\" NumberOfComponents=\"2\" format=\"appended\"");
  put_attr(w, "offset", off_labels);
  w.put("/>\n      </CellData>\n      <Points>\n");
  w.put("        <DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"appended\"");
  put_attr(w, "offset", off_points);
  w.put("/>\n      </Points>\n      <Polys>\n");
  w.put("        <DataArray type=\"Int32\" Name=\"connectivity\" format=\"appended\"");
  put_attr(w, "offset", off_conn);
  w.put("/>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\"");
  put_attr(w, "offset", off_offsets);
  w.put("/>\n      </Polys>\n    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _");

  if (classes) {
    w.put_le<std::uint64_t>(np);
    w.put_raw(mesh.node_classes.data(), np);
  }
  w.put_le<std::uint64_t>(nt * 2 * sizeof(std::int32_t));
  w.put_raw(mesh.labels.data(), nt * 2 * sizeof(std::int32_t));
  w.put_le<std::uint64_t>(np * 3 * sizeof(double));
  w.put_raw(mesh.points.data(), np * 3 * sizeof(double));
  w.put_le<std::uint64_t>(nt * 3 * sizeof(std::int32_t));
  w.put_raw(mesh.triangles.data(), nt * 3 * sizeof(std::int32_t));
  w.put_le<std::uint64_t>(nt * sizeof(std::int64_t));
  for (std::uint64_t t = 1; t <= nt; ++t) w.put_le<std::int64_t>(static_cast<std::int64_t>(3 * t));
  // meshio and VTK expect a newline between the raw bytes and the closing tag.
  w.put("\n  </AppendedData>\n</VTKFile>\n");
  return w.close();
}

Status write_surface_vtk(const std::string& path, const SurfaceMesh& mesh, const LabelTable&) {
  LABELMESH_RETURN_IF_ERROR(detail::check_surface(path, mesh));
  const auto np = static_cast<std::int64_t>(mesh.points.size());
  const auto nt = static_cast<std::int64_t>(mesh.triangles.size());
  FileWriter w(path);
  LABELMESH_RETURN_IF_ERROR(w.open());
  w.put("# vtk DataFile Version 4.2\nlabelmesh labelled surface\nBINARY\nDATASET POLYDATA\nPOINTS ");
  w.put_int(np);
  w.put(" double\n");
  for (const Vec3& p : mesh.points) {
    w.put_be(p[0]);
    w.put_be(p[1]);
    w.put_be(p[2]);
  }
  w.put("\nPOLYGONS ");
  w.put_int(nt);
  w.put(' ');
  w.put_int(4 * nt);
  w.put('\n');
  for (const Triangle& t : mesh.triangles) {
    w.put_be<std::int32_t>(3);
    w.put_be(t[0]);
    w.put_be(t[1]);
    w.put_be(t[2]);
  }
  w.put("\nCELL_DATA ");
  w.put_int(nt);
  w.put("\nSCALARS labels int 2\nLOOKUP_TABLE default\n");
  for (const LabelPair& l : mesh.labels) {
    w.put_be(l[0]);
    w.put_be(l[1]);
  }
  w.put('\n');
  if (!mesh.node_classes.empty()) {
    w.put("POINT_DATA ");
    w.put_int(np);
    w.put("\nSCALARS node_class unsigned_char 1\nLOOKUP_TABLE default\n");
    w.put_raw(mesh.node_classes.data(), mesh.node_classes.size());
    w.put('\n');
  }
  return w.close();
}

}  // namespace labelmesh::io
