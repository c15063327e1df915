// Local undo of the moves that took the surface too far from the reference (see
// deviation_restore.h).
#include "labelmesh/meshing/deviation_restore.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/meshing/distance.h"
#include "labelmesh/meshing/validate.h"
#include "patch_geometry.h"

namespace labelmesh::meshing {

namespace {

using detail::normal_area;
using simplify_detail::dot;

std::pair<Vec3, double> normal_of(const SurfaceMesh& m, const Triangle& t) {
  return normal_area(m.points[t[0]], m.points[t[1]], m.points[t[2]]);
}

}  // namespace

StatusOr<DeviationRestoreReport> restore_far_moves(SurfaceMesh& surface, const SurfaceMesh& reference,
                                                   const std::vector<Vec3>& before,
                                                   const DeviationRestoreOptions& options) {
  if (!(options.tolerance > 0)) return InvalidArgument("restore_far_moves: tolerance must be > 0");
  if (before.size() != surface.points.size())
    return InvalidArgument("restore_far_moves: one position per vertex is needed");
  DeviationRestoreReport report;
  HausdorffOptions ho;
  ho.threads = options.threads;
  const core::Csr tris = core::vertex_triangles(surface);
  std::vector<std::uint8_t> refused(surface.points.size(), 0);
  auto far_samples = [&](double* largest) {
    std::vector<FarSample> a = samples_farther_than(reference, surface, options.tolerance, ho);
    std::vector<FarSample> b = samples_farther_than(surface, reference, options.tolerance, ho);
    *largest = std::max(a.empty() ? 0.0 : a.front().distance, b.empty() ? 0.0 : b.front().distance);
    return std::make_pair(std::move(a), std::move(b));
  };
  auto [to_surface, to_reference] = far_samples(&report.before_mm);
  report.far_samples_before = static_cast<std::int64_t>(to_surface.size() + to_reference.size());
  report.after_mm = report.before_mm;
  for (int round = 0; round < options.max_rounds && !(to_surface.empty() && to_reference.empty()); ++round) {
    // The triangles next to the far samples, their vertices and those vertices' neighbours.
    std::vector<std::uint8_t> pick(surface.points.size(), 0);
    auto pick_triangle = [&](std::int32_t t) {
      if (t < 0) return;
      for (std::int32_t v : surface.triangles[t])
        for (std::int64_t k = tris.offsets[v]; k < tris.offsets[v + 1]; ++k)
          for (std::int32_t w : surface.triangles[tris.ids[k]]) pick[w] = 1;
    };
    for (const FarSample& s : to_surface) pick_triangle(s.to_triangle);
    for (const FarSample& s : to_reference) pick_triangle(s.from_triangle);
    std::vector<std::int32_t> restore;
    for (std::size_t v = 0; v < pick.size(); ++v)
      if (pick[v] && !refused[v] && surface.points[v] != before[v]) restore.push_back(static_cast<std::int32_t>(v));
    if (restore.empty()) break;
    ++report.rounds;
    // Put them back, then keep back only those whose triangles neither cross another nor fold.
    std::vector<Vec3> moved(restore.size());
    std::vector<std::uint8_t> back(surface.points.size(), 0);
    for (std::size_t i = 0; i < restore.size(); ++i) {
      moved[i] = surface.points[restore[i]];
      back[restore[i]] = 1;
    }
    std::vector<std::int32_t> touched;
    for (std::int32_t v : restore)
      for (std::int64_t k = tris.offsets[v]; k < tris.offsets[v + 1]; ++k) touched.push_back(tris.ids[k]);
    std::sort(touched.begin(), touched.end());
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    std::vector<std::pair<Vec3, double>> normal_moved(touched.size());
    for (std::size_t i = 0; i < touched.size(); ++i) normal_moved[i] = normal_of(surface, surface.triangles[touched[i]]);
    for (std::int32_t v : restore) surface.points[v] = before[v];
    const double cos60 = 0.5;
    for (int pass = 0; pass < 8; ++pass) {
      std::vector<std::int32_t> bad;
      for (std::size_t i = 0; i < touched.size(); ++i) {
        const auto [n, area] = normal_of(surface, surface.triangles[touched[i]]);
        if (!(area > 0) || !(normal_moved[i].second > 0) || dot(n, normal_moved[i].first) < cos60)
          bad.push_back(touched[i]);
      }
      for (const auto& pr : find_self_intersections_among(surface, touched, options.threads)) {
        bad.push_back(pr[0]);
        bad.push_back(pr[1]);
      }
      bool changed = false;
      for (std::int32_t t : bad)
        for (std::int32_t v : surface.triangles[t])
          if (back[v]) {
            back[v] = 0;
            refused[v] = 1;
            changed = true;
          }
      if (!changed) break;
      for (std::size_t i = 0; i < restore.size(); ++i)
        if (!back[restore[i]]) surface.points[restore[i]] = moved[i];
      if (pass == 7) {  // still crossing: leave this round's vertices as they were
        for (std::size_t i = 0; i < restore.size(); ++i) {
          surface.points[restore[i]] = moved[i];
          if (back[restore[i]]) refused[restore[i]] = 1;
          back[restore[i]] = 0;
        }
      }
    }
    for (std::int32_t v : restore) report.vertices_restored += back[v];
    std::tie(to_surface, to_reference) = far_samples(&report.after_mm);
  }
  for (std::uint8_t r : refused) report.restores_refused += r;
  report.far_samples_after = static_cast<std::int64_t>(to_surface.size() + to_reference.size());
  return report;
}

}  // namespace labelmesh::meshing
