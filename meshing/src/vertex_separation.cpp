// Separation of unconnected, nearly coincident vertices (see vertex_separation.h).
#include "labelmesh/meshing/vertex_separation.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "close_pairs.h"
#include "labelmesh/meshing/validate.h"
#include "labelmesh/meshing/wedge_order.h"
#include "live_stars.h"

namespace labelmesh::meshing {

StatusOr<VertexSeparationReport> separate_close_vertices(SurfaceMesh& mesh,
                                                          const VertexSeparationOptions& options) {
  if (!(options.min_distance > 0))
    return InvalidArgument("separate_close_vertices: min_distance must be > 0");
  const auto n = static_cast<std::int64_t>(mesh.points.size());
  for (const Triangle& t : mesh.triangles)
    for (std::int32_t v : t)
      if (v < 0 || v >= n) return InvalidArgument("separate_close_vertices: a triangle references a missing vertex");
  VertexSeparationReport report;
  const detail::LiveStars stars(mesh);
  std::vector<std::int32_t> all(mesh.points.size());
  std::iota(all.begin(), all.end(), 0);
  const auto dist = [&](std::int32_t a, std::int32_t b) {
    const Vec3 &p = mesh.points[a], &q = mesh.points[b];
    return std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]);
  };
  const auto unconnected = detail::close_vertex_pairs(mesh, stars, options.min_distance, all);
  report.pairs_found = static_cast<std::int64_t>(unconnected.size());
  if (!unconnected.empty()) report.closest_before_mm = options.min_distance;
  for (const auto& [a, b] : unconnected) report.closest_before_mm = std::min(report.closest_before_mm, dist(a, b));
  // Each pair with the distance it is to reach: the unconnected pairs, then the short edges.
  std::vector<std::pair<std::pair<std::int32_t, std::int32_t>, double>> pairs;
  for (const auto& pr : unconnected) pairs.push_back({pr, options.min_distance});
  if (options.min_edge_length > 0) {
    const auto edges = detail::short_edges(mesh, options.min_edge_length);
    report.short_edges_found = static_cast<std::int64_t>(edges.size());
    if (!edges.empty()) report.shortest_edge_before_mm = options.min_edge_length;
    for (const auto& [a, b] : edges) {
      report.shortest_edge_before_mm = std::min(report.shortest_edge_before_mm, dist(a, b));
      pairs.push_back({{a, b}, options.min_edge_length});
    }
  }
  if (pairs.empty()) return report;

  const auto frozen = [&](std::int32_t v) {
    return !mesh.node_classes.empty() && mesh.node_classes[v] == NodeClass::kFrozen;
  };
  std::vector<std::int32_t> star;
  const auto ring_centre = [&](std::int32_t v) {
    stars.gather(mesh.triangles, v, star);
    Vec3 c{0, 0, 0};
    int count = 0;
    for (std::int32_t t : star)
      for (std::int32_t w : mesh.triangles[t])
        if (w != v) {
          for (int d = 0; d < 3; ++d) c[d] += mesh.points[w][d];
          ++count;
        }
    if (count > 0)
      for (double& x : c) x /= count;
    return count > 0 ? c : mesh.points[v];
  };
  std::vector<std::pair<std::int32_t, Vec3>> moved;  // vertex, position before
  std::vector<std::uint8_t> was_moved(mesh.points.size(), 0);
  for (const auto& [pr, target] : pairs) {
    const auto [a, b] = pr;
    if (dist(a, b) >= target) continue;  // an earlier move separated them
    const Vec3 pa = mesh.points[a], pb = mesh.points[b];
    const Vec3 ca = frozen(a) ? pa : ring_centre(a), cb = frozen(b) ? pb : ring_centre(b);
    bool done = false;
    for (double s : {0.05, 0.1, 0.2, 0.35, 0.5}) {
      for (int d = 0; d < 3; ++d) {
        mesh.points[a][d] = pa[d] + s * (ca[d] - pa[d]);
        mesh.points[b][d] = pb[d] + s * (cb[d] - pb[d]);
      }
      if (dist(a, b) >= target) {
        done = true;
        break;
      }
    }
    if (!done) {
      mesh.points[a] = pa;
      mesh.points[b] = pb;
      continue;
    }
    // Each vertex once, with the position it had before any move (a vertex may be in several
    // pairs; undoing must take it all the way back).
    for (const auto& [v, p] : {std::pair{a, pa}, std::pair{b, pb}}) {
      if (was_moved[v]) continue;
      was_moved[v] = 1;
      moved.emplace_back(v, p);
    }
  }
  // Undo moves whose stars now intersect something or fold a junction fan out of label order
  // (repeat: an undo can expose another).
  std::vector<std::int32_t> fan;
  for (int round = 0; round < 6 && !moved.empty(); ++round) {
    std::vector<std::int32_t> subset;
    std::vector<std::uint8_t> bad(mesh.points.size(), 0);
    bool any = false;
    for (const auto& [v, p] : moved) {
      stars.gather(mesh.triangles, v, star);
      subset.insert(subset.end(), star.begin(), star.end());
      // Every edge v-w with three or more triangles (and the far edges of v's triangles, whose
      // fans v's move turns too).
      for (std::int32_t t : star) {
        const Triangle& tr = mesh.triangles[t];
        for (int c = 0; c < 3; ++c) {
          const std::int32_t a = tr[c], b = tr[(c + 1) % 3];
          fan.clear();
          std::vector<std::int32_t> sa;
          stars.gather(mesh.triangles, a, sa);
          for (std::int32_t u : sa)
            if (detail::has_vertex(mesh.triangles[u], b)) fan.push_back(u);
          if (fan.size() >= 3 && !edge_wedges_consistent(mesh, a, b, fan)) {
            bad[v] = 1;
            any = true;
          }
        }
      }
    }
    const auto crossings = find_self_intersections_among(mesh, subset, options.threads);
    if (crossings.empty() && !any) break;
    for (const auto& pr : crossings)
      for (std::int32_t t : pr)
        for (std::int32_t v : mesh.triangles[t]) bad[v] = 1;
    std::vector<std::pair<std::int32_t, Vec3>> kept;
    for (const auto& [v, p] : moved) {
      if (bad[v]) {
        mesh.points[v] = p;
      } else {
        kept.emplace_back(v, p);
      }
    }
    if (kept.size() == moved.size()) {  // crossings not caused by our moves: stop here
      break;
    }
    moved.swap(kept);
  }
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const auto& [pr, target] = pairs[i];
    const bool apart = dist(pr.first, pr.second) >= target;
    if (i < unconnected.size()) {
      ++(apart ? report.pairs_separated : report.pairs_left);
    } else if (apart) {
      ++report.short_edges_lengthened;
    }
  }
  return report;
}

}  // namespace labelmesh::meshing
