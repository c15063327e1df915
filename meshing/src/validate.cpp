// validate_surface: gathers the surface checks the pipeline runs after each stage: exact
// self-intersections and degenerate triangles (self_intersections.cpp) and open edges per label
// (core::open_edges_per_label: every label's boundary must be closed).
#include "labelmesh/meshing/validate.h"
#include "labelmesh/meshing/wedge_order.h"

#include <algorithm>

#include "labelmesh/core/mesh_measures.h"

namespace labelmesh::meshing {

bool ValidationReport::ok() const {
  if (self_intersecting_pairs != 0 || degenerate_triangles != 0 || !wedge_violations.empty()) return false;
  for (const auto& [label, count] : open_edges_per_label) {
    if (count != 0) return false;
  }
  return true;
}

ValidationReport validate_surface(const SurfaceMesh& mesh, const ValidateOptions& options) {
  ValidationReport report;
  report.self_intersections_checked = options.check_self_intersections;
  const auto pairs = options.check_self_intersections ? find_self_intersections(mesh, options.threads)
                                                      : std::vector<std::array<std::int32_t, 2>>{};
  report.self_intersecting_pairs = static_cast<std::int64_t>(pairs.size());
  report.intersecting_pairs.assign(
      pairs.begin(), pairs.begin() + static_cast<std::ptrdiff_t>(
                                         std::min(pairs.size(), options.max_reported_pairs)));
  report.intersecting_triangles.reserve(2 * pairs.size());
  for (const auto& p : pairs) {
    report.intersecting_triangles.push_back(p[0]);
    report.intersecting_triangles.push_back(p[1]);
  }
  std::sort(report.intersecting_triangles.begin(), report.intersecting_triangles.end());
  report.intersecting_triangles.erase(
      std::unique(report.intersecting_triangles.begin(), report.intersecting_triangles.end()),
      report.intersecting_triangles.end());

  report.degenerate = find_degenerate_triangles(mesh);
  report.degenerate_triangles = static_cast<std::int64_t>(report.degenerate.size());

  if (mesh.labels.size() == mesh.triangles.size()) {
    report.open_edges_per_label = core::open_edges_per_label(mesh);
    // The wedge check needs valid vertex ids (degenerate ones are reported above).
    const auto np = static_cast<std::int32_t>(mesh.points.size());
    const bool ids_ok = std::all_of(mesh.triangles.begin(), mesh.triangles.end(), [&](const Triangle& t) {
      return t[0] >= 0 && t[0] < np && t[1] >= 0 && t[1] < np && t[2] >= 0 && t[2] < np;
    });
    if (ids_ok) report.wedge_violations = find_wedge_violations(mesh);
  } else {
    // Precondition violated (one label pair per triangle): flag it rather than guess.
    report.open_edges_per_label[0] = static_cast<std::int64_t>(mesh.triangles.size());
  }
  return report;
}

}  // namespace labelmesh::meshing
