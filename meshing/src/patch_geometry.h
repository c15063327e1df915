// Internal to meshing: the small pieces the surface-improvement passes (edge flips, vertex
// relaxation) share: triangle orientation about an edge, shape measures, and the guard that
// keeps junction wedges in label order and no narrower than a bound.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "labelmesh/core/types.h"
#include "labelmesh/meshing/wedge_order.h"
#include "live_stars.h"
#include "simplify/geometry.h"

namespace labelmesh::meshing::detail {

// Smallest angle of a triangle, radians.
inline double min_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  return std::acos(simplify_detail::min_angle_cos(a, b, c));
}
inline double min_angle(const SurfaceMesh& m, const Triangle& t) {
  return min_angle(m.points[t[0]], m.points[t[1]], m.points[t[2]]);
}

// Smallest triangle angle of the whole surface, degrees (0 without triangles).
inline double surface_min_angle_deg(const SurfaceMesh& m) {
  double best = simplify_detail::kPi;
  for (const Triangle& t : m.triangles) best = std::min(best, min_angle(m, t));
  return m.triangles.empty() ? 0 : best * 180 / simplify_detail::kPi;
}

// Unit normal and area of triangle (p, q, r); a zero normal for a degenerate one.
inline std::pair<Vec3, double> normal_area(const Vec3& p, const Vec3& q, const Vec3& r) {
  using simplify_detail::cross;
  using simplify_detail::sub;
  Vec3 n = cross(sub(q, p), sub(r, p));
  const double len = simplify_detail::norm(n);
  if (len > 0)
    for (double& x : n) x /= len;
  return {n, 0.5 * len};
}

// A vertex inside one interface patch: not frozen, every triangle of its star between the same
// two labels the same way round, each edge from v in exactly two of them (a closed fan).
// `star` is scratch space (it ends holding v's star).
inline bool is_patch_interior(const SurfaceMesh& m, const LiveStars& stars, std::int32_t v,
                              std::vector<std::int32_t>& star) {
  if (!m.node_classes.empty() && m.node_classes[v] == NodeClass::kFrozen) return false;
  stars.gather(m.triangles, v, star);
  if (star.size() < 3) return false;
  std::vector<std::pair<std::int32_t, int>> count;  // neighbour, triangles
  for (std::int32_t t : star) {
    if (m.labels[t] != m.labels[star[0]]) return false;
    for (std::int32_t w : m.triangles[t]) {
      if (w == v) continue;
      auto it = std::find_if(count.begin(), count.end(), [&](const auto& p) { return p.first == w; });
      if (it == count.end()) {
        count.emplace_back(w, 1);
      } else {
        ++it->second;
      }
    }
  }
  return std::all_of(count.begin(), count.end(), [](const auto& p) { return p.second == 2; });
}

// Wedge state of an edge: 0 = fewer than three triangles on it, 1 = in label order, 2 = in
// order and every wedge at least min_wedge_rad wide; -1 = out of order. A change may be kept
// when no edge it turns goes from >= 1 to -1, or from 2 to 1.
class WedgeGuard {
 public:
  WedgeGuard(const SurfaceMesh& mesh, const LiveStars& stars, double min_wedge_rad)
      : m_(mesh), stars_(stars), wedge_(min_wedge_rad) {}

  void edge_triangles(std::int32_t a, std::int32_t b, std::vector<std::int32_t>& out) {
    stars_.gather(m_.triangles, a, star_);
    out.clear();
    for (std::int32_t t : star_)
      if (has_vertex(m_.triangles[t], b)) out.push_back(t);
  }

  int state(std::int32_t a, std::int32_t b) {
    edge_triangles(a, b, ids_);
    if (ids_.size() < 3) return 0;
    fan_.clear();
    for (std::int32_t t : ids_)
      fan_.push_back({m_.points[third(m_.triangles[t], a, b)], runs(m_.triangles[t], a, b), m_.labels[t]});
    return fan_order_state(m_.points[a], m_.points[b], fan_, wedge_);
  }

  static bool allowed(int before, int after) { return before == 0 || (after >= 1 && (before < 2 || after == 2)); }

 private:
  const SurfaceMesh& m_;
  const LiveStars& stars_;
  double wedge_;
  std::vector<std::int32_t> star_, ids_;
  std::vector<EdgeFanEntry> fan_;
};

}  // namespace labelmesh::meshing::detail
