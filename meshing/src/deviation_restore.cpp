// Local undo of the moves that took the surface too far from the reference (see
// deviation_restore.h).
#include "labelmesh/meshing/deviation_restore.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "box_grid.h"
#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/parallel.h"
#include "labelmesh/meshing/distance.h"
#include "labelmesh/meshing/validate.h"
#include "patch_geometry.h"
#include "simplify/geometry.h"

namespace labelmesh::meshing {

namespace {

using detail::normal_area;
using simplify_detail::dot;

std::pair<Vec3, double> normal_of(const SurfaceMesh& m, const Triangle& t) {
  return normal_area(m.points[t[0]], m.points[t[1]], m.points[t[2]]);
}

// The far samples after a round that put `changed` back (from old_position), searched again only
// where the round can have changed them; the lists hold the same samples a full search finds.
// - Samples of `surface`: only those of the triangles around the changed vertices can have moved.
// - Samples of `reference` (which does not move): a sample near an unchanged triangle stays near.
//   So only those that were far, and those within the tolerance of a changed triangle as it was,
//   can have changed: the samples of the reference triangles whose box meets such a triangle's
//   box grown by the tolerance.
void search_again(const SurfaceMesh& surface, const DistanceIndex& reference_index, const core::Csr& tris,
                  const std::vector<std::int32_t>& changed, const std::vector<Vec3>& old_position,
                  const DeviationRestoreOptions& options, std::vector<FarSample>& to_surface,
                  std::vector<FarSample>& to_reference) {
  const SurfaceMesh& reference = reference_index.surface();
  HausdorffOptions ho;
  ho.threads = options.threads;
  std::vector<std::int32_t> changed_tris;
  for (std::int32_t v : changed)
    for (std::int64_t k = tris.offsets[v]; k < tris.offsets[v + 1]; ++k) changed_tris.push_back(tris.ids[k]);
  std::sort(changed_tris.begin(), changed_tris.end());
  changed_tris.erase(std::unique(changed_tris.begin(), changed_tris.end()), changed_tris.end());
  // Surface samples: the unchanged triangles' entries stay, the changed triangles are searched.
  std::vector<FarSample> kept;
  for (const FarSample& f : to_reference)
    if (!std::binary_search(changed_tris.begin(), changed_tris.end(), f.from_triangle)) kept.push_back(f);
  for (const FarSample& f : samples_farther_than(surface, changed_tris, reference_index, options.tolerance, ho))
    kept.push_back(f);
  std::stable_sort(kept.begin(), kept.end(), [](const FarSample& x, const FarSample& y) { return x.distance > y.distance; });
  to_reference = std::move(kept);
  // Reference samples: the boxes of the changed triangles as they were, grown by the tolerance
  // (rounded outwards to floats), in a box grid; the reference triangles whose box meets one.
  auto old_point = [&](std::int32_t v) -> const Vec3& {
    const auto it = std::lower_bound(changed.begin(), changed.end(), v);
    return it != changed.end() && *it == v ? old_position[static_cast<std::size_t>(it - changed.begin())]
                                           : surface.points[v];
  };
  auto float_box = [](Vec3 lo, Vec3 hi, double grow) {
    detail::FloatBox b;
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = std::nextafter(static_cast<float>(lo[a] - grow), -std::numeric_limits<float>::infinity());
      b.hi[a] = std::nextafter(static_cast<float>(hi[a] + grow), std::numeric_limits<float>::infinity());
    }
    return b;
  };
  auto triangle_box = [&](const Vec3& a, const Vec3& b, const Vec3& c, double grow) {
    const simplify_detail::Box box = simplify_detail::tri_box(a, b, c);
    return float_box(box.lo, box.hi, grow);
  };
  std::vector<detail::FloatBox> grown;
  for (std::int32_t t : changed_tris) {
    const Triangle& tr = surface.triangles[t];
    grown.push_back(triangle_box(old_point(tr[0]), old_point(tr[1]), old_point(tr[2]), options.tolerance));
  }
  std::vector<std::uint8_t> candidate(reference.triangles.size(), 0);
  for (const FarSample& f : to_surface) candidate[f.from_triangle] = 1;
  if (!grown.empty()) {
    const std::size_t n_grown = grown.size();
    detail::BoxGrid grid(grown, options.threads);
    const auto nt = static_cast<std::int64_t>(reference.triangles.size());
    core::parallel_for_chunks(0, nt, 1 << 16, options.threads, [&](std::int64_t b, std::int64_t e, std::int64_t) {
      for (std::int64_t t = b; t < e; ++t) {
        const Triangle& tr = reference.triangles[static_cast<std::size_t>(t)];
        const detail::FloatBox box = triangle_box(reference.points[tr[0]], reference.points[tr[1]], reference.points[tr[2]], 0);
        bool meets = false;
        if (grid.usable()) {
          grid.query_small(box, [&](std::int64_t) { meets = true; });
          for (std::int64_t q = grid.positions() - grid.big_boxes(); q < grid.positions() && !meets; ++q)
            meets = detail::boxes_overlap(box, grid.box_at(q));
        } else {
          for (std::size_t q = 0; q < n_grown && !meets; ++q) meets = detail::boxes_overlap(box, grown[q]);
        }
        if (meets) candidate[static_cast<std::size_t>(t)] = 1;
      }
    });
  }
  std::vector<std::int32_t> again;
  for (std::size_t t = 0; t < candidate.size(); ++t)
    if (candidate[t]) again.push_back(static_cast<std::int32_t>(t));
  to_surface = samples_farther_than(reference, again, surface, options.tolerance, ho);
}

Status check_arguments(const SurfaceMesh& surface, const std::vector<Vec3>& before,
                       const DeviationRestoreOptions& options) {
  if (!(options.tolerance > 0)) return InvalidArgument("restore_far_moves: tolerance must be > 0");
  if (before.size() != surface.points.size())
    return InvalidArgument("restore_far_moves: one position per vertex is needed");
  return Status::Ok();
}

}  // namespace

StatusOr<DeviationRestoreReport> restore_far_moves(SurfaceMesh& surface, const SurfaceMesh& reference,
                                                   const std::vector<Vec3>& before,
                                                   const DeviationRestoreOptions& options) {
  // Checked before the index is built, which is the costly part on a large reference.
  if (Status st = check_arguments(surface, before, options); !st.ok()) return st;
  return restore_far_moves(surface, DistanceIndex(reference, options.threads), before, options);
}

StatusOr<DeviationRestoreReport> restore_far_moves(SurfaceMesh& surface, const DistanceIndex& reference_index,
                                                   const std::vector<Vec3>& before,
                                                   const DeviationRestoreOptions& options) {
  if (Status st = check_arguments(surface, before, options); !st.ok()) return st;
  const SurfaceMesh& reference = reference_index.surface();
  DeviationRestoreReport report;
  HausdorffOptions ho;
  ho.threads = options.threads;
  const core::Csr tris = core::vertex_triangles(surface);
  std::vector<std::uint8_t> refused(surface.points.size(), 0);
  auto far_samples = [&](double* largest) {
    std::vector<FarSample> a = samples_farther_than(reference, surface, options.tolerance, ho);
    std::vector<FarSample> b = samples_farther_than(surface, reference_index, options.tolerance, ho);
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
    std::vector<std::int32_t> changed_vertices;
    std::vector<Vec3> old_position;
    for (std::size_t i = 0; i < restore.size(); ++i)
      if (back[restore[i]]) {
        changed_vertices.push_back(restore[i]);
        old_position.push_back(moved[i]);
      }
    report.vertices_restored += static_cast<std::int64_t>(changed_vertices.size());
    if (options.full_search_each_round) {
      std::tie(to_surface, to_reference) = far_samples(&report.after_mm);
    } else {
      search_again(surface, reference_index, tris, changed_vertices, old_position, options, to_surface, to_reference);
      report.after_mm = std::max(to_surface.empty() ? 0.0 : to_surface.front().distance,
                                 to_reference.empty() ? 0.0 : to_reference.front().distance);
    }
  }
  for (std::uint8_t r : refused) report.restores_refused += r;
  report.far_samples_after = static_cast<std::int64_t>(to_surface.size() + to_reference.size());
  return report;
}

}  // namespace labelmesh::meshing
