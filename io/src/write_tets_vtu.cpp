// VTK XML UnstructuredGrid writer for the tet mesh: raw appended binary (header_type UInt64,
// little endian) with Float64 points, Int32 connectivity written straight from the tet array,
// Int64 offsets, UInt8 cell types (VTK_TETRA = 10) and cell data `material` (Int32).
#include "labelmesh/io/write_tets.h"
#include "write_common.h"

namespace labelmesh::io {

namespace {

void put_offset(detail::FileWriter& w, std::uint64_t offset) {
  w.put(" offset=\"");
  w.put_int(static_cast<std::int64_t>(offset));
  w.put("\"/>\n");
}

}  // namespace

Status write_tets_vtu(const std::string& path, const TetMesh& tets, const LabelTable&) {
  LABELMESH_RETURN_IF_ERROR(detail::check_tets(path, tets));
  const std::uint64_t np = tets.points.size();
  const std::uint64_t nt = tets.tets.size();
  detail::AppendedLayout layout;
  const std::uint64_t off_material = layout.add(nt * sizeof(std::int32_t));
  const std::uint64_t off_points = layout.add(np * 3 * sizeof(double));
  const std::uint64_t off_conn = layout.add(nt * 4 * sizeof(std::int32_t));
  const std::uint64_t off_offsets = layout.add(nt * sizeof(std::int64_t));
  const std::uint64_t off_types = layout.add(nt);

  detail::FileWriter w(path);
  LABELMESH_RETURN_IF_ERROR(w.open());
  w.put(
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n"
      "  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"");
  w.put_int(static_cast<std::int64_t>(np));
  w.put("\" NumberOfCells=\"");
  w.put_int(static_cast<std::int64_t>(nt));
  w.put("\">\n      <PointData>\n      </PointData>\n      <CellData Scalars=\"material\">\n");
  w.put("        <DataArray type=\"Int32\" Name=\"material\" format=\"appended\"");
  put_offset(w, off_material);
  w.put("      </CellData>\n      <Points>\n");
  w.put("        <DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"appended\"");
  put_offset(w, off_points);
  w.put("      </Points>\n      <Cells>\n");
  w.put("        <DataArray type=\"Int32\" Name=\"connectivity\" format=\"appended\"");
  put_offset(w, off_conn);
  w.put("        <DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\"");
  put_offset(w, off_offsets);
  w.put("        <DataArray type=\"UInt8\" Name=\"types\" format=\"appended\"");
  put_offset(w, off_types);
  w.put("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _");

  w.put_le<std::uint64_t>(nt * sizeof(std::int32_t));
  w.put_raw(tets.labels.data(), nt * sizeof(std::int32_t));
  w.put_le<std::uint64_t>(np * 3 * sizeof(double));
  w.put_raw(tets.points.data(), np * 3 * sizeof(double));
  w.put_le<std::uint64_t>(nt * 4 * sizeof(std::int32_t));
  w.put_raw(tets.tets.data(), nt * 4 * sizeof(std::int32_t));
  w.put_le<std::uint64_t>(nt * sizeof(std::int64_t));
  for (std::uint64_t t = 1; t <= nt; ++t) w.put_le<std::int64_t>(static_cast<std::int64_t>(4 * t));
  w.put_le<std::uint64_t>(nt);
  for (std::uint64_t t = 0; t < nt; ++t) w.put(static_cast<char>(10));  // VTK_TETRA
  w.put("\n  </AppendedData>\n</VTKFile>\n");
  return w.close();
}

}  // namespace labelmesh::io
