// Opening narrow wedges of the labelled surface (see wedge_opening.h).
#include "labelmesh/meshing/wedge_opening.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "labelmesh/meshing/wedge_order.h"
#include "move_undo.h"
#include "patch_geometry.h"

namespace labelmesh::meshing {
namespace {

using simplify_detail::cross;
using simplify_detail::dot;
using simplify_detail::kPi;
using simplify_detail::sub;

// p turned by phi (radians, right-handed) about the axis through a along unit u.
Vec3 rotate_about(const Vec3& p, const Vec3& a, const Vec3& u, double phi) {
  const Vec3 v = sub(p, a);
  const Vec3 w = cross(u, v);
  const double c = std::cos(phi), s = std::sin(phi), along = dot(u, v) * (1 - c);
  return {a[0] + v[0] * c + w[0] * s + u[0] * along, a[1] + v[1] * c + w[1] * s + u[1] * along,
          a[2] + v[2] * c + w[2] * s + u[2] * along};
}

double distance(const Vec3& p, const Vec3& q) {
  const Vec3 d = sub(p, q);
  return std::sqrt(dot(d, d));
}

class Opener {
 public:
  Opener(SurfaceMesh& mesh, const WedgeOpenOptions& o)
      : m_(mesh), o_(o), stars_(mesh), guard_(mesh, stars_, 0), origin_(mesh.points),
        target_(o.target_deg * kPi / 180), cos_turn_(std::cos(o.max_normal_turn_deg * kPi / 180)),
        min_tri_(o.min_triangle_angle_deg * kPi / 180) {}

  WedgeOpenReport run() {
    WedgeOpenReport report;
    std::vector<Wedge> narrow = narrow_wedges(m_, o_.target_deg);
    report.narrow_before = static_cast<std::int64_t>(narrow.size());
    if (!narrow.empty()) report.min_wedge_deg_before = narrow.front().angle_deg;
    const std::size_t n = m_.points.size();
    std::vector<std::uint8_t> movable(n, 0), blocked(n, 0), locked(n, 0);
    for (std::size_t v = 0; v < n; ++v) movable[v] = detail::is_patch_interior(m_, stars_, static_cast<std::int32_t>(v), star_);
    for (int round = 0; round < o_.max_rounds && !narrow.empty(); ++round) {
      std::fill(blocked.begin(), blocked.end(), 0);
      std::vector<std::pair<std::int32_t, Vec3>> moved;
      for (const Wedge& w : narrow) {
        std::array<std::int32_t, 2> apex{-1, -1};
        double angle = 0;
        if (!wedge_apexes(w, apex, angle)) continue;
        int k = 0;
        for (std::int32_t c : apex) k += c >= 0 && movable[c] && !locked[c] && !blocked[c];
        if (k == 0) continue;
        const double phi = (target_ - angle + 0.5 * kPi / 180) / k;
        for (int side = 0; side < 2; ++side) {
          const std::int32_t c = apex[side];
          if (c < 0 || !movable[c] || locked[c] || blocked[c]) continue;
          const Vec3 before = m_.points[c];
          if (!try_turn(c, w.a, w.b, side == 0 ? -phi : phi)) continue;
          moved.emplace_back(c, before);
          stars_.gather(m_.triangles, c, star_);
          for (std::int32_t t : star_)
            for (std::int32_t x : m_.triangles[t]) blocked[x] = 1;
        }
      }
      if (moved.empty()) break;
      report.rounds = round + 1;
      report.moves_undone += detail::undo_crossing_moves(m_, stars_, moved, locked, o_.threads);
      report.moves += static_cast<std::int64_t>(moved.size());
      // Moves change no triangle's corners: only the wedges around the moved vertices change.
      if (vertex_tris_.size() == 0) vertex_tris_ = core::vertex_triangles(m_);
      std::vector<std::int32_t> moved_ids;
      moved_ids.reserve(moved.size());
      for (const auto& [c, before] : moved) moved_ids.push_back(c);
      narrow = narrow_wedges_after_moves(m_, o_.target_deg, narrow, moved_ids, vertex_tris_);
    }
    report.narrow_after = static_cast<std::int64_t>(narrow.size());
    if (!narrow.empty()) report.min_wedge_deg_after = narrow.front().angle_deg;
    for (std::size_t v = 0; v < n; ++v) report.max_move_mm = std::max(report.max_move_mm, distance(m_.points[v], origin_[v]));
    return report;
  }

 private:
  // The fan around edge a-b into fan_ (and its triangles into ids_).
  bool gather_fan(std::int32_t a, std::int32_t b) {
    guard_.edge_triangles(a, b, ids_);
    fan_.clear();
    for (std::int32_t t : ids_)
      fan_.push_back({m_.points[detail::third(m_.triangles[t], a, b)], detail::runs(m_.triangles[t], a, b), m_.labels[t]});
    return fan_wedges(m_.points[a], m_.points[b], fan_, wedges_);
  }

  // The third vertices of the two triangles bounding the narrowest wedge of w.label on w's edge,
  // in fan order (the one at the smaller angle first), and that wedge's angle.
  bool wedge_apexes(const Wedge& w, std::array<std::int32_t, 2>& apex, double& angle) {
    if (!gather_fan(w.a, w.b)) return false;
    const FanWedge* best = nullptr;
    for (const FanWedge& fw : wedges_)
      if (fw.label == w.label && (!best || fw.angle_rad < best->angle_rad)) best = &fw;
    if (!best || !(best->angle_rad < target_)) return false;
    apex = {detail::third(m_.triangles[ids_[best->before]], w.a, w.b),
            detail::third(m_.triangles[ids_[best->after]], w.a, w.b)};
    angle = best->angle_rad;
    return true;
  }

  // Over the edges of v's star: the sum of squared shortfalls of the material wedges under the
  // target, and the narrowest of them.
  std::pair<double, double> shortfall() {
    double sum = 0, narrowest = kPi;
    for (const auto& [a, b] : edges_) {
      if (!gather_fan(a, b)) return {1e300, 0};  // degenerate: never better
      for (const FanWedge& fw : wedges_) {
        if (fw.label == 0) continue;
        narrowest = std::min(narrowest, fw.angle_rad);
        if (fw.angle_rad < target_) sum += (target_ - fw.angle_rad) * (target_ - fw.angle_rad);
      }
    }
    return {sum, narrowest};
  }

  // Turns v by phi about the axis a -> b if that is an improvement (see the header); true when
  // kept. Tries phi, then half and a quarter of it.
  bool try_turn(std::int32_t v, std::int32_t a, std::int32_t b, double phi) {
    stars_.gather(m_.triangles, v, star_);
    const std::vector<std::int32_t> star = star_;
    const Vec3 p = m_.points[v];
    const Vec3 pa = m_.points[a];
    Vec3 u = sub(m_.points[b], pa);
    const double ul = std::sqrt(dot(u, u));
    if (!(ul > 0)) return false;
    for (double& x : u) x /= ul;
    edges_.clear();
    old_normals_.clear();
    old_angles_.clear();
    for (std::int32_t t : star) {
      const Triangle& tr = m_.triangles[t];
      for (int c = 0; c < 3; ++c) {
        const std::int32_t x = tr[c], y = tr[(c + 1) % 3];
        edges_.push_back({std::min(x, y), std::max(x, y)});
      }
      old_normals_.push_back(detail::normal_area(m_.points[tr[0]], m_.points[tr[1]], m_.points[tr[2]]).first);
      old_angles_.push_back(detail::min_angle(m_, tr));
    }
    std::sort(edges_.begin(), edges_.end());
    edges_.erase(std::unique(edges_.begin(), edges_.end()), edges_.end());
    const auto [sum_before, narrowest_before] = shortfall();
    states_.clear();
    for (const auto& [x, y] : edges_) states_.push_back(guard_.state(x, y));
    for (int attempt = 0; attempt < 3; ++attempt, phi *= 0.5) {
      const Vec3 q = rotate_about(p, pa, u, phi);
      if (distance(q, origin_[v]) > o_.max_move) continue;
      m_.points[v] = q;
      bool ok = true;
      for (std::size_t i = 0; ok && i < star.size(); ++i) {
        const Triangle& tr = m_.triangles[star[i]];
        const auto [nt, at] = detail::normal_area(m_.points[tr[0]], m_.points[tr[1]], m_.points[tr[2]]);
        ok = at > 0 && dot(nt, old_normals_[i]) >= cos_turn_ &&
             detail::min_angle(m_, tr) >= std::min(old_angles_[i], min_tri_);
      }
      for (std::size_t i = 0; ok && i < edges_.size(); ++i)
        ok = detail::WedgeGuard::allowed(states_[i], guard_.state(edges_[i][0], edges_[i][1]));
      if (ok) {
        const auto [sum_after, narrowest_after] = shortfall();
        ok = sum_after < sum_before * (1 - 1e-6) && narrowest_after >= std::min(narrowest_before, target_);
      }
      if (ok) return true;
      m_.points[v] = p;
    }
    return false;
  }

  SurfaceMesh& m_;
  const WedgeOpenOptions& o_;
  detail::LiveStars stars_;
  detail::WedgeGuard guard_;
  const std::vector<Vec3> origin_;
  double target_, cos_turn_, min_tri_;
  std::vector<std::int32_t> star_, ids_;
  std::vector<EdgeFanEntry> fan_;
  std::vector<FanWedge> wedges_;
  core::Csr vertex_tris_;  // built at the first round: the moves keep every triangle
  std::vector<std::array<std::int32_t, 2>> edges_;
  std::vector<Vec3> old_normals_;
  std::vector<double> old_angles_;
  std::vector<int> states_;
};

}  // namespace

StatusOr<WedgeOpenReport> open_narrow_wedges(SurfaceMesh& mesh, const WedgeOpenOptions& options) {
  if (!(options.target_deg > 0 && options.target_deg < 90))
    return InvalidArgument("open_narrow_wedges: the target must be in (0, 90) degrees");
  if (!(options.max_move > 0)) return InvalidArgument("open_narrow_wedges: max_move must be positive");
  const auto n = static_cast<std::int64_t>(mesh.points.size());
  if (mesh.labels.size() != mesh.triangles.size())
    return InvalidArgument("open_narrow_wedges: one label pair per triangle is needed");
  for (const Triangle& t : mesh.triangles)
    for (std::int32_t v : t)
      if (v < 0 || v >= n) return InvalidArgument("open_narrow_wedges: a triangle references a missing vertex");
  return Opener(mesh, options).run();
}

}  // namespace labelmesh::meshing
