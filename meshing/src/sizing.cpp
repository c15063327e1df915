#include "labelmesh/meshing/sizing.h"

namespace labelmesh::meshing {

std::vector<double> point_edge_lengths(const SurfaceMesh& mesh, const EdgeSizing& sizing) {
  std::vector<double> size(mesh.points.size(), 0.0);
  if (!sizing.enabled()) return size;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    double s = 0;
    for (Label l : mesh.labels[t])
      if (l != 0) s = edge_target(s, sizing.for_label(l));
    if (s <= 0) continue;
    for (std::int32_t v : mesh.triangles[t]) size[v] = edge_target(size[v], s);
  }
  return size;
}

}  // namespace labelmesh::meshing
