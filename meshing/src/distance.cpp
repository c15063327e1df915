// Approximate two-sided Hausdorff distance between triangle surfaces. Each direction samples the
// source surface (vertices, and optionally triangle centroids and edge mid-points) and takes the
// largest distance of a sample to the target surface: closest point on a triangle (Ericson,
// "Real-Time Collision Detection", 5.1.5, in doubles) over the triangles found through a uniform
// grid of the target (each triangle listed in every cell its box overlaps). Degenerate target
// triangles (exactly collinear corners) are left out.
//
// Only the maximum is wanted, so almost no sample is measured. A sample is skipped when an upper
// bound on its distance is no more than the largest distance found so far (the cut, seeded from
// a spread of samples): the previous sample's bound plus the step to it; its distance to a target
// triangle that recently gave a bound; any target triangle within the cut (a grid search that
// stops at the first). Since the distance to one target triangle is convex, a source triangle
// whose three corners are within the cut of one recent target triangle is within it everywhere,
// and none of its samples is looked at. Skipped samples cannot raise the maximum, so the result
// is exactly the maximum over all samples. On a 2 M-triangle surface against its 10%
// simplification, 19 of about 10 M samples are measured (the rest cost a bound or two).
// The vertices are visited once each, not once per triangle, and each keeps the target triangle
// that bounded it; a triangle's centroid and edge mid-points try those first, and are skipped
// (convexity) when all of its corners, or an edge's two ends, share one. On the smoothed liver
// phantom 320 against its 10% simplification (bench BM_HausdorffLiverReusedIndex, the index of
// the smoothed surface built beforehand, as in the pipeline), that took the bounds tried from
// 11.5 M to 6.4 M and the grid searches from 3.4 M to 1.3 M per figure.
//
// Work is done in fixed chunks (core::parallel_for_chunks); the result is a maximum of exact
// per-sample distances, so it is the same for any number of threads.
#include "labelmesh/meshing/distance.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/parallel.h"
#include "labelmesh/core/uniform_grid.h"
#include "simplify/geometry.h"
#include "triangle_distance.h"

namespace labelmesh::meshing {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

constexpr std::int64_t kChunk = 4096;        // vertices per chunk (a quarter as many triangles)
constexpr std::int64_t kSeedSamples = 1024;  // samples of the first estimate
constexpr double kInf = std::numeric_limits<double>::infinity();

inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

using simplify_detail::Box;
using simplify_detail::tri_box;
using core::box_distance2;
inline double box_distance2(const Vec3& p, const Box& b) { return box_distance2(p, b.lo, b.hi); }

// The target's non-degenerate triangles in a uniform grid (core/uniform_grid.h). The grid keeps
// only their ids and reads corners from the target's points: copying corners and boxes (120
// bytes a triangle) made the build page-fault bound (1.0 s of 1.6 s on a 2 M-triangle surface).
class DistanceGrid {
 public:
  // False when `to` has no non-degenerate triangle. Built in parallel on `threads`; the grid is
  // the same for any thread count.
  bool build(const SurfaceMesh& to, int threads) {
    to_ = &to;
    tris_.clear();
    // Per chunk of triangles: the non-degenerate ones, their bounding box and edge sum, combined
    // in chunk order.
    constexpr std::int64_t kBuildChunk = 1 << 16;
    const auto nt = static_cast<std::int64_t>(to.triangles.size());
    const std::int64_t build_chunks = (nt + kBuildChunk - 1) / kBuildChunk;
    struct Part {
      std::vector<std::int32_t> tris;
      Vec3 lo{kInf, kInf, kInf}, hi{-kInf, -kInf, -kInf};
      double edge_sum = 0;
    };
    std::vector<Part> parts(static_cast<std::size_t>(build_chunks));
    core::parallel_for_chunks(0, nt, kBuildChunk, threads, [&](std::int64_t t0, std::int64_t t1, std::int64_t ci) {
      Part& part = parts[static_cast<std::size_t>(ci)];
      for (std::int64_t t = t0; t < t1; ++t) {
        const auto& tri = to.triangles[static_cast<std::size_t>(t)];
        const Vec3 &a = to.points[tri[0]], &b = to.points[tri[1]], &c = to.points[tri[2]];
        const Vec3 u = sub(b, a), v = sub(c, a);
        const Vec3 n{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
        // Far from collinear in doubles (the cross product's relative round-off is ~1e-15), or
        // not collinear by the exact predicate.
        const double uu = dot(u, u), vv = dot(v, v);
        if (!(dot(n, n) > 1e-20 * uu * vv) &&
            CGAL::collinear(K::Point_3(a[0], a[1], a[2]), K::Point_3(b[0], b[1], b[2]),
                            K::Point_3(c[0], c[1], c[2]))) {
          continue;
        }
        const Box box = tri_box(a, b, c);
        for (int i = 0; i < 3; ++i) {
          part.lo[i] = std::min(part.lo[i], box.lo[i]);
          part.hi[i] = std::max(part.hi[i], box.hi[i]);
        }
        part.edge_sum += std::sqrt(uu);
        part.tris.push_back(static_cast<std::int32_t>(t));
      }
    });
    double edge_sum = 0;
    Vec3 lo{kInf, kInf, kInf}, hi{-kInf, -kInf, -kInf};
    std::size_t kept = 0;
    for (const Part& part : parts) kept += part.tris.size();
    tris_.reserve(kept);
    for (Part& part : parts) {
      for (int i = 0; i < 3; ++i) {
        lo[i] = std::min(lo[i], part.lo[i]);
        hi[i] = std::max(hi[i], part.hi[i]);
      }
      edge_sum += part.edge_sum;
      tris_.insert(tris_.end(), part.tris.begin(), part.tris.end());
      std::vector<std::int32_t>().swap(part.tris);
    }
    if (tris_.empty()) return false;
    // Cells about 1.5 mean edges, but at most about 4 cells per triangle (a flat surface's
    // degenerate extents are covered by the grid's own bounds).
    const double n = static_cast<double>(tris_.size());
    const Vec3 ext = sub(hi, lo);
    const double volume = std::max(ext[0], 1e-300) * std::max(ext[1], 1e-300) * std::max(ext[2], 1e-300);
    const double h = std::max(1.5 * edge_sum / n, std::cbrt(volume / (4 * n)));
    grid_.build(static_cast<std::int64_t>(tris_.size()), lo, hi, h,
                [&](std::int64_t k) {
                  const Box b = box(tris_[static_cast<std::size_t>(k)]);
                  return core::Box3{b.lo, b.hi};
                },
                threads);
    return true;
  }
  std::size_t triangles() const { return tris_.size(); }

  // Squared distance from p to grid triangle k (an index into the grid's triangles).
  double squared_distance_to(std::int32_t k, const Vec3& p) const {
    const auto& tri = to_->triangles[tris_[k]];
    return detail::squared_distance_to_triangle(p, to_->points[tri[0]], to_->points[tri[1]], to_->points[tri[2]]);
  }

  // Whether some triangle lies within sqrt(cut2) of p (a decision, cheaper than the nearest
  // distance: it stops at the first such triangle, found in p's own cell first). *hit gets that
  // triangle. False also when the cells to search would be more than 125: the caller then
  // measures the distance, so the answer is only ever a true "within".
  bool any_within(const Vec3& p, double cut2, std::int32_t* hit, double* hit_d2) const {
    return grid_.any_within(p, cut2, [&](std::int32_t t) {
      const auto& tri = to_->triangles[tris_[t]];
      const Vec3 &ta = to_->points[tri[0]], &tb = to_->points[tri[1]], &tc = to_->points[tri[2]];
      if (box_distance2(p, tri_box(ta, tb, tc)) > cut2) return false;
      const double d2t = detail::squared_distance_to_triangle(p, ta, tb, tc);
      if (d2t > cut2) return false;
      *hit = t;
      *hit_d2 = d2t;
      return true;
    });
  }

  // Squared distance from p to the surface, given an upper bound `bound2` on it (kInf if none).
  // *nearest gets the grid triangle at that distance, or stays as it is when none is nearer
  // than the bound. stamp/seen: per-caller scratch marking visited triangles.
  double squared_distance(const Vec3& p, double bound2, std::vector<std::uint32_t>& seen,
                          std::uint32_t& stamp, std::int32_t* nearest) const {
    if (++stamp == 0) {
      std::fill(seen.begin(), seen.end(), 0);
      stamp = 1;
    }
    return grid_.closest(
        p, bound2,
        [&](std::int32_t t, double best) {
          if (seen[t] == stamp) return kInf;
          seen[t] = stamp;
          const auto& tri = to_->triangles[tris_[t]];
          const Vec3 &ta = to_->points[tri[0]], &tb = to_->points[tri[1]], &tc = to_->points[tri[2]];
          if (box_distance2(p, tri_box(ta, tb, tc)) >= best) return kInf;
          return detail::squared_distance_to_triangle(p, ta, tb, tc);
        },
        nearest);
  }

 private:
  Box box(std::int32_t t) const {
    const auto& tri = to_->triangles[t];
    return tri_box(to_->points[tri[0]], to_->points[tri[1]], to_->points[tri[2]]);
  }

  const SurfaceMesh* to_ = nullptr;
  std::vector<std::int32_t> tris_;  // ids of the target's non-degenerate triangles
  core::UniformGrid grid_;
};

// Recently useful target triangles (nearest or within the cut), most recent first.
class Recent {
 public:
  void note(std::int32_t t) {
    if (t < 0 || t == ids_[0]) return;
    ids_[1] = ids_[0];
    ids_[0] = t;
  }
  const std::int32_t* begin() const { return ids_; }
  const std::int32_t* end() const { return ids_ + (ids_[1] >= 0 ? 2 : ids_[0] >= 0 ? 1 : 0); }

 private:
  std::int32_t ids_[2] = {-1, -1};
};

// The samples of a source triangle: its corners, its centroid and its edge mid-points.
std::array<Vec3, 7> triangle_samples(const Vec3& a, const Vec3& b, const Vec3& c) {
  return {a, b, c, Vec3{(a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3, (a[2] + b[2] + c[2]) / 3},
          Vec3{(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2},
          Vec3{(b[0] + c[0]) / 2, (b[1] + c[1]) / 2, (b[2] + c[2]) / 2},
          Vec3{(c[0] + a[0]) / 2, (c[1] + a[1]) / 2, (c[2] + a[2]) / 2}};
}

// The distance to one target triangle is convex over a source triangle, so it is largest at a
// corner: if a recent target triangle is within sqrt(c2) of all three corners, it is within
// that of every point of the source triangle.
bool covered_by_recent(const DistanceGrid& grid, const Recent& recent, const Vec3& a, const Vec3& b, const Vec3& c,
                       double c2) {
  for (const std::int32_t t : recent)
    if (grid.squared_distance_to(t, a) <= c2 && grid.squared_distance_to(t, b) <= c2 &&
        grid.squared_distance_to(t, c) <= c2)
      return true;
  return false;
}

// The largest distance (mm) and a sample of `from` where it is reached (*at; unchanged when there
// is no sample).
//
// Two passes. The vertices the triangles use come first, each once (a vertex is a corner of about
// six triangles): each keeps the target triangle that bounded it within the cut, or its nearest
// one when it was measured (`hint`). With sample_triangles, each triangle's centroid and edge
// mid-points follow, and the hints of its corners are their first candidates: a mid-point lies
// near the target triangles its two ends lie near. A triangle whose three corners lie within the
// cut of one of those triangles needs no sample at all (convexity, as with `covered_by_recent`).
// Every sample is still either bounded by a real distance no larger than the cut or measured, so
// the maximum is the same as visiting every sample of every triangle.
double one_sided(const SurfaceMesh& from, const DistanceGrid& grid, bool grid_ok, const HausdorffOptions& options,
                 Vec3* at) {
  if (!grid_ok) return from.triangles.empty() ? 0.0 : kInf;
  if (from.triangles.empty()) return 0.0;
  const bool by_triangle = options.sample_triangles;
  std::vector<std::int32_t> used_points;
  {
    std::vector<char> used(from.points.size(), 0);
    for (const auto& t : from.triangles) {
      for (int c = 0; c < 3; ++c) used[t[c]] = 1;
    }
    for (std::size_t v = 0; v < from.points.size(); ++v) {
      if (used[v]) used_points.push_back(static_cast<std::int32_t>(v));
    }
  }
  // hint[v]: a target triangle within the cut of vertex v (-1: none known). Every triangle visit
  // returns is within the cut of its sample when it returns (a measured sample raises the cut to
  // its own distance), and the cut never falls.
  std::vector<std::int32_t> hint(by_triangle ? from.points.size() : 0, -1);

  struct Scratch {  // per worker thread, reused by all its chunks
    std::vector<std::uint32_t> seen;
    std::uint32_t stamp = 0;
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  auto local_scratch = [&]() -> Scratch& {
    Scratch& local = scratch.local();
    if (local.seen.size() != grid.triangles()) local.seen.assign(grid.triangles(), 0);
    return local;
  };
  auto corner = [&](std::int64_t item, int c) -> const Vec3& {
    return from.points[from.triangles[static_cast<std::size_t>(item)][c]];
  };
  auto centroid = [&](std::int64_t item) -> Vec3 {
    const Vec3 &a = corner(item, 0), &b = corner(item, 1), &c = corner(item, 2);
    return {(a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3, (a[2] + b[2] + c[2]) / 3};
  };

  // A first estimate, measured at a spread of samples, so that the culling below has a good cut
  // from the start instead of each chunk raising its own from zero. Real samples' distances, so
  // it cannot exceed the result.
  double seed = 0;
  Vec3 seed_at{0, 0, 0};
  {
    Scratch& local = local_scratch();
    const auto items = static_cast<std::int64_t>(by_triangle ? from.triangles.size() : used_points.size());
    const std::int64_t step = std::max<std::int64_t>(1, items / kSeedSamples);
    for (std::int64_t i = step / 2; i < items; i += step) {
      const Vec3 q = by_triangle ? centroid(i) : from.points[used_points[static_cast<std::size_t>(i)]];
      std::int32_t nearest = -1;
      const double d2 = grid.squared_distance(q, kInf, local.seen, local.stamp, &nearest);
      if (d2 > seed || i == step / 2) {
        seed = std::max(seed, d2);
        seed_at = q;
      }
    }
  }
  std::atomic<double> shared_worst{seed};  // squared; only ever a distance some sample has

  // One pass over `items` work items in fixed chunks; item(i, visit) visits the samples of item
  // i. Returns the largest squared distance measured and where (the first chunk's, in order).
  auto pass = [&](std::int64_t items, std::int64_t chunk, auto&& item) -> std::pair<double, Vec3> {
    const std::int64_t chunks = (items + chunk - 1) / chunk;
    std::vector<double> worst(static_cast<std::size_t>(chunks), 0.0);
    std::vector<Vec3> worst_at(static_cast<std::size_t>(chunks), Vec3{0, 0, 0});
    core::parallel_for_chunks(0, chunks, 1, options.threads, [&](std::int64_t c_begin, std::int64_t c_end, std::int64_t) {
      Scratch& local = local_scratch();
      for (std::int64_t ch = c_begin; ch < c_end; ++ch) {
        double w = 0;  // the largest squared distance measured in this chunk
        Vec3 w_at{0, 0, 0};
        auto cut = [&] { return std::max(w, shared_worst.load(std::memory_order_relaxed)); };
        // The last sample and an upper bound on its distance, and the target triangles that gave
        // recent bounds.
        Vec3 prev{0, 0, 0};
        double prev_d = kInf;
        std::int32_t prev_t = -1;  // the target triangle of that bound
        Recent recent;
        // Only the maximum matters: a sample whose distance is known to be at most the largest
        // found so far (here or in another chunk) cannot raise it and is not measured. Its upper
        // bounds, cheapest first: the last sample's bound plus the step to it (enlarged so that
        // round-off cannot make it too small; its distance to the last sample's triangle is at
        // most that, so that triangle is the one returned); its distance to a candidate target triangle (the
        // caller's, then recent ones); any target triangle within the cut (a search that stops at
        // the first). Only a sample farther than the cut from every target triangle is measured.
        // Returns the target triangle that bounded the sample or was nearest (-1: none); either way
        // it is within the cut of the sample.
        auto visit = [&](const Vec3& q, const std::int32_t* cand, int n_cand) -> std::int32_t {
          const double c2 = cut();
          if (std::isfinite(prev_d)) {
            const double b = (prev_d + std::sqrt(dot(sub(q, prev), sub(q, prev)))) * (1 + 1e-9);
            if (b * b <= c2) return prev_t;
          }
          double bound2 = kInf;
          auto try_bound = [&](std::int32_t t) {
            const double d2 = grid.squared_distance_to(t, q);
            if (d2 <= c2) {
              prev = q;
              prev_d = std::sqrt(d2);
              prev_t = t;
              return true;
            }
            bound2 = std::min(bound2, d2);
            return false;
          };
          for (int i = 0; i < n_cand; ++i) {
            if (cand[i] >= 0 && try_bound(cand[i])) return cand[i];
          }
          for (const std::int32_t t : recent) {
            if (std::find(cand, cand + n_cand, t) == cand + n_cand && try_bound(t)) return t;
          }
          std::int32_t hit = -1;
          double hit_d2 = kInf;
          if (grid.any_within(q, c2, &hit, &hit_d2)) {
            recent.note(hit);
            prev = q;
            prev_d = std::sqrt(hit_d2);
            prev_t = hit;
            return hit;
          }
          std::int32_t nearest = -1;
          const double d2 = grid.squared_distance(q, bound2, local.seen, local.stamp, &nearest);
          recent.note(nearest);
          if (d2 > w) {
            w = d2;
            w_at = q;
            double seen_worst = shared_worst.load(std::memory_order_relaxed);
            while (w > seen_worst && !shared_worst.compare_exchange_weak(seen_worst, w, std::memory_order_relaxed)) {
            }
          }
          prev = q;
          prev_d = std::sqrt(d2);
          prev_t = nearest;
          return nearest;
        };
        const std::int64_t i_end = std::min(items, (ch + 1) * chunk);
        for (std::int64_t i = ch * chunk; i < i_end; ++i) item(i, visit, cut, recent);
        worst[static_cast<std::size_t>(ch)] = w;
        worst_at[static_cast<std::size_t>(ch)] = w_at;
      }
    });
    if (worst.empty()) return {0.0, Vec3{0, 0, 0}};
    const auto top = std::max_element(worst.begin(), worst.end());
    return {*top, worst_at[static_cast<std::size_t>(top - worst.begin())]};
  };

  // The vertices.
  const auto vertex_pass = pass(static_cast<std::int64_t>(used_points.size()), kChunk,
                                [&](std::int64_t i, auto& visit, auto&, const Recent&) {
                                  const std::int32_t v = used_points[static_cast<std::size_t>(i)];
                                  const std::int32_t t = visit(from.points[v], nullptr, 0);
                                  if (by_triangle) hint[v] = t;
                                });
  std::pair<double, Vec3> triangle_pass{0.0, Vec3{0, 0, 0}};
  if (by_triangle) {
    // The centroids and edge mid-points. A hint of -1 is no candidate.
    triangle_pass = pass(static_cast<std::int64_t>(from.triangles.size()), kChunk / 4,
                         [&](std::int64_t i, auto& visit, auto& cut, const Recent& recent) {
                           const Triangle& tr = from.triangles[static_cast<std::size_t>(i)];
                           const Vec3 &a = from.points[tr[0]], &b = from.points[tr[1]], &c = from.points[tr[2]];
                           const std::int32_t h[3] = {hint[tr[0]], hint[tr[1]], hint[tr[2]]};
                           // One target triangle within the cut of all three corners bounds every
                           // sample (convexity); a corner's own hint is within it already.
                           if (h[0] >= 0 && h[0] == h[1] && h[1] == h[2]) return;
                           const Vec3* corners[3] = {&a, &b, &c};
                           const double c2 = cut();
                           for (int k = 0; k < 3; ++k) {
                             if (h[k] < 0 || (k > 0 && h[k] == h[0]) || (k > 1 && h[k] == h[1])) continue;
                             bool all = true;
                             for (int j = 0; j < 3 && all; ++j) {
                               all = h[j] == h[k] || grid.squared_distance_to(h[k], *corners[j]) <= c2;
                             }
                             if (all) return;
                           }
                           if (covered_by_recent(grid, recent, a, b, c, c2)) return;
                           const auto samples = triangle_samples(a, b, c);
                           visit(samples[3], h, 3);
                           // A mid-point between two corners with the same hint is within the cut
                           // of it (convexity again).
                           for (int e = 0; e < 3; ++e) {
                             const std::int32_t ends[2] = {h[e], h[(e + 1) % 3]};
                             if (ends[0] >= 0 && ends[0] == ends[1]) continue;
                             visit(samples[4 + e], ends, 2);
                           }
                         });
  }
  // The largest, the vertices' first on a tie (then the first chunk's), or the seed's sample when
  // no pass measured more.
  const double top = std::max(vertex_pass.first, triangle_pass.first);
  if (at) {
    *at = !(top > seed) ? seed_at : vertex_pass.first >= triangle_pass.first ? vertex_pass.second : triangle_pass.second;
  }
  return std::sqrt(std::max(seed, top));
}

}  // namespace

namespace {

// samples_farther_than over the triangles of `from` listed in `only`, or all of them when it is
// null.
std::vector<FarSample> far_samples(const SurfaceMesh& from, const std::vector<std::int32_t>* only,
                                   const DistanceGrid& grid, bool grid_ok, double tolerance,
                                   const HausdorffOptions& options) {
  std::vector<FarSample> out;
  const auto items = static_cast<std::int64_t>(only ? only->size() : from.triangles.size());
  if (items == 0 || !(tolerance >= 0)) return out;
  auto triangle_of = [&](std::int64_t i) { return only ? (*only)[static_cast<std::size_t>(i)] : static_cast<std::int32_t>(i); };
  if (!grid_ok) {
    for (std::int64_t i = 0; i < items; ++i) {
      const std::int32_t t = triangle_of(i);
      out.push_back({from.points[from.triangles[t][0]], kInf, t, -1});
    }
    return out;
  }
  const double c2 = tolerance * tolerance;
  struct Scratch {
    std::vector<std::uint32_t> seen;
    std::uint32_t stamp = 0;
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  auto local_scratch = [&]() -> Scratch& {
    Scratch& local = scratch.local();
    if (local.seen.size() != grid.triangles()) local.seen.assign(grid.triangles(), 0);
    return local;
  };
  // The corners first, each vertex once (a vertex is a corner of about six triangles); its hint
  // is a target triangle within the tolerance of vertex v, -1 when there is none (a far vertex,
  // measured again with each of its triangles below). The last two triangles that bounded a
  // vertex are tried before the grid (consecutive vertices are near each other).
  // For a few listed triangles (the restore's rounds) the corners are sorted ids and their hints
  // are found by binary search, so no array of the whole surface's size is filled.
  std::vector<std::int32_t> corners;
  if (only) {
    for (std::int64_t i = 0; i < items; ++i)
      for (const std::int32_t v : from.triangles[static_cast<std::size_t>(triangle_of(i))]) corners.push_back(v);
    std::sort(corners.begin(), corners.end());
    corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
  } else {
    std::vector<char> used(from.points.size(), 0);
    for (std::int64_t i = 0; i < items; ++i)
      for (const std::int32_t v : from.triangles[static_cast<std::size_t>(triangle_of(i))]) used[v] = 1;
    for (std::size_t v = 0; v < used.size(); ++v)
      if (used[v]) corners.push_back(static_cast<std::int32_t>(v));
  }
  // corner_hint[i]: the hint of vertex corners[i].
  std::vector<std::int32_t> corner_hint(corners.size(), -1);
  std::vector<std::int32_t> dense_hint;  // by vertex id, for a whole surface
  auto hint_of = [&](std::int32_t v) {
    if (!only) return dense_hint[static_cast<std::size_t>(v)];
    return corner_hint[static_cast<std::size_t>(std::lower_bound(corners.begin(), corners.end(), v) - corners.begin())];
  };
  core::parallel_for_chunks(0, static_cast<std::int64_t>(corners.size()), kChunk, options.threads,
                            [&](std::int64_t v_begin, std::int64_t v_end, std::int64_t) {
                              Scratch& local = local_scratch();
                              Recent recent;
                              for (std::int64_t i = v_begin; i < v_end; ++i) {
                                const std::int32_t v = corners[static_cast<std::size_t>(i)];
                                const Vec3& q = from.points[v];
                                std::int32_t hit = -1;
                                for (const std::int32_t r : recent)
                                  if (grid.squared_distance_to(r, q) <= c2) {
                                    hit = r;
                                    break;
                                  }
                                double hit_d2 = kInf;
                                if (hit < 0 && grid.any_within(q, c2, &hit, &hit_d2)) recent.note(hit);
                                if (hit < 0) {
                                  std::int32_t nearest = -1;
                                  if (grid.squared_distance(q, kInf, local.seen, local.stamp, &nearest) <= c2) hit = nearest;
                                }
                                corner_hint[static_cast<std::size_t>(i)] = hit;
                              }
                            });
  if (!only) {
    dense_hint.assign(from.points.size(), -1);
    for (std::size_t i = 0; i < corners.size(); ++i) dense_hint[static_cast<std::size_t>(corners[i])] = corner_hint[i];
    std::vector<std::int32_t>().swap(corner_hint);
  }
  const std::int64_t chunk = kChunk / 4;
  const std::int64_t chunks = (items + chunk - 1) / chunk;
  std::vector<std::vector<FarSample>> found(static_cast<std::size_t>(chunks));
  core::parallel_for_chunks(0, chunks, 1, options.threads, [&](std::int64_t c_begin, std::int64_t c_end, std::int64_t) {
    Scratch& local = local_scratch();
    for (std::int64_t ch = c_begin; ch < c_end; ++ch) {
      Recent recent;
      std::vector<FarSample>& mine = found[static_cast<std::size_t>(ch)];
      const std::int64_t i_end = std::min(items, (ch + 1) * chunk);
      for (std::int64_t i = ch * chunk; i < i_end; ++i) {
        const std::int32_t t = triangle_of(i);
        const Triangle& tr = from.triangles[static_cast<std::size_t>(t)];
        const Vec3 &a = from.points[tr[0]], &b = from.points[tr[1]], &c = from.points[tr[2]];
        const std::int32_t h[3] = {hint_of(tr[0]), hint_of(tr[1]), hint_of(tr[2])};
        // One target triangle within the tolerance of all three corners is within it of every
        // point of this triangle (the distance to one triangle is convex): nothing is far.
        if (h[0] >= 0 && h[0] == h[1] && h[1] == h[2]) continue;
        const Vec3* corner[3] = {&a, &b, &c};
        bool covered = false;
        for (int k = 0; k < 3 && !covered; ++k) {
          if (h[k] < 0 || (k > 0 && h[k] == h[0]) || (k > 1 && h[k] == h[1])) continue;
          covered = true;
          for (int j = 0; j < 3 && covered; ++j)
            covered = h[j] == h[k] || grid.squared_distance_to(h[k], *corner[j]) <= c2;
        }
        if (covered || covered_by_recent(grid, recent, a, b, c, c2)) continue;
        const auto samples = triangle_samples(a, b, c);
        for (int s = 0; s < 7; ++s) {
          // A corner with a hint is within the tolerance; so is an edge mid-point whose two ends
          // share one (convexity again).
          if (s < 3 && h[s] >= 0) continue;
          if (s >= 4 && h[s - 4] >= 0 && h[s - 4] == h[(s - 3) % 3]) continue;
          const Vec3& q = samples[static_cast<std::size_t>(s)];
          std::int32_t hit = -1;
          double hit_d2 = kInf;
          if (grid.any_within(q, c2, &hit, &hit_d2)) {
            recent.note(hit);
            continue;
          }
          std::int32_t nearest = -1;
          const double d2 = grid.squared_distance(q, kInf, local.seen, local.stamp, &nearest);
          if (d2 <= c2) continue;  // any_within is exact; round-off only
          mine.push_back({q, std::sqrt(d2), t, nearest});
        }
      }
    }
  });
  for (auto& f : found) out.insert(out.end(), f.begin(), f.end());
  std::stable_sort(out.begin(), out.end(), [](const FarSample& x, const FarSample& y) { return x.distance > y.distance; });
  return out;
}

}  // namespace

struct DistanceIndex::Impl {
  DistanceGrid grid;
  bool ok = false;  // false: the surface has no non-degenerate triangle
};

DistanceIndex::DistanceIndex(const SurfaceMesh& surface, int threads)
    : surface_(&surface), impl_(std::make_unique<Impl>()) {
  impl_->ok = impl_->grid.build(surface, threads);
}

DistanceIndex::~DistanceIndex() = default;

std::vector<FarSample> samples_farther_than(const SurfaceMesh& from, const DistanceIndex& to, double tolerance,
                                            const HausdorffOptions& options) {
  return far_samples(from, nullptr, to.impl().grid, to.impl().ok, tolerance, options);
}

std::vector<FarSample> samples_farther_than(const SurfaceMesh& from, const std::vector<std::int32_t>& only,
                                            const DistanceIndex& to, double tolerance, const HausdorffOptions& options) {
  return far_samples(from, &only, to.impl().grid, to.impl().ok, tolerance, options);
}

std::vector<FarSample> samples_farther_than(const SurfaceMesh& from, const SurfaceMesh& to, double tolerance,
                                            const HausdorffOptions& options) {
  if (from.triangles.empty()) return {};
  return samples_farther_than(from, DistanceIndex(to, options.threads), tolerance, options);
}

std::vector<FarSample> samples_farther_than(const SurfaceMesh& from, const std::vector<std::int32_t>& only,
                                            const SurfaceMesh& to, double tolerance, const HausdorffOptions& options) {
  if (only.empty()) return {};
  return samples_farther_than(from, only, DistanceIndex(to, options.threads), tolerance, options);
}

double directed_hausdorff(const SurfaceMesh& from, const DistanceIndex& to, const HausdorffOptions& options,
                          Vec3* at) {
  Vec3 where{0, 0, 0};
  const double d = one_sided(from, to.impl().grid, to.impl().ok, options, &where);
  if (at) *at = where;
  return d;
}

HausdorffResult hausdorff_distance(const SurfaceMesh& a, const SurfaceMesh& b,
                                   const HausdorffOptions& options) {
  HausdorffResult r;
  r.a_to_b = directed_hausdorff(a, DistanceIndex(b, options.threads), options, &r.a_to_b_at);
  r.b_to_a = directed_hausdorff(b, DistanceIndex(a, options.threads), options, &r.b_to_a_at);
  r.symmetric = std::max(r.a_to_b, r.b_to_a);
  return r;
}

}  // namespace labelmesh::meshing
