// Tangential relaxation of interface-patch vertices (see patch_relaxation.h).
#include "labelmesh/meshing/patch_relaxation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "move_undo.h"
#include "patch_geometry.h"
#include "slabs.h"
#include "triangle_distance.h"

namespace labelmesh::meshing {
namespace {

using simplify_detail::dot;
using simplify_detail::kPi;
using simplify_detail::sub;

class Relaxer {
 public:
  // `seeds`: when given, round 0 considers only these vertices (not every one). `reference`: the
  // surface as it was when the pass began (moves are projected back onto it), when that is not
  // the mesh as it is now.
  Relaxer(SurfaceMesh& mesh, const PatchRelaxOptions& o, std::vector<std::uint8_t> seeds = {},
          const std::vector<Vec3>* reference = nullptr)
      : m_(mesh), o_(o), seeds_(std::move(seeds)), stars_(mesh), guard_(mesh, stars_, o.min_wedge_deg * kPi / 180),
        reference_(reference ? *reference : mesh.points), cos_turn_(std::cos(o.max_normal_turn_deg * kPi / 180)),
        cos_fold_(std::cos(o.max_star_fold_deg * kPi / 180)), gain_(o.min_gain_deg * kPi / 180) {}

  // A block's slab along `axis`, [lo, hi): no vertex is moved outside it (relax_in_blocks).
  void keep_in_slab(int axis, double lo, double hi) {
    slab_axis_ = axis;
    slab_lo_ = lo;
    slab_hi_ = hi;
  }

  PatchRelaxReport run() {
    PatchRelaxReport report;
    report.min_angle_deg_before = detail::surface_min_angle_deg(m_);
    const auto n = static_cast<std::int32_t>(m_.points.size());
    std::vector<std::uint8_t> eligible(m_.points.size(), 0), blocked(m_.points.size(), 0);
    std::vector<std::uint8_t> locked(m_.points.size(), 0);
    curve_.assign(m_.points.size(), {-1, -1});
    for (std::int32_t v = 0; v < n; ++v) {
      eligible[v] = detail::is_patch_interior(m_, stars_, v, star_);
      if (!eligible[v] && o_.relax_curves) eligible[v] = curve_neighbours(v, curve_[v]);
    }
    std::vector<std::uint8_t> active = seeds_;  // round 0: every vertex, or the seeds
    if (active.size() != m_.points.size()) active.assign(m_.points.size(), 1);
    for (int round = 0; round < o_.max_rounds; ++round) {
      // After the first round only the vertices next to a move can gain.
      std::vector<std::pair<double, std::int32_t>> order;
      for (std::int32_t v = 0; v < n; ++v)
        if (eligible[v] && !locked[v] && active[v]) {
          stars_.gather(m_.triangles, v, star_);
          const double a = star_min_angle(star_);
          if (a < kConsider) order.emplace_back(a, v);
        }
      std::sort(order.begin(), order.end());
      std::fill(blocked.begin(), blocked.end(), 0);
      std::vector<std::pair<std::int32_t, Vec3>> moved;  // vertex, position before this round
      for (const auto& [angle, v] : order) {
        if (blocked[v]) continue;
        const Vec3 before = m_.points[v];
        if (!try_move(v)) continue;
        moved.emplace_back(v, before);
        stars_.gather(m_.triangles, v, star_);
        for (std::int32_t t : star_)
          for (std::int32_t w : m_.triangles[t]) blocked[w] = 1;
      }
      if (moved.empty()) break;
      report.rounds = round + 1;
      report.moves_undone += detail::undo_crossing_moves(m_, stars_, moved, locked, o_.threads);
      report.moves += static_cast<std::int64_t>(moved.size());
      std::fill(active.begin(), active.end(), 0);
      for (const auto& [v, p] : moved) {
        stars_.gather(m_.triangles, v, star_);
        for (std::int32_t t : star_)
          for (std::int32_t w : m_.triangles[t]) active[w] = 1;
      }
    }
    for (std::int32_t v = 0; v < n; ++v) {
      const Vec3 d = sub(m_.points[v], reference_[v]);
      report.max_move_mm = std::max(report.max_move_mm, std::sqrt(dot(d, d)));
    }
    report.min_angle_deg_after = detail::surface_min_angle_deg(m_);
    return report;
  }

 private:
  static constexpr double kConsider = 45.0 * kPi / 180;  // stars with a smaller angle
  // Star triangles with a smaller angle are left out of the fold test.
  static constexpr double kFoldShape = 20.0 * kPi / 180;


  // One acos per star: the smallest angle has the largest cosine.
  double star_min_angle(const std::vector<std::int32_t>& star) const {
    double largest_cos = -1;
    for (std::int32_t t : star) {
      const Triangle& tr = m_.triangles[t];
      largest_cos = std::max(largest_cos, simplify_detail::min_angle_cos(m_.points[tr[0]], m_.points[tr[1]], m_.points[tr[2]]));
    }
    return star.empty() ? kPi : std::acos(largest_cos);
  }

  // The label pairs of the triangles on edge a-b, sorted, into out; false for a patch-interior
  // edge (two triangles of one label pair).
  bool curve_edge(std::int32_t a, std::int32_t b, std::vector<LabelPair>& out) {
    guard_.edge_triangles(a, b, ids_);
    out.clear();
    for (std::int32_t t : ids_) out.push_back(m_.labels[t]);
    std::sort(out.begin(), out.end());
    return !(out.size() == 2 && out[0] == out[1]);
  }

  // A vertex inside one junction curve: not frozen, exactly two of its edges on junction curves,
  // both with the same label pairs around them (not a point where curves meet). Its two
  // neighbours along the curve into ends.
  bool curve_neighbours(std::int32_t v, std::array<std::int32_t, 2>& ends) {
    if (!m_.node_classes.empty() && m_.node_classes[v] == NodeClass::kFrozen) return false;
    stars_.gather(m_.triangles, v, star_);
    std::vector<std::int32_t> around;
    for (std::int32_t t : star_)
      for (std::int32_t w : m_.triangles[t])
        if (w != v) around.push_back(w);
    std::sort(around.begin(), around.end());
    around.erase(std::unique(around.begin(), around.end()), around.end());
    int found = 0;
    std::vector<LabelPair> pairs, first;
    for (std::int32_t w : around) {
      if (!curve_edge(v, w, pairs)) continue;
      if (found == 2) return false;
      if (found == 0) {
        first = pairs;
      } else if (pairs != first) {
        return false;
      }
      ends[found++] = w;
    }
    return found == 2;
  }

  // Moves a curve vertex along its curve toward the mid-point of its two curve neighbours, onto
  // the curve as it was (the two reference segments); kept when it raises its star's smallest
  // angle, turns no triangle much and keeps every fan of the star in label order.
  bool try_move_curve(std::int32_t v, const std::array<std::int32_t, 2>& ends) {
    stars_.gather(m_.triangles, v, star_);
    const std::vector<std::int32_t> star = star_;
    const Vec3 p = m_.points[v];
    const Vec3 &e0 = m_.points[ends[0]], &e1 = m_.points[ends[1]];
    Vec3 target;
    for (int d = 0; d < 3; ++d) target[d] = p[d] + o_.step * ((e0[d] + e1[d]) / 2 - p[d]);
    Vec3 projected = target;
    double best = -1;
    for (std::int32_t e : ends) {
      const Vec3 q = closest_on_segment(target, reference_[v], reference_[e]);
      const Vec3 d = sub(q, target);
      if (best < 0 || dot(d, d) < best) {
        best = dot(d, d);
        projected = q;
      }
    }
    old_normals_.clear();
    thin_.assign(star.size(), 0);  // a curve vertex's triangles all keep their own normal
    sides_.clear();
    for (std::int32_t t : star) {
      const Triangle& tr = m_.triangles[t];
      old_normals_.push_back(detail::normal_area(m_.points[tr[0]], m_.points[tr[1]], m_.points[tr[2]]).first);
      for (int c = 0; c < 3; ++c) sides_.push_back({std::min(tr[c], tr[(c + 1) % 3]), std::max(tr[c], tr[(c + 1) % 3])});
    }
    std::sort(sides_.begin(), sides_.end());
    sides_.erase(std::unique(sides_.begin(), sides_.end()), sides_.end());
    states_.clear();
    for (const auto& [a, b] : sides_) states_.push_back(guard_.state(a, b));
    const double before = star_min_angle(star);
    if (!in_slab(projected)) return false;
    m_.points[v] = projected;
    const bool ok = star_min_angle(star) > before + gain_ && star_passes_guards(star);
    if (!ok) m_.points[v] = p;
    return ok;
  }

  bool in_slab(const Vec3& p) const {
    return slab_axis_ < 0 || (p[slab_axis_] >= slab_lo_ && p[slab_axis_] < slab_hi_);
  }

  static Vec3 closest_on_segment(const Vec3& x, const Vec3& a, const Vec3& b) {
    const Vec3 d = sub(b, a);
    const double l2 = dot(d, d);
    const double s = l2 > 0 ? std::clamp(dot(sub(x, a), d) / l2, 0.0, 1.0) : 0.0;
    return {a[0] + s * d[0], a[1] + s * d[1], a[2] + s * d[2]};
  }

  // Moves v if that improves its star; true when moved. Candidates, each at a full, a half and
  // a quarter step within the tangent plane and then projected back onto the surface as it was:
  // - the area-weighted centroid of the star (Laplacian relaxation);
  // - the mean of the apexes that would make each star triangle equilateral over its far edge
  //   (angle-based smoothing, after Zhou and Shimada 2000): it pushes a vertex that sits too close
  //   to a far edge (a cap on a junction curve) away from it, where the centroid may not.
  // The candidate kept is the one with the largest smallest angle of the star that passes every
  // guard; it must beat the angle before by min_gain_deg.
  bool try_move(std::int32_t v) {
    if (curve_[v][0] >= 0) return try_move_curve(v, curve_[v]);
    stars_.gather(m_.triangles, v, star_);
    const std::vector<std::int32_t> star = star_;
    const Vec3 p = m_.points[v];
    Vec3 centroid{0, 0, 0}, normal{0, 0, 0};
    double area = 0;
    old_normals_.clear();
    for (std::int32_t t : star) {
      const Triangle& tr = m_.triangles[t];
      const auto [nt, at] = detail::normal_area(m_.points[tr[0]], m_.points[tr[1]], m_.points[tr[2]]);
      old_normals_.push_back(nt);
      for (int d = 0; d < 3; ++d) {
        centroid[d] += at * (m_.points[tr[0]][d] + m_.points[tr[1]][d] + m_.points[tr[2]][d]) / 3;
        normal[d] += at * nt[d];
      }
      area += at;
    }
    const double nl = std::sqrt(dot(normal, normal));
    if (!(area > 0) || !(nl > 0)) return false;
    for (int d = 0; d < 3; ++d) {
      centroid[d] /= area;
      normal[d] /= nl;
    }
    // A corner or crease: keep it. A thin triangle's normal says little about the surface (a cap
    // on a junction curve tilts with its apex), so only the star's well-shaped triangles count.
    thin_.assign(star.size(), 0);
    for (std::size_t i = 0; i < star.size(); ++i) {
      thin_[i] = detail::min_angle(m_, m_.triangles[star[i]]) < kFoldShape;
      if (dot(old_normals_[i], normal) < cos_fold_ && !thin_[i]) return false;
    }
    star_normal_ = normal;
    // Junction edges whose fans the move turns: the far edges of the star, oriented so that v
    // lies to their left (seen along the normal).
    sides_.clear();
    for (std::int32_t t : star) {
      const Triangle& tr = m_.triangles[t];
      for (int c = 0; c < 3; ++c)
        if (tr[c] == v) sides_.push_back({tr[(c + 1) % 3], tr[(c + 2) % 3]});
    }
    Vec3 apex{0, 0, 0};
    for (const auto& [a, b] : sides_) {
      const Vec3 &pa = m_.points[a], &pb = m_.points[b];
      const Vec3 e = sub(pb, pa);
      const Vec3 left{normal[1] * e[2] - normal[2] * e[1], normal[2] * e[0] - normal[0] * e[2],
                      normal[0] * e[1] - normal[1] * e[0]};  // |left| = |e| in the tangent plane
      const double h = std::sqrt(3.0) / 2 * std::sqrt(dot(e, e)) / std::max(std::sqrt(dot(left, left)), 1e-300);
      for (int d = 0; d < 3; ++d) apex[d] += (pa[d] + pb[d]) / 2 + h * left[d];
    }
    for (int d = 0; d < 3; ++d) apex[d] /= static_cast<double>(sides_.size());
    const double before = star_min_angle(star);
    // The candidates that beat the angle before, best first (ties in the order tried); the
    // guards, which cost more than the angles, run until one passes.
    candidates_.clear();
    for (int g = 0; g < (o_.angle_based ? 2 : 1); ++g) {
      const Vec3& goal = g == 0 ? centroid : apex;
      Vec3 step = sub(goal, p);
      const double along = dot(step, normal);
      for (int d = 0; d < 3; ++d) step[d] -= along * normal[d];
      for (const double fraction : {o_.step * 2, o_.step, o_.step / 2}) {
        if (fraction > 1) continue;
        const Vec3 target{p[0] + fraction * step[0], p[1] + fraction * step[1], p[2] + fraction * step[2]};
        m_.points[v] = project_onto_reference(target, star);
        const double angle = star_min_angle(star);
        if (angle > before + gain_ && in_slab(m_.points[v])) candidates_.push_back({angle, m_.points[v]});
      }
    }
    m_.points[v] = p;
    if (candidates_.empty()) return false;
    // The junction fans on the far edges as they are, for the wedge guard.
    states_.clear();
    for (const auto& [a, b] : sides_) states_.push_back(guard_.state(a, b));
    std::stable_sort(candidates_.begin(), candidates_.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    for (const auto& [angle, point] : candidates_) {
      m_.points[v] = point;
      if (star_passes_guards(star)) return true;
    }
    m_.points[v] = p;
    return false;
  }

  // Back onto the surface as it was: the closest point of the star at the reference positions.
  Vec3 project_onto_reference(const Vec3& target, const std::vector<std::int32_t>& star) const {
    double best = -1;
    Vec3 projected = target;
    for (std::int32_t t : star) {
      const Triangle& tr = m_.triangles[t];
      const Vec3 q = detail::closest_point_on_triangle(target, reference_[tr[0]], reference_[tr[1]], reference_[tr[2]]);
      const Vec3 e = sub(q, target);
      const double d2 = dot(e, e);
      if (best < 0 || d2 < best) {
        best = d2;
        projected = q;
      }
    }
    return projected;
  }

  // With v at its trial position: no star triangle degenerate or turned by more than
  // max_normal_turn_deg (against old_normals_), and every junction fan on the edges in sides_
  // (a patch vertex's far edges, a curve vertex's every star edge; states_) still in label order.
  bool star_passes_guards(const std::vector<std::int32_t>& star) {
    for (std::size_t i = 0; i < star.size(); ++i) {
      const Triangle& tr = m_.triangles[star[i]];
      const auto [nt, at] = detail::normal_area(m_.points[tr[0]], m_.points[tr[1]], m_.points[tr[2]]);
      if (!(at > 0)) return false;
      // A thin triangle's own normal is no reference (a cap's tilts with its apex, or points
      // backwards when the apex lies across its edge): it must end up facing like the star's
      // well-shaped triangles, as the fold test above asks of them.
      if (thin_[i] ? dot(nt, star_normal_) < cos_fold_ : dot(nt, old_normals_[i]) < cos_turn_) return false;
    }
    for (std::size_t i = 0; i < sides_.size(); ++i)
      if (!detail::WedgeGuard::allowed(states_[i], guard_.state(sides_[i][0], sides_[i][1]))) return false;
    return true;
  }

  SurfaceMesh& m_;
  const PatchRelaxOptions& o_;
  std::vector<std::uint8_t> seeds_;
  int slab_axis_ = -1;
  double slab_lo_ = 0, slab_hi_ = 0;
  detail::LiveStars stars_;
  detail::WedgeGuard guard_;
  const std::vector<Vec3> reference_;
  double cos_turn_, cos_fold_, gain_;
  std::vector<std::int32_t> star_, ids_;
  std::vector<std::array<std::int32_t, 2>> curve_;  // curve neighbours of curve vertices
  std::vector<Vec3> old_normals_;
  std::vector<std::uint8_t> thin_;  // per star triangle: thin before the move (patch vertices only)
  Vec3 star_normal_{0, 0, 0};       // a patch vertex's normal, from its star before the move
  std::vector<std::pair<double, Vec3>> candidates_;  // try_move's: star's smallest angle, position
  std::vector<std::array<std::int32_t, 2>> sides_;
  std::vector<int> states_;
};

// In slabs (slabs.h), in parallel: each block relaxes the vertices of its slab that no other
// slab's vertex neighbours, with the rest of its triangles frozen, and keeps them in the slab
// (half-open along the axis). So every triangle a block changes has all its corners in its slab
// and cannot meet another block's; the star of a vertex it moves, the fans on its far edges (the
// wedge guard's) and every triangle a moved star could cross all lie in the block, and no other
// block moves a vertex of them: a vertex next to another slab's is pinned in every block. Then
// one run over the whole surface starts from the pinned vertices.
// The cut depends on the surface only, so the result does not depend on the thread count.
PatchRelaxReport relax_in_blocks(SurfaceMesh& mesh, const PatchRelaxOptions& options) {
  const detail::Slabs sl = detail::slabs_of(mesh, options.block_triangles);
  const int axis = sl.axis;
  const std::vector<Vec3> start = mesh.points;
  PatchRelaxReport report;
  report.min_angle_deg_before = detail::surface_min_angle_deg(mesh);
  std::vector<PatchRelaxReport> reports(static_cast<std::size_t>(sl.count()));
  PatchRelaxOptions o = options;
  o.block_triangles = 0;
  o.threads = 1;
  // Written apart from the mesh, which other blocks still read: a vertex free in one block may
  // be another's (pinned) corner where it lies on their cut.
  std::vector<Vec3> relaxed = start;
  detail::for_each_block(mesh, sl, options.threads, [&](std::int64_t j, SurfaceMesh& sub, const std::vector<std::int32_t>& ids) {
    Relaxer relaxer(sub, o);
    relaxer.keep_in_slab(axis, j == 0 ? -HUGE_VAL : sl.cuts[j - 1], j + 1 == sl.count() ? HUGE_VAL : sl.cuts[j]);
    reports[static_cast<std::size_t>(j)] = relaxer.run();
    // Each free vertex is one slab's: no two blocks write the same point.
    for (std::size_t v = 0; v < ids.size(); ++v)
      if (sl.free_in(ids[v], j)) relaxed[ids[v]] = sub.points[v];
  });
  mesh.points = std::move(relaxed);
  for (const PatchRelaxReport& r : reports) {
    report.moves += r.moves;
    report.moves_undone += r.moves_undone;
    report.rounds = std::max(report.rounds, r.rounds);
  }
  // The seams: the pinned vertices, and from them whatever their moves free; moves are projected
  // onto the surface as it was before the blocks.
  const PatchRelaxReport seams = Relaxer(mesh, options, sl.crossing, &start).run();
  report.moves += seams.moves;
  report.moves_undone += seams.moves_undone;
  report.rounds = std::max(report.rounds, seams.rounds);
  for (std::size_t v = 0; v < start.size(); ++v) {
    const Vec3 d = sub(mesh.points[v], start[v]);
    report.max_move_mm = std::max(report.max_move_mm, std::sqrt(dot(d, d)));
  }
  report.min_angle_deg_after = seams.min_angle_deg_after;  // the seams' run measured the whole surface
  return report;
}

}  // namespace

StatusOr<PatchRelaxReport> relax_patch_vertices(SurfaceMesh& mesh, const PatchRelaxOptions& options) {
  if (!(options.step > 0 && options.step <= 1))
    return InvalidArgument("relax_patch_vertices: step must be in (0, 1]");
  const auto n = static_cast<std::int64_t>(mesh.points.size());
  if (mesh.labels.size() != mesh.triangles.size())
    return InvalidArgument("relax_patch_vertices: one label pair per triangle is needed");
  for (const Triangle& t : mesh.triangles)
    for (std::int32_t v : t)
      if (v < 0 || v >= n) return InvalidArgument("relax_patch_vertices: a triangle references a missing vertex");
  if (options.block_triangles > 0 && static_cast<std::int64_t>(mesh.triangles.size()) > options.block_triangles)
    return relax_in_blocks(mesh, options);
  return Relaxer(mesh, options).run();
}

}  // namespace labelmesh::meshing
