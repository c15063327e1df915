// Cap removal by splitting the opposite edge at the apex (see cap_removal.h).
//
// For a cap t = (p, u, w) with p on edge u-w, every other triangle s = (a, b, x) on that edge
// ({a, b} = {u, w}, in s's own winding) becomes (a, p, x) and (p, b, x), and t goes. For the
// regions on t's two sides, t and its neighbour across u-w form a quad whose diagonal moves
// from u-w to p-x (an edge flip); every other region around u-w sees p inserted into the edge.
// Windings are kept, so each region's boundary stays closed and consistently oriented.
#include "labelmesh/meshing/cap_removal.h"

#include <algorithm>
#include <queue>
#include <vector>

#include "live_stars.h"
#include "simplify/geometry.h"

namespace labelmesh::meshing {
namespace {

using detail::has_vertex;
using simplify_detail::cross;
using simplify_detail::dot;
using simplify_detail::sub;

struct Candidate {
  double d2;  // squared distance of the apex to its edge
  std::int32_t tri;
  int corner;  // the apex's position in the triangle
  std::uint32_t version;
  bool operator<(const Candidate& o) const { return d2 > o.d2; }  // flattest on top
};

class CapRemover {
 public:
  // Removals allowed per cap found in the input: a safety net, since each chain of removals
  // ends by itself (see remove()). On the cut ball 40 the removals went from 62 to 81 (233
  // caps found) when the split triangles were allowed to be caps.
  static constexpr std::int64_t kBudgetPerCap = 8;

  CapRemover(SurfaceMesh& mesh, double max_distance, const std::vector<std::int32_t>& locked)
      : m_(mesh), eps2_(max_distance * max_distance), locked_(locked), stars_(mesh), alive_(stars_.alive) {
    version_.assign(m_.triangles.size(), 0);
  }

  CapRemovalReport run() {
    for (std::size_t t = 0; t < m_.triangles.size(); ++t) push_caps(static_cast<std::int32_t>(t));
    report_.caps_found = static_cast<std::int64_t>(queue_.size());
    // Removals may make new caps (see remove()); a budget ends the cascade.
    std::int64_t budget = kBudgetPerCap * report_.caps_found + 16;
    while (!queue_.empty() && budget-- > 0) {
      const Candidate c = queue_.top();
      queue_.pop();
      if (!alive_[c.tri] || version_[c.tri] != c.version) continue;
      if (remove(c.tri, c.corner)) {
        ++report_.caps_removed;
      } else {
        ++report_.caps_kept;
      }
    }
    compact();
    auto& c = report_.changed_vertices;
    std::sort(c.begin(), c.end());
    c.erase(std::unique(c.begin(), c.end()), c.end());
    return report_;
  }

 private:
  // The squared distance of corner c of tr to the inside of its opposite edge, or -1 when the
  // corner is no cap's apex (farther than max_distance, or its foot outside the edge).
  double apex_distance2(const Triangle& tr, int c) const {
    const Vec3& q = m_.points[tr[c]];
    const Vec3& a = m_.points[tr[(c + 1) % 3]];
    const Vec3 d = sub(m_.points[tr[(c + 2) % 3]], a);
    const double l2 = dot(d, d);
    if (!(l2 > 0)) return -1;
    const double s = dot(sub(q, a), d) / l2;
    if (!(s > 0 && s < 1)) return -1;
    const Vec3 off = sub(q, {a[0] + s * d[0], a[1] + s * d[1], a[2] + s * d[2]});
    const double d2 = dot(off, off);
    return d2 <= eps2_ ? d2 : -1;
  }
  bool is_cap(const Triangle& tr) const {
    return apex_distance2(tr, 0) >= 0 || apex_distance2(tr, 1) >= 0 || apex_distance2(tr, 2) >= 0;
  }

  // True when every cap corner of tr has an opposite edge shorter than sqrt(base2) (by 0.1%).
  bool caps_shorter(const Triangle& tr, double base2) const {
    for (int c = 0; c < 3; ++c) {
      if (apex_distance2(tr, c) < 0) continue;
      const Vec3 e = sub(m_.points[tr[(c + 2) % 3]], m_.points[tr[(c + 1) % 3]]);
      if (!(dot(e, e) < 0.998 * base2)) return false;
    }
    return true;
  }

  // Queues every corner of t that is the apex of a cap.
  void push_caps(std::int32_t t) {
    for (int c = 0; c < 3; ++c) {
      const double d2 = apex_distance2(m_.triangles[t], c);
      if (d2 >= 0) queue_.push({d2, t, c, version_[t]});
    }
  }

  bool locked(std::int32_t v) const { return std::binary_search(locked_.begin(), locked_.end(), v); }

  void star(std::int32_t v, std::vector<std::int32_t>& out) const { stars_.gather(m_.triangles, v, out); }

  // The corner i of tr whose edge tr[i] -> tr[i + 1] is u-w in either direction.
  static int edge_start(const Triangle& tr, std::int32_t u, std::int32_t w) {
    for (int i = 0; i < 3; ++i) {
      const std::int32_t a = tr[i], b = tr[(i + 1) % 3];
      if ((a == u && b == w) || (a == w && b == u)) return i;
    }
    return 0;  // not reached: callers pass triangles on u-w
  }

  static std::int32_t third(const Triangle& t, std::int32_t a, std::int32_t b) {
    for (std::int32_t v : t)
      if (v != a && v != b) return v;
    return -1;
  }

  bool remove(std::int32_t t, int corner) {
    const Triangle cap = m_.triangles[t];
    const std::int32_t p = cap[corner], u = cap[(corner + 1) % 3], w = cap[(corner + 2) % 3];
    if (locked(p) || locked(u) || locked(w)) return false;
    star(u, star_u_);
    edge_.clear();
    for (std::int32_t s : star_u_)
      if (s != t && has_vertex(m_.triangles[s], w)) edge_.push_back(s);
    if (edge_.empty()) return false;  // an open edge: nothing to split
    // Labels around p, and labels of the edge's other triangles that are not the cap's.
    star(p, star_p_);
    labels_p_.clear();
    for (std::int32_t s : star_p_) labels_p_.insert(labels_p_.end(), m_.labels[s].begin(), m_.labels[s].end());
    const LabelPair& own = m_.labels[t];
    x_.clear();
    for (std::int32_t s : edge_) {
      const std::int32_t x = third(m_.triangles[s], u, w);
      if (x < 0 || x == p) return false;  // duplicate triangles: leave them to validation
      if (locked(x)) return false;
      for (Label l : m_.labels[s]) {
        if (l == own[0] || l == own[1]) continue;
        if (std::find(labels_p_.begin(), labels_p_.end(), l) != labels_p_.end()) return false;  // pinch
      }
      for (std::int32_t q : star_p_)
        if (has_vertex(m_.triangles[q], x)) return false;  // edge p-x exists
      if (std::find(x_.begin(), x_.end(), x) != x_.end()) return false;
      if (!(dot(sub(m_.points[x], m_.points[p]), sub(m_.points[x], m_.points[p])) > eps2_))
        return false;  // p-x would be shorter than max_distance: a weld's job, not a split's
      x_.push_back(x);
    }
    // The split triangles keep their normal's direction. They may be caps themselves: where
    // both curves of a four-label line hold vertices on the same line, the removals cascade
    // along it (each new cap is queued). A new cap's edge must be shorter than this cap's, so
    // that no chain of removals cycles (four nearly collinear points would otherwise flip their
    // diagonal back and forth); the budget in run() bounds the rest.
    const double base2 = dot(sub(m_.points[w], m_.points[u]), sub(m_.points[w], m_.points[u]));
    if (!(dot(sub(m_.points[u], m_.points[p]), sub(m_.points[u], m_.points[p])) > eps2_) ||
        !(dot(sub(m_.points[w], m_.points[p]), sub(m_.points[w], m_.points[p])) > eps2_))
      return false;  // p next to an end: the new edges would be shorter than max_distance
    for (std::int32_t s : edge_) {
      const Triangle& tr = m_.triangles[s];
      const int ia = edge_start(tr, u, w);
      const std::int32_t ai = tr[ia], bi = tr[(ia + 1) % 3], xi = tr[(ia + 2) % 3];
      const Vec3& a = m_.points[ai];
      const Vec3& b = m_.points[bi];
      const Vec3& x = m_.points[xi];
      const Vec3& q = m_.points[p];
      const Vec3 n0 = cross(sub(b, a), sub(x, a));
      if (!(dot(cross(sub(q, a), sub(x, a)), n0) > 0) || !(dot(cross(sub(b, q), sub(x, q)), n0) > 0))
        return false;
      if (!caps_shorter({ai, p, xi}, base2) || !caps_shorter({p, bi, xi}, base2)) return false;
    }
    // Apply: split each triangle of the edge at p, drop the cap.
    alive_[t] = 0;
    report_.changed_vertices.insert(report_.changed_vertices.end(), {p, u, w});
    report_.changed_vertices.insert(report_.changed_vertices.end(), x_.begin(), x_.end());
    for (std::int32_t s : edge_) {
      const Triangle tr = m_.triangles[s];
      const int ia = edge_start(tr, u, w);
      const std::int32_t a = tr[ia], b = tr[(ia + 1) % 3], x = tr[(ia + 2) % 3];
      m_.triangles[s] = {a, p, x};
      ++version_[s];
      const auto n = static_cast<std::int32_t>(m_.triangles.size());
      m_.triangles.push_back({p, b, x});
      m_.labels.push_back(m_.labels[s]);
      alive_.push_back(1);
      version_.push_back(0);
      stars_.add(p, s);
      stars_.add(p, n);
      stars_.add(x, n);
      stars_.add(b, n);
      ++report_.triangles_split;
      push_caps(s);
      push_caps(n);
    }
    return true;
  }

  void compact() {
    std::size_t out = 0;
    for (std::size_t t = 0; t < m_.triangles.size(); ++t) {
      if (!alive_[t]) continue;
      m_.triangles[out] = m_.triangles[t];
      m_.labels[out] = m_.labels[t];
      ++out;
    }
    m_.triangles.resize(out);
    m_.labels.resize(out);
  }

  SurfaceMesh& m_;
  const double eps2_;
  const std::vector<std::int32_t>& locked_;
  detail::LiveStars stars_;
  std::vector<std::uint8_t>& alive_;
  std::vector<std::uint32_t> version_;
  std::priority_queue<Candidate> queue_;
  CapRemovalReport report_;
  std::vector<std::int32_t> star_u_, star_p_, edge_, x_;
  std::vector<Label> labels_p_;
};

}  // namespace

StatusOr<CapRemovalReport> remove_caps(SurfaceMesh& mesh, const CapRemovalOptions& options) {
  if (!(options.max_distance > 0))
    return InvalidArgument("remove_caps: max_distance must be > 0");
  if (mesh.labels.size() != mesh.triangles.size())
    return InvalidArgument("remove_caps: one label pair per triangle expected");
  const auto n = static_cast<std::int64_t>(mesh.points.size());
  for (const Triangle& t : mesh.triangles)
    for (std::int32_t v : t)
      if (v < 0 || v >= n) return InvalidArgument("remove_caps: a triangle references a missing vertex");
  if (!std::is_sorted(options.locked_vertices.begin(), options.locked_vertices.end()))
    return InvalidArgument("remove_caps: locked_vertices must be ascending");
  CapRemover remover(mesh, options.max_distance, options.locked_vertices);
  return remover.run();
}

}  // namespace labelmesh::meshing
