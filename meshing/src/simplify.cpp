// Quadric-error-metric edge-collapse simplification of a labelled non-manifold surface
// (Garland and Heckbert, "Surface simplification using quadric error metrics", SIGGRAPH 1997;
// Reitinger, Bornik and Beichel, WSCG 2005, section 5).
//
// Passes:
// 1. Stars: vertex -> incident triangles in one flat array (CSR); a vertex whose star changes gets
//    a fresh range appended at the end, and the array is rebuilt when it has doubled.
// 2. Classification from the label pairs (not only from node_classes). Around each vertex the
//    incident edges are grouped: an edge is *regular* (two triangles, same label pair, opposite
//    orientation), *junction* (3+ triangles with pairwise distinct label pairs: where 3+ labels
//    meet, or two labels meet the background) or *singular* (anything else, e.g. regions touching
//    only diagonally). A vertex is
//      free  - only regular edges and its star is one fan (a disc inside one interface patch);
//      curve - exactly two junction edges with the same label-pair set, no singular edge, and its
//              star splits into one fan per sector between them;
//      fixed - everything else: junction-curve meeting points, singular neighbourhoods, kFrozen.
//    Collapses keep these classes: free vertices may collapse into any neighbour along a regular
//    edge (to the optimal point when both are free), curve vertices only along their junction edge
//    into the next curve or fixed vertex (to the best point on that edge), fixed vertices never
//    move. So junction curves are simplified only along themselves and keep their end points.
// 3. Quadrics: per vertex the area-weighted planes of its triangles, plus, for junction edges,
//    Garland-Heckbert constraint planes through the edge, perpendicular to each incident triangle
//    (weight feature_weight * length^2), so junction curves keep their shape.
// 4. A binary heap of edges ordered by quadric cost, with lazy invalidation by per-vertex version
//    counters. A popped collapse (remove r, keep k, move k to p) is checked for
//    - topology: the generalised link condition (common neighbours of r and k are exactly the
//      opposite vertices of the triangles on the edge), no duplicate triangle, and for each
//      opposite vertex a the merged edge (k, a) carries the same multiset of label pairs as (k, a)
//      did - which keeps every region closed and oriented, keeps every label pair and patch, and
//      creates no new contact between labels;
//    - geometry: no normal turning more than max_normal_change_deg, no degenerate triangle, the
//      minimum-angle guard, and no intersection of the new triangles with nearby ones (uniform
//      hash grid of triangle boxes, exact CGAL EPICK predicates behind cheap double-precision
//      separating-plane filters; sharing vertices or an edge is allowed). A collapse inside one
//      plane (common on the raw surface) re-triangulates the same region and skips the search.
//    The geometric checks run first because they reject most often. Placement: the quadric
//    optimum (3x3 solve, else the best point on the edge) for free-free collapses, shifted along
//    the volume gradient so the star's enclosed volume is kept (Lindstrom-Turk style); the best
//    point on the edge for curve-curve collapses; the fixed/curve end point otherwise.
// 5. Compaction: dead triangles and unused points are dropped, node_classes remapped.
//
// Performance notes: flat arrays, a 4-ary heap of 16-byte entries, stars appended to one array
// and rebuilt when it doubles, work buffers reused across collapses, the grid bulk-loaded with
// each cell's entries contiguous and updated in place as triangles move (finest cell 4 mean edge
// lengths; rebuilt when half of the triangles are gone; an occupancy bitmap skips empty cells
// and the cells of a query are prefetched together), candidates filtered on the grid's float
// boxes and read from a per-triangle record of ids and positions (one cache miss each), the
// separation filters working on per-triangle planes computed once per query.//
// Files (meshing/src/simplify/): quadric.h (the error metric), triangle_grid.h (spatial index of
// triangle boxes), tri_tri.h/.cpp (the exact triangle-triangle test), quad_heap.h (the queue),
// classify.cpp (pass 2 and 3: vertex classes, quadrics, initial heap), simplifier.h (the state);
// this file holds the collapse loop (passes 1, 4 and 5).
#include "labelmesh/meshing/simplify.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "labelmesh/core/side_components.h"
#include "simplify/blocks.h"
#include "simplify/simplifier.h"

namespace labelmesh::meshing {

namespace simplify_detail {

void Simplifier::rebuild_stars() {
  const std::size_t n = P_.size();
  star_begin_.assign(n, 0);
  star_size_.assign(n, 0);
  std::int64_t total = 0;
  for (std::size_t t = 0; t < T_.size(); ++t) {
    if (!alive_[t]) continue;
    for (int c = 0; c < 3; ++c) ++star_size_[T_[t][c]];
    total += 3;
  }
  std::int64_t acc = 0;
  for (std::size_t v = 0; v < n; ++v) {
    star_begin_[v] = acc;
    acc += star_size_[v];
    star_size_[v] = 0;
  }
  refs_.resize(total);
  for (std::size_t t = 0; t < T_.size(); ++t) {
    if (!alive_[t]) continue;
    for (int c = 0; c < 3; ++c) {
      const std::int32_t v = T_[t][c];
      refs_[star_begin_[v] + star_size_[v]++] = static_cast<std::int32_t>(t);
    }
  }
  refs_rebuild_at_ = std::max<std::size_t>(2 * refs_.size(), 1024);
  if (refs_.capacity() < refs_rebuild_at_) refs_.reserve(refs_rebuild_at_ + 64);
}

bool Simplifier::placement(std::int32_t a, std::int32_t b, Placement& out) const {
  const std::uint8_t ka = kind_[a], kb = kind_[b];
  Quadric q = quadric_[a];
  q += quadric_[b];
  if (ka == kFree && kb == kFree) {
    out.keep = b;
    out.remove = a;
    Vec3 best = q.segment_minimum(P_[a], P_[b]);
    double best_cost = q.eval(best);
    Vec3 opt;
    if (q.optimum(opt)) {
      const Vec3 mid{(P_[a][0] + P_[b][0]) / 2, (P_[a][1] + P_[b][1]) / 2, (P_[a][2] + P_[b][2]) / 2};
      const Vec3 d = sub(opt, mid), e = sub(P_[a], P_[b]);
      if (dot(d, d) <= dot(e, e)) {
        const double c = q.eval(opt);
        if (c < best_cost) {
          best = opt;
          best_cost = c;
        }
      }
    }
    out.p = best;
    out.cost = best_cost;
  } else {
    if (ka == kFree) {
      out.keep = b;
      out.remove = a;
      out.p = P_[b];
    } else if (kb == kFree) {
      out.keep = a;
      out.remove = b;
      out.p = P_[a];
    } else if (!feature_edge(a, b)) {
      return false;  // an edge across a patch between two curve/fixed vertices
    } else if (ka == kCurve && kb == kCurve) {
      out.keep = b;
      out.remove = a;
      out.p = q.segment_minimum(P_[a], P_[b]);
    } else if (ka == kCurve) {
      out.keep = b;
      out.remove = a;
      out.p = P_[b];
    } else if (kb == kCurve) {
      out.keep = a;
      out.remove = b;
      out.p = P_[a];
    } else {
      return false;
    }
    out.cost = q.eval(out.p);
  }
  out.cost = std::max(out.cost, 0.0);
  const double w = weight_[a] + weight_[b];
  out.error = w > 0 ? std::sqrt(out.cost / w) : 0.0;
  return true;
}

void Simplifier::push_edge(std::int32_t a, std::int32_t b, bool ordered) {
  Placement pl;
  if (!placement(a, b, pl)) return;
  if (o_.max_error > 0 && pl.error > o_.max_error) return;
  if (sizing_) {  // only edges shorter than 4/5 of their target
    const double target = edge_target(size_[a], size_[b]);
    const Vec3 d = sub(P_[a], P_[b]);
    if (!(target > 0) || dot(d, d) >= kSizingShortFactor * kSizingShortFactor * target * target) return;
  }
  const HeapEntry e{static_cast<float>(pl.cost), a, b, pack_versions(version_[a], version_[b])};
  if (ordered) {
    heap_.push(e);
  } else {
    heap_.push_unordered(e);
  }
}

void Simplifier::rebuild_grid() {
  double len_sum = 0;
  std::int64_t count = 0;
  Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
          std::numeric_limits<double>::max()};
  for (std::size_t t = 0; t < T_.size(); ++t) {
    if (!alive_[t]) continue;
    const Triangle& tr = T_[t];
    for (int c = 0; c < 3; ++c) {
      len_sum += norm(sub(P_[tr[c]], P_[tr[(c + 1) % 3]]));
      for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], P_[tr[c]][i]);
    }
    count += 3;
  }
  const double mean = count ? len_sum / count : 1.0;
  grid_.reset(mean > 0 ? 4 * mean : 1.0, lo, static_cast<std::size_t>(alive_count_) / 8 + 64,
              T_.size());
  candidates_.clear();
  for (std::size_t t = 0; t < T_.size(); ++t) {
    if (alive_[t]) candidates_.push_back(static_cast<std::int32_t>(t));
  }
  grid_.build(candidates_, [&](std::size_t i) {
    const Triangle& tr = T_[candidates_[i]];
    return tri_box(P_[tr[0]], P_[tr[1]], P_[tr[2]]);
  });
  candidates_.clear();
  // Rebuilt when abandoned blocks make up half of the entry array, or when half of the
  // triangles are gone (so the cell size follows the growing edges).
  grid_rebuild_at_ = 2 * grid_.entries() + 4096;
  grid_rebuild_alive_ = alive_count_ / 2;
}

// Small closed pieces (specks of a label, at most kSmallPiece triangles on the input) keep the
// sign and at least a quarter of their volume through every collapse. The normal guard alone lets
// a flat speck turn inside out (itk_KmeansT1PrelimSeg: a one-voxel speck of label 3 in label 2
// became an inverted tetrahedron, and TetGen's region seeds then found no region enclosing it).
constexpr std::int64_t kSmallPiece = 512;

void Simplifier::init_small_pieces() {
  piece_of_side_.clear();
  piece_vol6_.clear();
  const core::SideComponents pieces = core::side_components(m_);
  std::vector<std::int64_t> count(pieces.piece_label.size(), 0);
  for (std::int32_t pc : pieces.piece_of_side) ++count[pc];
  std::vector<std::int32_t> small_id(count.size(), -1);
  std::int32_t n_small = 0;
  for (std::size_t pc = 0; pc < count.size(); ++pc) {
    if (pieces.piece_label[pc] != 0 && count[pc] <= kSmallPiece) small_id[pc] = n_small++;
  }
  if (n_small == 0) return;
  piece_of_side_.assign(2 * T_.size(), -1);
  piece_origin_.assign(n_small, Vec3{0, 0, 0});
  std::vector<char> has_origin(n_small, 0);
  piece_vol6_.assign(n_small, 0.0);
  for (std::size_t side = 0; side < pieces.piece_of_side.size(); ++side) {
    const std::int32_t id = small_id[pieces.piece_of_side[side]];
    if (id < 0) continue;
    piece_of_side_[side] = id;
    const Triangle& tr = T_[side / 2];
    if (!has_origin[id]) {
      piece_origin_[id] = P_[tr[0]];
      has_origin[id] = 1;
    }
    piece_vol6_[id] += side_vol6(static_cast<std::int32_t>(side), P_[tr[0]], P_[tr[1]], P_[tr[2]]);
  }
}

double Simplifier::side_vol6(std::int32_t side, const Vec3& a, const Vec3& b, const Vec3& c) const {
  const Vec3& o = piece_origin_[piece_of_side_[side]];
  const double v = dot(sub(a, o), cross(sub(b, o), sub(c, o)));
  return side % 2 == 0 ? v : -v;  // behind a triangle (its labels[0]) its normal points outward
}

bool Simplifier::small_pieces_keep_volume() {
  piece_delta_.clear();
  if (piece_vol6_.empty()) return true;
  auto add = [&](std::int32_t t, const Vec3& a, const Vec3& b, const Vec3& c, double sign) {
    for (std::int32_t side : {2 * t, 2 * t + 1}) {
      const std::int32_t id = piece_of_side_[side];
      if (id >= 0) piece_delta_.push_back({id, sign * side_vol6(side, a, b, c)});
    }
  };
  for (const auto* star : {&star_r_, &star_k_}) {
    for (std::int32_t t : *star) {
      if (star == &star_k_ && has(T_[t], pl_remove_)) continue;  // counted with r's star
      const Triangle& tr = T_[t];
      add(t, P_[tr[0]], P_[tr[1]], P_[tr[2]], -1.0);
    }
  }
  for (std::size_t i = 0; i < new_tris_.size(); ++i)
    add(new_tris_[i], new_pos_[i][0], new_pos_[i][1], new_pos_[i][2], 1.0);
  if (piece_delta_.empty()) return true;
  std::sort(piece_delta_.begin(), piece_delta_.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  for (std::size_t i = 0; i < piece_delta_.size();) {
    std::size_t j = i;
    double delta = 0;
    for (; j < piece_delta_.size() && piece_delta_[j].first == piece_delta_[i].first; ++j) delta += piece_delta_[j].second;
    const double before = piece_vol6_[piece_delta_[i].first];
    if (before != 0 && (before + delta) / before < 0.25) return false;
    i = j;
  }
  return true;
}

Verdict Simplifier::check(Placement& pl) {
  const std::int32_t r = pl.remove, k = pl.keep;
  pl_remove_ = r;
  gather_star(r, star_r_);
  gather_star(k, star_k_);
  // Triangles on the edge and their opposite vertices.
  on_edge_.clear();
  opposite_.clear();
  for (std::int32_t t : star_r_) {
    const Triangle& tr = T_[t];
    if (!has(tr, k)) continue;
    on_edge_.push_back(t);
    for (int c = 0; c < 3; ++c) {
      if (tr[c] != r && tr[c] != k) opposite_.push_back(tr[c]);
    }
  }
  if (on_edge_.empty()) return Verdict::kTopology;  // edge no longer exists
  std::sort(opposite_.begin(), opposite_.end());
  opposite_.erase(std::unique(opposite_.begin(), opposite_.end()), opposite_.end());
  if (o_.preserve_volume && kind_[r] == kFree && kind_[k] == kFree) {
    preserve_volume(pl);
    if (o_.max_error > 0 && pl.error > o_.max_error) return Verdict::kError;
  }
  // A block of the block-wise run keeps every vertex it moves inside its slab.
  if (carry_ && carry_->axis >= 0 &&
      !(pl.p[carry_->axis] >= carry_->slab_lo && pl.p[carry_->axis] < carry_->slab_hi)) {
    return Verdict::kGeometry;
  }

  // Geometry of the new star of k.
  const bool moved = pl.p != P_[k];
  new_tris_.clear();
  new_changed_.clear();
  new_pos_.clear();
  new_box_.clear();
  double worst_old = -1, worst_new = -1;  // cosines of the smallest angles
  for (std::int32_t t : on_edge_) {
    const Triangle& tr = T_[t];
    worst_old = std::max(worst_old, min_angle_cos(P_[tr[0]], P_[tr[1]], P_[tr[2]]));
  }
  auto add_new = [&](std::int32_t t, bool changed) -> bool {
    const Triangle& tr = T_[t];
    std::array<Vec3, 3> np;
    for (int c = 0; c < 3; ++c) np[c] = (tr[c] == r || tr[c] == k) ? pl.p : P_[tr[c]];
    new_tris_.push_back(t);
    new_changed_.push_back(changed);
    new_pos_.push_back(np);
    new_box_.push_back(tri_box(np[0], np[1], np[2]));
    if (!changed) return true;
    const Vec3 o0 = P_[tr[0]], o1 = P_[tr[1]], o2 = P_[tr[2]];
    const Vec3 n0 = cross(sub(o1, o0), sub(o2, o0));
    const Vec3 e1 = sub(np[1], np[0]), e2 = sub(np[2], np[0]);
    const Vec3 n1 = cross(e1, e2);
    const double l1 = norm(n1), l0 = norm(n0);
    const double scale = dot(e1, e1) + dot(e2, e2);
    if (!(l1 > 1e-10 * scale)) return false;
    if (dot(n0, n1) < cos_max_normal_ * l0 * l1) return false;
    worst_old = std::max(worst_old, min_angle_cos(o0, o1, o2));
    worst_new = std::max(worst_new, min_angle_cos(np[0], np[1], np[2]));
    return true;
  };
  for (std::int32_t t : star_r_) {
    if (!has(T_[t], k) && !add_new(t, true)) return Verdict::kGeometry;
  }
  for (std::int32_t t : star_k_) {
    if (!has(T_[t], r) && !add_new(t, moved)) return Verdict::kGeometry;
  }
  if (worst_new > cos_min_angle_ && worst_new > worst_old) return Verdict::kGeometry;
  if (!small_pieces_keep_volume()) return Verdict::kGeometry;

  // Topology (after the cheaper geometric checks, which reject more often).
  // Link condition: common neighbours == opposite vertices.
  auto neighbours = [&](const std::vector<std::int32_t>& star, std::int32_t self,
                        std::vector<std::int32_t>& out) {
    out.clear();
    for (std::int32_t t : star) {
      for (int c = 0; c < 3; ++c) {
        if (T_[t][c] != self) out.push_back(T_[t][c]);
      }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  };
  neighbours(star_r_, r, nb_r_);
  neighbours(star_k_, k, nb_k_);
  common_.clear();
  std::set_intersection(nb_r_.begin(), nb_r_.end(), nb_k_.begin(), nb_k_.end(),
                        std::back_inserter(common_));
  common_.erase(std::remove_if(common_.begin(), common_.end(),
                               [&](std::int32_t x) { return x == r || x == k; }),
                common_.end());
  if (common_ != opposite_) return Verdict::kTopology;
  if (sizing_ && !sizes_ok(pl)) return Verdict::kGeometry;
  // Merged edges (k, a) keep their label-pair multiset.
  for (std::int32_t a : opposite_) {
    keys_old_.clear();
    keys_new_.clear();
    for (std::int32_t t : star_k_) {
      if (!has(T_[t], a)) continue;
      keys_old_.push_back(pair_key(m_.labels[t]));
      if (!has(T_[t], r)) keys_new_.push_back(pair_key(m_.labels[t]));
    }
    for (std::int32_t t : star_r_) {
      if (has(T_[t], a) && !has(T_[t], k)) keys_new_.push_back(pair_key(m_.labels[t]));
    }
    if (keys_old_.size() != keys_new_.size()) return Verdict::kTopology;
    std::sort(keys_old_.begin(), keys_old_.end());
    std::sort(keys_new_.begin(), keys_new_.end());
    if (keys_old_ != keys_new_) return Verdict::kTopology;
  }
  // No duplicate triangles: (r, a, b) must not become an existing (k, a, b).
  for (std::int32_t t : star_r_) {
    const Triangle& tr = T_[t];
    if (has(tr, k)) continue;
    std::int32_t x = -1, y = -1;
    for (int c = 0; c < 3; ++c) {
      if (tr[c] == r) continue;
      (x < 0 ? x : y) = tr[c];
    }
    if (!std::binary_search(opposite_.begin(), opposite_.end(), x) ||
        !std::binary_search(opposite_.begin(), opposite_.end(), y)) {
      continue;
    }
    for (std::int32_t s : star_k_) {
      if (has(T_[s], x) && has(T_[s], y)) return Verdict::kTopology;
    }
  }

  // Wedge order around the edges of the new star: a fold of one triangle past another around a
  // junction edge is invisible to the intersection test (they share the edge); near folds too.
  if (!wedges_ok(r, k, pl.p)) return Verdict::kGeometry;
  if (!deviation_ok(pl)) {
    ++report_.rejected_deviation;
    return Verdict::kGeometry;
  }

  removed_id_ = r;
  keep_id_ = k;
  if (o_.check_self_intersections && !planar_collapse(pl) && intersects_nearby()) {
    return Verdict::kIntersection;
  }
  return Verdict::kOk;
}

// Sizing mode: no edge of the new star of k longer than 4/3 of its target (the removed vertex's
// target passes to k). Needs nb_r_ and nb_k_ from check().
bool Simplifier::sizes_ok(const Placement& pl) const {
  const std::int32_t r = pl.remove, k = pl.keep;
  const double own = edge_target(size_[r], size_[k]);
  const bool moved = pl.p != P_[k];
  auto ok = [&](const std::vector<std::int32_t>& nb, bool changed) {
    if (!changed) return true;
    for (std::int32_t x : nb) {
      if (x == r || x == k) continue;
      const double target = edge_target(own, size_[x]);
      if (!(target > 0)) continue;
      const Vec3 d = sub(pl.p, P_[x]);
      if (dot(d, d) > kSizingLongFactor * kSizingLongFactor * target * target) return false;
    }
    return true;
  };
  return ok(nb_r_, true) && ok(nb_k_, moved);
}

// Moves the placement of a free-free collapse along the gradient of the star's enclosed volume
// until that volume is the same as before (the volume is linear in the new position), so both
// labels of the patch keep their volume. Skipped when the shift would exceed the edge length.
void Simplifier::preserve_volume(Placement& pl) const {
  const std::int32_t r = pl.remove, k = pl.keep;
  const Vec3 o = P_[k];
  auto rel = [&](std::int32_t v) { return sub(P_[v], o); };
  double v_old = 0;
  Vec3 g{0, 0, 0};
  auto visit = [&](std::int32_t t, bool old_only) {
    const Triangle& tr = T_[t];
    v_old += dot(rel(tr[0]), cross(rel(tr[1]), rel(tr[2])));
    if (old_only) return;
    for (int c = 0; c < 3; ++c) {
      if (tr[c] == r || tr[c] == k) {
        const Vec3 gc = cross(rel(tr[(c + 1) % 3]), rel(tr[(c + 2) % 3]));
        g = {g[0] + gc[0], g[1] + gc[1], g[2] + gc[2]};
      }
    }
  };
  for (std::int32_t t : star_r_) visit(t, has(T_[t], k));
  for (std::int32_t t : star_k_) {
    if (!has(T_[t], r)) visit(t, false);
  }
  const double gg = dot(g, g);
  if (!(gg > 0)) return;
  const double s = (v_old - dot(sub(pl.p, o), g)) / gg;
  const Vec3 shift{s * g[0], s * g[1], s * g[2]};
  const Vec3 e = sub(P_[r], P_[k]);
  if (dot(shift, shift) > dot(e, e)) return;
  // The shift moves the surface off the quadric's position, along the star's normal: no farther
  // than the deviation bound (the volume is restored per piece after the simplification anyway).
  if (o_.max_deviation > 0 && dot(shift, shift) > o_.max_deviation * o_.max_deviation) return;
  pl.p = {pl.p[0] + shift[0], pl.p[1] + shift[1], pl.p[2] + shift[2]};
  Quadric q = quadric_[r];
  q += quadric_[k];
  pl.cost = std::max(0.0, q.eval(pl.p));
  const double w = weight_[r] + weight_[k];
  pl.error = w > 0 ? std::sqrt(pl.cost / w) : 0.0;
}

// True when every triangle the collapse removes or changes, and the new position, lie in one plane
// (to 1e-12 of the star's size; the raw extracted surface is exactly planar over large areas).
// The orientation and normal checks have passed, so the new triangles then re-triangulate the same
// planar region and cannot meet anything the old ones did not: no intersection search is needed.
// After collapsing r into k at p: is every edge of the new star still in label order
// (wedge_order.h), with no wedge narrower than kMinWedgeRad (a near fold: it flattens small
// components until no point inside them is clear of their surface, and makes slivers)? Edges
// (k, a) have their whole fan in the new star; edges (a, b) opposite k take theirs from a's star.
constexpr double kMinWedgeRad = 2.0 * 3.14159265358979323846 / 180.0;
bool Simplifier::wedges_ok(std::int32_t r, std::int32_t k, const Vec3& p) {
  auto pos = [&](std::int32_t v) -> const Vec3& { return (v == r || v == k) ? p : P_[v]; };
  auto renamed = [&](const Triangle& t) {
    Triangle u = t;
    for (auto& v : u)
      if (v == r) v = k;
    return u;
  };
  auto entry = [&](const Triangle& u, std::int32_t a, std::int32_t b, std::int32_t t) {
    std::int32_t c = u[0];
    bool forward = false;
    for (int i = 0; i < 3; ++i) {
      if (u[i] != a && u[i] != b) c = u[i];
      if (u[i] == a && u[(i + 1) % 3] == b) forward = true;
    }
    fan_.push_back({pos(c), forward, m_.labels[t]});
  };
  fan_nb_.clear();
  renamed_.clear();
  for (std::int32_t t : new_tris_) {
    renamed_.push_back(renamed(T_[t]));
    for (std::int32_t v : T_[t])
      if (v != r && v != k) fan_nb_.push_back(v);
  }
  std::sort(fan_nb_.begin(), fan_nb_.end());
  fan_nb_.erase(std::unique(fan_nb_.begin(), fan_nb_.end()), fan_nb_.end());
  for (std::int32_t a : fan_nb_) {
    fan_.clear();
    for (std::size_t i = 0; i < new_tris_.size(); ++i)
      if (has(renamed_[i], a)) entry(renamed_[i], k, a, new_tris_[i]);
    if (fan_.size() >= 2 && !wedges_consistent(p, P_[a], fan_, kMinWedgeRad)) return false;
  }
  for (std::size_t i0 = 0; i0 < new_tris_.size(); ++i0) {
    const Triangle& u0 = renamed_[i0];
    std::int32_t a = -1, b = -1;
    for (std::int32_t v : u0) {
      if (v == k) continue;
      (a < 0 ? a : b) = v;
    }
    if (a < 0 || b < 0) continue;
    gather_star(a, fan_star_);
    fan_.clear();
    for (std::int32_t t : fan_star_) {
      if (!has(T_[t], b)) continue;
      if (has(T_[t], r) && has(T_[t], k)) continue;  // removed by the collapse
      entry(renamed(T_[t]), a, b, t);
    }
    if (fan_.size() >= 2 && !wedges_consistent(P_[a], P_[b], fan_, kMinWedgeRad)) return false;
  }
  return true;
}

bool Simplifier::planar_collapse(const Placement& pl) const {
  const std::int32_t r = pl.remove;
  const Triangle& t0 = T_[star_r_[0]];
  const Vec3 o = P_[t0[0]];
  const Vec3 n = cross(sub(P_[t0[1]], o), sub(P_[t0[2]], o));
  const double nl = norm(n);
  if (!(nl > 0)) return false;
  const Vec3 u{n[0] / nl, n[1] / nl, n[2] / nl};
  double size2 = 0;
  auto far = [&](const Vec3& x) {
    const Vec3 d = sub(x, o);
    size2 = std::max(size2, dot(d, d));
    return std::abs(dot(u, d));
  };
  double worst = far(pl.p);
  for (std::size_t i = 0; i < new_tris_.size(); ++i) {
    if (!new_changed_[i]) continue;
    for (std::int32_t v : T_[new_tris_[i]]) worst = std::max(worst, far(P_[v]));
  }
  for (std::int32_t t : on_edge_) {
    for (std::int32_t v : T_[t]) worst = std::max(worst, far(P_[v]));
  }
  (void)r;
  return worst <= 1e-12 * std::sqrt(size2);
}

// Do the new triangles (new_tris_ with new_pos_) intersect each other or nearby triangles?
bool Simplifier::intersects_nearby() {
  if (new_tris_.empty()) return false;
  excluded_.assign(star_r_.begin(), star_r_.end());
  excluded_.insert(excluded_.end(), star_k_.begin(), star_k_.end());
  Box all{};
  bool first = true;
  for (std::size_t i = 0; i < new_tris_.size(); ++i) {
    if (!new_changed_[i]) continue;
    if (first) {
      all = new_box_[i];
      first = false;
    } else {
      merge(all, new_box_[i]);
    }
  }
  if (first) return false;
  if (carry_ && carry_->search_zones) {
    const auto& zones = *carry_->search_zones;
    if (std::none_of(zones.begin(), zones.end(), [&](const Box& z) { return overlap(all, z); })) return false;
  }
  // Candidates with the grid's float boxes (no access to the triangles yet); the rest of their
  // geometry when a new triangle's box overlaps it (state: 0 box only, 1 geometry ready,
  // 2 degenerate: skipped, as validation reports those; the exact test only for near-flat ones).
  candidates_.clear();
  for (auto& v : cand_box_) v.clear();
  grid_.query(all, [&](std::int32_t t, const TriangleGrid::Entry& e) {
    if (std::find(excluded_.begin(), excluded_.end(), t) != excluded_.end()) return;
    candidates_.push_back(t);
    const char* rec = reinterpret_cast<const char*>(&rec_[t]);
    __builtin_prefetch(rec);
    __builtin_prefetch(rec + sizeof(TriRecord) - 1);
    for (int i = 0; i < 3; ++i) {
      cand_box_[i].push_back(e.lo[i]);
      cand_box_[3 + i].push_back(e.hi[i]);
    }
  });
  if (candidate_geo_.size() < candidates_.size()) candidate_geo_.resize(candidates_.size());
  candidate_state_.assign(candidates_.size(), 0);
  auto ready = [&](std::size_t ci) {
    if (candidate_state_[ci] == 0) {
      TriGeo& g = candidate_geo_[ci];
      make_geo(rec_[candidates_[ci]].p, g);
      const Vec3 e1 = sub(g.p[1], g.p[0]), e2 = sub(g.p[2], g.p[0]);
      const double sc = std::max(dot(e1, e1), dot(e2, e2));
      const bool degenerate = !(dot(g.n, g.n) > 1e-20 * sc * sc) &&
                              exactly_collinear(g.p[0], g.p[1], g.p[2]);
      candidate_state_[ci] = degenerate ? 2 : 1;
    }
    return candidate_state_[ci] == 1;
  };
  // The new triangles, with ids after the collapse: removed_id_ renamed to keep_id_.
  if (new_geo_.size() < new_tris_.size()) new_geo_.resize(new_tris_.size());
  new_ids_.resize(new_tris_.size());
  for (std::size_t i = 0; i < new_tris_.size(); ++i) {
    make_geo(new_pos_[i], new_geo_[i]);
    Triangle& ni = new_ids_[i];
    ni = T_[new_tris_[i]];
    for (auto& x : ni) x = (x == removed_id_) ? keep_id_ : x;
  }
  for (std::size_t i = 0; i < new_tris_.size(); ++i) {
    if (!new_changed_[i]) continue;
    const TriGeo& gi = new_geo_[i];
    float lo[3], hi[3];
    grid_.local_box(gi.box, lo, hi);
    // Float box test over all candidates first (a loop the compiler vectorises).
    const std::size_t nc = candidates_.size();
    overlap_.resize(nc);
    const float* blo[3] = {cand_box_[0].data(), cand_box_[1].data(), cand_box_[2].data()};
    const float* bhi[3] = {cand_box_[3].data(), cand_box_[4].data(), cand_box_[5].data()};
    for (std::size_t ci = 0; ci < nc; ++ci) {
      overlap_[ci] = (blo[0][ci] <= hi[0]) & (bhi[0][ci] >= lo[0]) & (blo[1][ci] <= hi[1]) &
                     (bhi[1][ci] >= lo[1]) & (blo[2][ci] <= hi[2]) & (bhi[2][ci] >= lo[2]);
    }
    for (std::size_t ci = 0; ci < nc; ++ci) {
      if (!overlap_[ci] || !ready(ci) || !overlap(gi.box, candidate_geo_[ci].box)) continue;
      if (improper_intersection(new_ids_[i], gi, rec_[candidates_[ci]].v, candidate_geo_[ci])) {
        return true;
      }
    }
    for (std::size_t j = 0; j < new_tris_.size(); ++j) {
      if (j == i || (new_changed_[j] && j < i)) continue;  // each pair once
      if (!overlap(gi.box, new_geo_[j].box)) continue;
      if (improper_intersection(new_ids_[i], gi, new_ids_[j], new_geo_[j])) return true;
    }
  }
  return false;
}

void Simplifier::apply(const Placement& pl) {
  apply_deviation(pl);
  for (const auto& [id, delta] : piece_delta_) piece_vol6_[id] += delta;
  piece_delta_.clear();
  const std::int32_t r = pl.remove, k = pl.keep;
  if (kind_[r] == kCurve) {  // collapsing along the curve: splice r out of it
    const std::int32_t w = curve_nb_[r][0] == k ? curve_nb_[r][1] : curve_nb_[r][0];
    if (kind_[k] == kCurve) {
      for (auto& x : curve_nb_[k]) x = (x == r) ? w : x;
    }
    if (w >= 0 && kind_[w] == kCurve) {
      for (auto& x : curve_nb_[w]) x = (x == r) ? k : x;
    }
  }
  quadric_[k] += quadric_[r];
  weight_[k] += weight_[r];
  if (sizing_) size_[k] = edge_target(size_[r], size_[k]);
  P_[k] = pl.p;
  for (std::int32_t t : on_edge_) {
    alive_[t] = 0;
    --alive_count_;
    if (o_.check_self_intersections) grid_.remove(t);
  }
  // New star of k, appended at the end of refs_.
  if (refs_.size() + new_tris_.size() > refs_rebuild_at_) rebuild_stars();
  for (std::int32_t t : star_r_) {
    if (!alive_[t]) continue;
    for (auto& x : T_[t]) x = (x == r) ? k : x;
  }
  star_begin_[k] = static_cast<std::int64_t>(refs_.size());
  star_size_[k] = static_cast<std::int32_t>(new_tris_.size());
  refs_.insert(refs_.end(), new_tris_.begin(), new_tris_.end());
  star_size_[r] = 0;
  removed_[r] = 1;
  ++version_[r];
  ++version_[k];
  // Re-register moved triangles in the grid.
  if (o_.check_self_intersections) {
    for (std::size_t i = 0; i < new_tris_.size(); ++i) {
      if (!new_changed_[i]) continue;
      grid_.update(new_tris_[i], new_box_[i]);
      rec_[new_tris_[i]] = {new_pos_[i], T_[new_tris_[i]]};
    }
    if (grid_.entries() > grid_rebuild_at_ || alive_count_ < grid_rebuild_alive_) rebuild_grid();
  }
  // Re-queue the edges of k.
  nb_k_.clear();
  for (std::int32_t t : new_tris_) {
    for (int c = 0; c < 3; ++c) {
      if (T_[t][c] != k) nb_k_.push_back(T_[t][c]);
    }
  }
  std::sort(nb_k_.begin(), nb_k_.end());
  nb_k_.erase(std::unique(nb_k_.begin(), nb_k_.end()), nb_k_.end());
  for (std::int32_t x : nb_k_) push_edge(k, x, true);
}

void Simplifier::compact(SimplifyReport& report) {
  std::vector<std::int32_t> remap(P_.size(), -1);
  std::size_t nt = 0;
  for (std::size_t t = 0; t < T_.size(); ++t) {
    if (!alive_[t]) continue;
    T_[nt] = T_[t];
    m_.labels[nt] = m_.labels[t];
    for (int c = 0; c < 3; ++c) remap[T_[nt][c]] = 0;
    ++nt;
  }
  T_.resize(nt);
  m_.labels.resize(nt);
  std::int32_t np = 0;
  for (std::size_t v = 0; v < P_.size(); ++v) {
    if (remap[v] < 0) continue;
    remap[v] = np;
    P_[np] = P_[v];
    if (!m_.node_classes.empty()) m_.node_classes[np] = m_.node_classes[v];
    ++np;
  }
  P_.resize(np);
  if (!m_.node_classes.empty()) m_.node_classes.resize(np);
  // The output is a tenth of the input: without this its arrays keep the input's capacity, and
  // the slabs' results held as much as the whole raw surface until the merge.
  T_.shrink_to_fit();
  m_.labels.shrink_to_fit();
  P_.shrink_to_fit();
  m_.node_classes.shrink_to_fit();
  if (carry_) {
    std::vector<std::int32_t> ids(static_cast<std::size_t>(np));
    carry_->quadrics_out.resize(static_cast<std::size_t>(np));
    carry_->weights_out.resize(static_cast<std::size_t>(np));
    for (std::size_t v = 0; v < remap.size(); ++v) {
      if (remap[v] < 0) continue;
      ids[remap[v]] = carry_->point_ids.empty() ? static_cast<std::int32_t>(v) : carry_->point_ids[v];
      carry_->quadrics_out[remap[v]] = quadric_[v];
      carry_->weights_out[remap[v]] = weight_[v];
    }
    carry_->point_ids = std::move(ids);
    carry_deviation_out(remap, np);
  }
  for (auto& tr : T_) {
    for (auto& x : tr) x = remap[x];
  }
  double worst = -1;
  for (const auto& tr : T_) worst = std::max(worst, min_angle_cos(P_[tr[0]], P_[tr[1]], P_[tr[2]]));
  report.min_angle_deg_after = T_.empty() ? 0.0 : std::acos(worst) * 180.0 / kPi;
  report.triangles_after = static_cast<std::int64_t>(nt);
  report.points_after = np;
}

SimplifyReport Simplifier::run(const ProgressCallback& progress) {
  SimplifyReport& rep = report_;
  rep.triangles_before = static_cast<std::int64_t>(T_.size());
  rep.points_before = static_cast<std::int64_t>(P_.size());
  cos_max_normal_ = std::cos(o_.max_normal_change_deg * kPi / 180.0);
  cos_min_angle_ = std::cos(o_.min_angle_deg * kPi / 180.0);
  alive_.assign(T_.size(), 1);
  alive_count_ = static_cast<std::int64_t>(T_.size());
  removed_.assign(P_.size(), 0);
  version_.assign(P_.size(), 0);

  std::int64_t target = 0;
  if (o_.target_triangles > 0) target = o_.target_triangles;
  if (o_.target_ratio > 0) {
    const auto by_ratio = static_cast<std::int64_t>(std::floor(o_.target_ratio * double(T_.size())));
    target = o_.target_triangles > 0 ? std::min(target, by_ratio) : by_ratio;
  }

  sizing_ = o_.sizing.enabled();
  if (sizing_) {
    target = 0;  // the sizing decides which edges go
    size_ = point_edge_lengths(m_, o_.sizing);
  }

  rebuild_stars();
  classify();
  init_small_pieces();
  init_deviation();
  if (o_.check_self_intersections) {
    rec_.resize(T_.size());
    for (std::size_t t = 0; t < T_.size(); ++t) {
      const Triangle& tr = T_[t];
      rec_[t] = {{P_[tr[0]], P_[tr[1]], P_[tr[2]]}, tr};
    }
    rebuild_grid();
  }
  const std::int64_t to_remove = std::max<std::int64_t>(1, alive_count_ - target);
  std::int64_t pops = 0;
  while (!heap_.empty() && alive_count_ > target) {
    const HeapEntry e = heap_.pop();
    if (progress && (++pops & 0xFFFF) == 0) {
      progress(std::clamp(double(rep.triangles_before - alive_count_) / double(to_remove), 0.0, 1.0));
    }
    if (removed_[e.a] || removed_[e.b] || pack_versions(version_[e.a], version_[e.b]) != e.versions) {
      continue;
    }
    Placement pl;
    if (!placement(e.a, e.b, pl)) continue;
    const Verdict verdict = check(pl);
    if (verdict == Verdict::kTopology) {
      ++rep.rejected_topology;
      continue;
    }
    if (verdict == Verdict::kGeometry) {
      ++rep.rejected_geometry;
      continue;
    }
    if (verdict == Verdict::kIntersection) {
      ++rep.rejected_geometry;
      ++rep.rejected_intersection;
      continue;
    }
    if (verdict == Verdict::kError) continue;
    apply(pl);
    ++rep.collapses;
    rep.max_collapse_error = std::max(rep.max_collapse_error, pl.error);
  }
  compact(rep);
  if (progress) progress(1.0);
  return rep;
}

}  // namespace simplify_detail

using simplify_detail::Simplifier;

StatusOr<SimplifyReport> simplify_surface(SurfaceMesh& mesh, const SimplifyOptions& options,
                                          const ProgressCallback& progress) {
  if (mesh.labels.size() != mesh.triangles.size()) {
    return InvalidInput("simplify_surface: " + std::to_string(mesh.labels.size()) +
                        " label pairs for " + std::to_string(mesh.triangles.size()) + " triangles");
  }
  if (!mesh.node_classes.empty() && mesh.node_classes.size() != mesh.points.size()) {
    return InvalidInput("simplify_surface: " + std::to_string(mesh.node_classes.size()) +
                        " node classes for " + std::to_string(mesh.points.size()) + " points");
  }
  if (mesh.points.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()) ||
      mesh.triangles.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    return InvalidInput("simplify_surface: mesh too large for 32-bit ids");
  }
  const auto np = static_cast<std::int64_t>(mesh.points.size());
  for (const auto& t : mesh.triangles) {
    for (int c = 0; c < 3; ++c) {
      if (t[c] < 0 || t[c] >= np) return InvalidInput("simplify_surface: vertex id out of range");
    }
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      return InvalidInput("simplify_surface: triangle with a repeated vertex");
    }
  }
  if (options.target_triangles < 0) return InvalidArgument("target_triangles must be >= 0");
  if (!(options.target_ratio >= 0 && options.target_ratio <= 1)) {
    return InvalidArgument("target_ratio must be in [0, 1]");
  }
  if (!(options.max_error >= 0)) return InvalidArgument("max_error must be >= 0");
  if (!(options.min_angle_deg >= 0 && options.min_angle_deg < 60)) {
    return InvalidArgument("min_angle_deg must be in [0, 60)");
  }
  if (!(options.max_normal_change_deg > 0 && options.max_normal_change_deg <= 180)) {
    return InvalidArgument("max_normal_change_deg must be in (0, 180]");
  }
  if (!(options.feature_weight >= 0)) return InvalidArgument("feature_weight must be >= 0");
  if (!(options.max_deviation >= 0)) return InvalidArgument("max_deviation must be >= 0");
  if (!(options.crease_angle_deg >= 0 && options.crease_angle_deg < 180)) {
    return InvalidArgument("crease_angle_deg must be in [0, 180)");
  }
  if (options.block_triangles < 0) return InvalidArgument("block_triangles must be >= 0");
  if (!(options.sizing.edge_length >= 0)) return InvalidArgument("sizing.edge_length must be >= 0");
  for (const auto& [l, v] : options.sizing.per_label) {
    if (!(v > 0)) return InvalidArgument("sizing: edge length of label " + std::to_string(l) + " must be > 0");
  }
  if (options.block_triangles > 0 && static_cast<std::int64_t>(mesh.triangles.size()) > options.block_triangles) {
    return simplify_detail::simplify_in_blocks(mesh, options, progress);
  }
  try {
    Simplifier s(mesh, options);
    return s.run(progress);
  } catch (const std::exception& e) {
    return InternalError(std::string("simplify_surface: ") + e.what());
  }
}

}  // namespace labelmesh::meshing
