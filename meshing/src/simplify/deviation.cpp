// The simplifier's deviation guard (SimplifyOptions::max_deviation; see simplifier.h).
//
// Why: the quadric error is an area-weighted RMS distance to the accumulated planes, so one
// collapse can take off a narrow bump or finger whose few planes weigh little against a large
// flat neighbourhood. On itk_KmeansT1PrelimSeg the simplified surface lay 3.4 mm (1.7 voxels)
// from the smoothed one at such a spot, with the quadric bound at 1 mm.
//
// The invariant: every original point is within max_deviation of the star of the vertex it
// belongs to. A collapse of r into k at p changes the stars of k and of the vertices around it
// only. A point of an old triangle (x, a, b), x in {r, k}, is within dist(x, (p, a, b)) of the new
// triangle (distance to one triangle is convex, and a, b are its corners); a point of a vanished
// triangle (r, k, c) is within max(dist(r, T), dist(k, T)) of a new triangle T on (p, c). So a
// vertex's bound grows by the largest of these over its changed triangles; only where that would
// pass the limit are its original points measured against its new star, exactly. The other
// direction (the new triangles near the input) is bounded at the new vertex only: it must lie
// within the limit of one of the original points of r and k.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "../triangle_distance.h"
#include "simplifier.h"

namespace labelmesh::meshing::simplify_detail {

namespace {
// A bound kept as a float, rounded up so that it stays a bound.
float up(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) < x) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}
}  // namespace

void Simplifier::init_deviation() {
  deviation_ = o_.max_deviation > 0;
  if (!deviation_) return;
  const std::size_t n = P_.size();
  dv_.assign(n, DevVertex{});
  // Where the ids point: the carry's original points, or this run's own (unchanged until the
  // first collapse, which comes after this).
  const std::vector<Vec3>& src = carry_ && carry_->original_points ? *carry_->original_points : P_;
  if (carry_ && !carry_->originals_offsets_in.empty()) {
    const auto& ids = carry_->originals_in;
    orig_.resize(ids.size());
    for (std::size_t i = 0; i < ids.size(); ++i) orig_[i] = {src[static_cast<std::size_t>(ids[i])], -1, ids[i]};
    const auto& off = carry_->originals_offsets_in;
    for (std::size_t v = 0; v < n; ++v)
      for (std::int64_t i = off[v]; i < off[v + 1]; ++i) {
        const auto id = static_cast<std::int32_t>(i);
        if (dv_[v].head < 0) {
          dv_[v].head = id;
        } else {
          orig_[static_cast<std::size_t>(dv_[v].tail)].next = id;
        }
        dv_[v].tail = id;
      }
    if (carry_->deviation_in.size() == n)
      for (std::size_t v = 0; v < n; ++v) dv_[v].bound = carry_->deviation_in[v];
    for (std::size_t v = 0; v < n; ++v)
      if (dv_[v].head >= 0) dv_[v].head_pos = orig_pos(dv_[v].head);
    carry_->originals_offsets_in = {};
    carry_->originals_in = {};
    carry_->deviation_in = {};
  } else {
    const bool ids = carry_ && carry_->original_points && !carry_->point_ids.empty();
    orig_.resize(n);
    for (std::size_t v = 0; v < n; ++v) {
      const std::int32_t id = ids ? carry_->point_ids[v] : static_cast<std::int32_t>(v);
      orig_[v] = {src[static_cast<std::size_t>(id)], -1, id};
      dv_[v].head = dv_[v].tail = static_cast<std::int32_t>(v);
      dv_[v].head_pos = P_[v];  // each point its own original: a block's points are copies of theirs
    }
  }
}

bool Simplifier::deviation_ok(const Placement& pl) {
  dev_new_.clear();
  if (!deviation_) return true;
  using detail::squared_distance_to_triangle;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double limit = o_.max_deviation, limit2 = limit * limit;
  const std::int32_t r = pl.remove, k = pl.keep;
  auto dist = [](const Vec3& x, const std::array<Vec3, 3>& q) {
    return std::sqrt(squared_distance_to_triangle(x, q[0], q[1], q[2]));
  };
  // The new position itself near the input: within the bound of one of the original points of r
  // and k (they are half a voxel apart on the smoothed surface, so a position on that surface
  // among them passes; the quadric optimum and the volume shift can put it off the surface).
  // A position one of them already has passed when it was placed (its points are all in the
  // lists now); otherwise the lists' heads first, from their contiguous copies (walking a list is
  // a cache miss per point), then the rest of both lists.
  if (pl.p != P_[k] && pl.p != P_[r]) {
    auto near_head = [&](std::int32_t v) {
      if (dv_[v].head < 0) return false;
      const Vec3 d = sub(pl.p, dv_[v].head_pos);
      return dot(d, d) <= limit2;
    };
    if (!near_head(k) && !near_head(r)) {
      double best = kInf;
      for (const std::int32_t v : {k, r}) {
        if (dv_[v].head < 0) continue;
        for (std::int32_t o = orig_[dv_[v].head].next; o >= 0 && best > limit2; o = orig_[o].next) {
          const Vec3 d = sub(pl.p, orig_pos(o));
          best = std::min(best, dot(d, d));
        }
      }
      if (best > limit2) return false;
    }
  }
  // How far the points of each changed triangle's old version are from it.
  shift_.assign(new_tris_.size(), 0.0);
  double all_shift = 0;
  for (std::size_t i = 0; i < new_tris_.size(); ++i) {
    if (!new_changed_[i]) continue;
    const Triangle& tr = T_[new_tris_[i]];
    shift_[i] = dist(P_[has(tr, r) ? r : k], new_pos_[i]);
    all_shift = std::max(all_shift, shift_[i]);
  }
  // The vanished triangles (r, k, c), one per opposite vertex c.
  auto vanished = [&](std::int32_t c) {
    double best = kInf;
    for (std::size_t i = 0; i < new_tris_.size(); ++i) {
      if (!has(T_[new_tris_[i]], c)) continue;
      best = std::min(best, std::max(dist(P_[r], new_pos_[i]), dist(P_[k], new_pos_[i])));
    }
    return best;
  };
  vanished_.clear();
  for (std::int32_t c : opposite_) {
    vanished_.push_back(vanished(c));
    all_shift = std::max(all_shift, vanished_.back());
  }

  // Largest distance of the original points in the lists of `heads` to triangles `star`; false
  // (stop) as soon as one is beyond the limit.
  auto measure = [&](std::initializer_list<std::int32_t> heads, const std::vector<std::array<Vec3, 3>>& star,
                     double& worst2) {
    worst2 = 0;
    // A ball around each triangle (centroid, farthest corner): |x - centre| - radius is a lower
    // bound on the distance, and a triangle whose bound is not below the best so far cannot
    // lower it (the margin covers round-off in the bound).
    balls_.resize(star.size());
    for (std::size_t i = 0; i < star.size(); ++i) {
      const auto& q = star[i];
      const Vec3 c{(q[0][0] + q[1][0] + q[2][0]) / 3, (q[0][1] + q[1][1] + q[2][1]) / 3,
                   (q[0][2] + q[1][2] + q[2][2]) / 3};
      double r2 = 0;
      for (const Vec3& corner : q) {
        const Vec3 d = sub(corner, c);
        r2 = std::max(r2, dot(d, d));
      }
      balls_[i] = {c, std::sqrt(r2) * (1 + 1e-9)};
    }
    // The triangle nearest to the last point first: a list's points are close to each other, so
    // it is usually near enough for the break. The result does not depend on the order.
    std::size_t first = 0;
    for (std::int32_t h : heads)
      for (std::int32_t o = h; o >= 0; o = orig_[o].next) {
        const Vec3& x = orig_pos(o);
        double best = kInf;
        std::size_t nearest = first;
        for (std::size_t j = 0; j < star.size(); ++j) {
          const std::size_t i = j == 0 ? first : (j <= first ? j - 1 : j);
          if (j > 0) {
            const Vec3 d = sub(x, balls_[i].first);
            const double gap = std::sqrt(dot(d, d)) - balls_[i].second;
            if (gap > 0 && gap * gap > best * (1 + 1e-9)) continue;
          }
          const auto& q = star[i];
          const double d2 = squared_distance_to_triangle(x, q[0], q[1], q[2]);
          if (d2 < best) {
            best = d2;
            nearest = i;
          }
          if (best <= worst2) break;  // cannot raise the maximum
        }
        first = nearest;
        if (best > limit2) return false;
        worst2 = std::max(worst2, best);
      }
    return true;
  };

  // k: the points of r and of k.
  const double bound_k = std::max(dv_[r].bound, dv_[k].bound) + all_shift;
  if (bound_k <= limit) {
    dev_new_.push_back({k, up(bound_k)});
  } else {
    double worst2 = 0;
    if (!measure({dv_[r].head, dv_[k].head}, new_pos_, worst2)) return false;
    dev_new_.push_back({k, up(std::sqrt(worst2))});
  }
  // The other vertices of the new star, each with the largest shift of its changed triangles.
  dev_star_.clear();
  for (std::size_t i = 0; i < new_tris_.size(); ++i)
    for (std::int32_t x : T_[new_tris_[i]])
      if (x != r && x != k) dev_star_.push_back(x);
  std::sort(dev_star_.begin(), dev_star_.end());
  dev_star_.erase(std::unique(dev_star_.begin(), dev_star_.end()), dev_star_.end());
  dev_shift_.assign(dev_star_.size(), 0.0);
  auto slot = [&](std::int32_t x) {
    return static_cast<std::size_t>(std::lower_bound(dev_star_.begin(), dev_star_.end(), x) - dev_star_.begin());
  };
  for (std::size_t i = 0; i < new_tris_.size(); ++i) {
    if (!new_changed_[i]) continue;
    for (std::int32_t x : T_[new_tris_[i]])
      if (x != r && x != k) {
        double& d = dev_shift_[slot(x)];
        d = std::max(d, shift_[i]);
      }
  }
  for (std::size_t c = 0; c < opposite_.size(); ++c) {
    const std::size_t at = slot(opposite_[c]);
    if (at < dev_star_.size() && dev_star_[at] == opposite_[c]) dev_shift_[at] = std::max(dev_shift_[at], vanished_[c]);
  }
  for (std::size_t ai = 0; ai < dev_star_.size(); ++ai) {
    const std::int32_t a = dev_star_[ai];
    const double shift = dev_shift_[ai];
    if (shift == 0) continue;
    const double bound = dv_[a].bound + shift;
    if (bound <= limit) {
      dev_new_.push_back({a, up(bound)});
      continue;
    }
    // a's star after the collapse: r renamed k, k at p, the triangles on the edge gone.
    dev_q_.clear();
    gather_star(a, dev_tris_);
    for (std::int32_t t : dev_tris_) {
      const Triangle& tr = T_[t];
      if (has(tr, r) && has(tr, k)) continue;
      std::array<Vec3, 3> q;
      for (int c = 0; c < 3; ++c) q[c] = (tr[c] == r || tr[c] == k) ? pl.p : P_[tr[c]];
      dev_q_.push_back(q);
    }
    double worst2 = 0;
    if (!measure({dv_[a].head}, dev_q_, worst2)) return false;
    dev_new_.push_back({a, up(std::sqrt(worst2))});
  }
  return true;
}

void Simplifier::apply_deviation(const Placement& pl) {
  if (!deviation_) return;
  for (const auto& [v, b] : dev_new_) dv_[v].bound = b;
  dev_new_.clear();
  const std::int32_t r = pl.remove, k = pl.keep;
  if (dv_[r].head < 0) return;
  if (dv_[k].head < 0) {
    dv_[k].head = dv_[r].head;
    dv_[k].head_pos = dv_[r].head_pos;
  } else {
    orig_[dv_[k].tail].next = dv_[r].head;
  }
  dv_[k].tail = dv_[r].tail;
  dv_[r].head = dv_[r].tail = -1;
}

void Simplifier::carry_deviation_out(const std::vector<std::int32_t>& remap, std::int32_t points) {
  if (!deviation_ || !carry_) return;
  // The indices carried out refer to the carry's points; this run's own copy ends with it.
  if (!carry_->original_points) throw std::logic_error("simplify: deviation lists carried out without original_points");
  auto& off = carry_->originals_offsets_out;
  auto& ids = carry_->originals_out;
  off.assign(static_cast<std::size_t>(points) + 1, 0);
  carry_->deviation_out.assign(static_cast<std::size_t>(points), 0.0f);
  // Counts, then the lists in the new point order.
  for (std::size_t v = 0; v < remap.size(); ++v) {
    if (remap[v] < 0) continue;
    std::int64_t n = 0;
    for (std::int32_t o = dv_[v].head; o >= 0; o = orig_[o].next) ++n;
    off[static_cast<std::size_t>(remap[v]) + 1] = n;
    carry_->deviation_out[static_cast<std::size_t>(remap[v])] = dv_[v].bound;
  }
  for (std::size_t i = 0; i + 1 < off.size(); ++i) off[i + 1] += off[i];
  ids.resize(static_cast<std::size_t>(off.back()));
  for (std::size_t v = 0; v < remap.size(); ++v) {
    if (remap[v] < 0) continue;
    std::int64_t at = off[static_cast<std::size_t>(remap[v])];
    for (std::int32_t o = dv_[v].head; o >= 0; o = orig_[o].next) ids[static_cast<std::size_t>(at++)] = orig_[o].id;
  }
}

}  // namespace labelmesh::meshing::simplify_detail
