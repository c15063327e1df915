#include "labelmesh/meshing/sizing.h"

#include "labelmesh/core/mesh_measures.h"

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

EdgeSizing cap_by_thickness(const SurfaceMesh& mesh, const EdgeSizing& sizing, double elements_across,
                            std::map<Label, double>* thickness) {
  EdgeSizing out = sizing;
  if (!(sizing.edge_length > 0) || !(elements_across > 0)) return out;
  const auto volume = core::enclosed_volume_per_label(mesh);
  const auto area = core::boundary_area_per_label(mesh);
  for (const auto& [l, a] : area) {
    if (!(a > 0) || !volume.count(l)) continue;
    const double d = 4.0 * volume.at(l) / a;
    if (thickness) (*thickness)[l] = d;
    if (sizing.per_label.count(l) || !(d > 0)) continue;
    const double cap = d / elements_across;
    if (cap < sizing.edge_length) out.per_label[l] = cap;
  }
  return out;
}

}  // namespace labelmesh::meshing
