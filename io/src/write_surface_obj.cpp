// Wavefront OBJ writer for the labelled surface: all vertices, then one group ("g <a>__<b>") per
// interface label pair in ascending pair order, each with its triangles (1-based ids, the
// orientation of the mesh: outward of the first label of the pair).
#include <map>

#include "labelmesh/io/write_surface.h"
#include "write_common.h"

namespace labelmesh::io {

Status write_surface_obj(const std::string& path, const SurfaceMesh& mesh, const LabelTable& table) {
  LABELMESH_RETURN_IF_ERROR(detail::check_surface(path, mesh));
  const auto names = detail::unique_sanitized_names(detail::labels_of_pairs(mesh.labels), table);
  std::map<LabelPair, std::vector<std::int32_t>> groups;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    groups[mesh.labels[t]].push_back(static_cast<std::int32_t>(t));
  }
  detail::FileWriter w(path);
  LABELMESH_RETURN_IF_ERROR(w.open());
  w.put("# labelmesh labelled surface: ");
  w.put_int(static_cast<std::int64_t>(mesh.points.size()));
  w.put(" vertices, ");
  w.put_int(static_cast<std::int64_t>(mesh.triangles.size()));
  w.put(" triangles, one group per label pair <behind>__<in front>\n");
  for (const Vec3& p : mesh.points) {
    w.put("v ");
    w.put_double(p[0]);
    w.put(' ');
    w.put_double(p[1]);
    w.put(' ');
    w.put_double(p[2]);
    w.put('\n');
  }
  for (const auto& [pair, tris] : groups) {
    w.put("g ");
    w.put(names.at(pair[0]));
    w.put("__");
    w.put(names.at(pair[1]));
    w.put('\n');
    for (std::int32_t t : tris) {
      const Triangle& tri = mesh.triangles[static_cast<std::size_t>(t)];
      w.put("f ");
      w.put_int(tri[0] + 1);
      w.put(' ');
      w.put_int(tri[1] + 1);
      w.put(' ');
      w.put_int(tri[2] + 1);
      w.put('\n');
    }
  }
  return w.close();
}

}  // namespace labelmesh::io
