// Medit ASCII .mesh writer (MeshVersionFormatted 2 = double precision): Vertices with ref 0,
// Tetrahedra with ref = label, Triangles of every interface with ref = its tag T_k (see
// write_tets.h). Ids are 1-based; tets in input order.
#include "labelmesh/io/write_tets.h"
#include "write_common.h"

namespace labelmesh::io {

Status write_tets_medit(const std::string& path, const TetMesh& tets, const LabelTable&) {
  LABELMESH_RETURN_IF_ERROR(detail::check_tets(path, tets));
  auto found = detail::find_tet_interfaces(tets);
  if (!found.ok()) return InvalidInput(path + ": " + found.status().message());
  const detail::TetInterfaces& ifs = *found;
  detail::FileWriter w(path);
  LABELMESH_RETURN_IF_ERROR(w.open());
  w.put("MeshVersionFormatted 2\n\nDimension 3\n\nVertices\n");
  w.put_int(static_cast<std::int64_t>(tets.points.size()));
  w.put('\n');
  for (const Vec3& p : tets.points) {
    w.put_double(p[0]);
    w.put(' ');
    w.put_double(p[1]);
    w.put(' ');
    w.put_double(p[2]);
    w.put(" 0\n");
  }
  w.put("\nTetrahedra\n");
  w.put_int(static_cast<std::int64_t>(tets.tets.size()));
  w.put('\n');
  for (std::size_t t = 0; t < tets.tets.size(); ++t) {
    for (std::int32_t v : tets.tets[t]) {
      w.put_int(v + 1);
      w.put(' ');
    }
    w.put_int(tets.labels[t]);
    w.put('\n');
  }
  w.put("\nTriangles\n");
  w.put_int(static_cast<std::int64_t>(ifs.faces.size()));
  w.put('\n');
  for (std::size_t k = 0; k < ifs.size(); ++k) {
    for (auto j = ifs.offsets[k]; j < ifs.offsets[k + 1]; ++j) {
      for (std::int32_t v : ifs.faces[static_cast<std::size_t>(j)]) {
        w.put_int(v + 1);
        w.put(' ');
      }
      w.put_int(ifs.tag(k));
      w.put('\n');
    }
  }
  w.put("\nEnd\n");
  return w.close();
}

}  // namespace labelmesh::io
