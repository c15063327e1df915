// Approximate two-sided Hausdorff distance between triangle surfaces. Each direction samples the
// source surface (vertices, and optionally triangle centroids and edge mid-points) and measures
// the distance of every sample to the target surface: closest point on a triangle (Ericson,
// "Real-Time Collision Detection", 5.1.5, in doubles) over the triangles found through a uniform
// grid of the target (each triangle listed in every cell its box overlaps). A query visits its
// own cell first and then only cells, and triangles, whose boxes are nearer than the best
// distance so far; the start bound comes from the previous sample (its distance plus the step
// between the two samples bounds the distance of this one), which keeps the search to a few
// cells because consecutive samples are neighbours on the surface. Without a bound (the first
// sample of a chunk) the search grows ring by ring until no unvisited cell can be nearer.
// Degenerate target triangles (exactly collinear corners) are left out.
// Since only the maximum is wanted, a sample is measured only when its bound (from the last
// measured sample: its distance plus the step to it) exceeds the largest distance found so far;
// skipped samples cannot raise the maximum, so it is exactly the one over all samples.
// Samples are processed in fixed chunks (core::parallel_for_chunks); chunks do not depend on the
// thread count and the result is a maximum, so it is the same for any number of threads.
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
#include "simplify/geometry.h"
#include "triangle_distance.h"

namespace labelmesh::meshing {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

constexpr std::int64_t kChunk = 4096;  // samples per chunk
constexpr double kInf = std::numeric_limits<double>::infinity();

inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

using simplify_detail::Box;
using simplify_detail::tri_box;


// Uniform grid over the target's triangles, cells in one CSR array. The grid keeps only the ids
// of the target's non-degenerate triangles and reads corners from the target's points: copying
// corners and boxes (120 bytes a triangle) made the build page-fault bound (1.0 s of 1.6 s on a
// 2 M-triangle surface).
class DistanceGrid {
 public:
  // False when `to` has no non-degenerate triangle.
  bool build(const SurfaceMesh& to) {
    to_ = &to;
    tris_.clear();
    tris_.reserve(to.triangles.size());
    double edge_sum = 0;
    Vec3 hi{0, 0, 0};
    bool first = true;
    for (std::size_t t = 0; t < to.triangles.size(); ++t) {
      const auto& tri = to.triangles[t];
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
      if (first) {
        lo_ = box.lo;
        hi = box.hi;
        first = false;
      }
      for (int i = 0; i < 3; ++i) {
        lo_[i] = std::min(lo_[i], box.lo[i]);
        hi[i] = std::max(hi[i], box.hi[i]);
      }
      edge_sum += std::sqrt(uu);
      tris_.push_back(static_cast<std::int32_t>(t));
    }
    if (tris_.empty()) return false;
    // Cells about 1.5 mean edges, but at most about 4 cells per triangle.
    const double n = static_cast<double>(tris_.size());
    const Vec3 ext = sub(hi, lo_);
    const double volume = std::max(ext[0], 1e-300) * std::max(ext[1], 1e-300) * std::max(ext[2], 1e-300);
    double h = 1.5 * edge_sum / n;
    const double extent = std::max({ext[0], ext[1], ext[2]});
    h = std::max({h, std::cbrt(volume / (4 * n)), extent / 1024, 1e-300});
    for (int i = 0; i < 3; ++i) {
      dims_[i] = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::floor(ext[i] / h)) + 1);
    }
    // Degenerate extents (a flat surface) are covered by the extent / 1024 and 4n bounds.
    while (dims_[0] * dims_[1] * dims_[2] > 8 * static_cast<std::int64_t>(n) + 64) {
      h *= 1.25;
      for (int i = 0; i < 3; ++i) {
        dims_[i] = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::floor(ext[i] / h)) + 1);
      }
    }
    h_ = h;
    inv_ = 1.0 / h;
    const std::int64_t cells = dims_[0] * dims_[1] * dims_[2];
    begin_.assign(static_cast<std::size_t>(cells + 1), 0);
    auto for_cells = [&](std::int32_t t, auto&& f) {
      const Box r = box(t);
      std::int64_t c0[3], c1[3];
      for (int i = 0; i < 3; ++i) {
        c0[i] = cell(r.lo[i], i);
        c1[i] = cell(r.hi[i], i);
      }
      for (std::int64_t z = c0[2]; z <= c1[2]; ++z)
        for (std::int64_t y = c0[1]; y <= c1[1]; ++y)
          for (std::int64_t x = c0[0]; x <= c1[0]; ++x) f((z * dims_[1] + y) * dims_[0] + x);
    };
    for (const std::int32_t t : tris_) for_cells(t, [&](std::int64_t c) { ++begin_[c + 1]; });
    for (std::int64_t c = 0; c < cells; ++c) begin_[c + 1] += begin_[c];
    refs_.resize(static_cast<std::size_t>(begin_[cells]));
    std::vector<std::int64_t> fill(begin_.begin(), begin_.end() - 1);
    for (std::size_t k = 0; k < tris_.size(); ++k) {
      for_cells(tris_[k], [&](std::int64_t c) { refs_[fill[c]++] = static_cast<std::int32_t>(k); });
    }
    return true;
  }
  std::size_t triangles() const { return tris_.size(); }

  // Squared distance from p to the surface, given an upper bound `bound2` on it (kInf if none).
  // stamp/seen: per-caller scratch marking visited triangles.
  double squared_distance(const Vec3& p, double bound2, std::vector<std::uint32_t>& seen,
                          std::uint32_t& stamp) const {
    if (++stamp == 0) {
      std::fill(seen.begin(), seen.end(), 0);
      stamp = 1;
    }
    double best = bound2;
    std::int64_t pc[3];
    for (int i = 0; i < 3; ++i) pc[i] = cell(p[i], i);
    auto visit_cell = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
      // Nearest point of the cell's box.
      double d2 = 0;
      const std::int64_t c3[3] = {x, y, z};
      for (int i = 0; i < 3; ++i) {
        const double clo = lo_[i] + h_ * static_cast<double>(c3[i]);
        const double chi = clo + h_;
        const double d = p[i] < clo ? clo - p[i] : (p[i] > chi ? p[i] - chi : 0.0);
        d2 += d * d;
      }
      // A triangle nearer than best has its nearest point in a cell nearer than best (the
      // grid covers every triangle), where it is listed: farther cells can be skipped.
      if (d2 >= best) return;
      const std::int64_t c = (z * dims_[1] + y) * dims_[0] + x;
      for (std::int64_t k = begin_[c]; k < begin_[c + 1]; ++k) {
        const std::int32_t t = refs_[k];
        if (seen[t] == stamp) continue;
        seen[t] = stamp;
        const auto& tri = to_->triangles[tris_[t]];
        const Vec3 &ta = to_->points[tri[0]], &tb = to_->points[tri[1]], &tc = to_->points[tri[2]];
        const Box r = tri_box(ta, tb, tc);
        double b2 = 0;
        for (int i = 0; i < 3; ++i) {
          const double d = p[i] < r.lo[i] ? r.lo[i] - p[i] : (p[i] > r.hi[i] ? p[i] - r.hi[i] : 0.0);
          b2 += d * d;
        }
        if (b2 >= best) continue;
        best = std::min(best, detail::squared_distance_to_triangle(p, ta, tb, tc));
      }
    };
    visit_cell(pc[0], pc[1], pc[2]);
    std::int64_t c0[3], c1[3], box_cells = 0;
    if (std::isfinite(best)) {
      // Every triangle nearer than sqrt(best) has its nearest point within that radius of p.
      const double r = std::sqrt(best);
      box_cells = 1;
      for (int i = 0; i < 3; ++i) {
        c0[i] = cell(p[i] - r, i);
        c1[i] = cell(p[i] + r, i);
        box_cells *= c1[i] - c0[i] + 1;
      }
    }
    if (box_cells > 0 && box_cells <= 125) {
      for (std::int64_t z = c0[2]; z <= c1[2]; ++z)
        for (std::int64_t y = c0[1]; y <= c1[1]; ++y)
          for (std::int64_t x = c0[0]; x <= c1[0]; ++x) {
            if (x != pc[0] || y != pc[1] || z != pc[2]) visit_cell(x, y, z);
          }
      return best;
    }
    // No bound, or a loose one: rings of cells around p's cell until none left can be nearer.
    const std::int64_t max_ring = std::max({dims_[0], dims_[1], dims_[2]});
    for (std::int64_t ring = 1; ring <= max_ring; ++ring) {
      for (std::int64_t z = pc[2] - ring; z <= pc[2] + ring; ++z) {
        if (z < 0 || z >= dims_[2]) continue;
        for (std::int64_t y = pc[1] - ring; y <= pc[1] + ring; ++y) {
          if (y < 0 || y >= dims_[1]) continue;
          const bool yz_face = std::abs(z - pc[2]) == ring || std::abs(y - pc[1]) == ring;
          for (std::int64_t x = pc[0] - ring; x <= pc[0] + ring; x += (yz_face ? 1 : 2 * ring)) {
            if (x >= 0 && x < dims_[0]) visit_cell(x, y, z);
          }
        }
      }
      if (std::isfinite(best)) {
        // Unvisited cells are at least this far from p (p's cell clamped into the grid).
        double gap = kInf;
        for (int i = 0; i < 3; ++i) {
          const double clo = lo_[i] + h_ * static_cast<double>(pc[i] - ring);
          const double chi = lo_[i] + h_ * static_cast<double>(pc[i] + ring + 1);
          if (pc[i] - ring > 0) gap = std::min(gap, p[i] - clo);
          if (pc[i] + ring < dims_[i] - 1) gap = std::min(gap, chi - p[i]);
        }
        if (gap == kInf || (gap > 0 && gap * gap >= best)) break;
      }
    }
    return best;
  }

 private:
  Box box(std::int32_t t) const {
    const auto& tri = to_->triangles[t];
    return tri_box(to_->points[tri[0]], to_->points[tri[1]], to_->points[tri[2]]);
  }
  std::int64_t cell(double x, int i) const {
    const double c = std::floor((x - lo_[i]) * inv_);
    return static_cast<std::int64_t>(std::clamp(c, 0.0, static_cast<double>(dims_[i] - 1)));
  }

  const SurfaceMesh* to_ = nullptr;
  std::vector<std::int32_t> tris_;  // ids of the target's non-degenerate triangles
  Vec3 lo_{0, 0, 0};
  double h_ = 1, inv_ = 1;
  std::int64_t dims_[3] = {1, 1, 1};
  std::vector<std::int64_t> begin_;
  std::vector<std::int32_t> refs_;
};

double one_sided(const SurfaceMesh& from, const SurfaceMesh& to, const HausdorffOptions& options) {
  DistanceGrid grid;
  if (!grid.build(to)) return from.triangles.empty() ? 0.0 : kInf;
  // Only points used by triangles are samples of the surface.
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
  const auto nv = static_cast<std::int64_t>(used_points.size());
  const std::int64_t per_tri = options.sample_triangles ? 4 : 0;
  // An edge's mid-point is sampled once, from the lowest-numbered triangle on the edge (bit e of
  // owns[t]: edge (t[e], t[e+1]) is t's to sample): the same points, a third fewer queries.
  std::vector<std::uint8_t> owns;
  if (options.sample_triangles) {
    const core::Csr stars = core::vertex_triangles(from);
    owns.assign(from.triangles.size(), 0);
    core::parallel_for_chunks(0, static_cast<std::int64_t>(from.triangles.size()), 1 << 14, options.threads,
                              [&](std::int64_t t0, std::int64_t t1, std::int64_t) {
                                for (std::int64_t t = t0; t < t1; ++t) {
                                  const auto& tri = from.triangles[t];
                                  for (int e = 0; e < 3; ++e) {
                                    const std::int32_t p = tri[e], q = tri[(e + 1) % 3];
                                    bool first = true;
                                    for (std::int64_t k = stars.offsets[p]; k < stars.offsets[p + 1] && first; ++k) {
                                      const std::int32_t u = stars.ids[k];
                                      if (u >= t) break;  // rows are ascending
                                      const auto& o = from.triangles[u];
                                      first = !(o[0] == q || o[1] == q || o[2] == q);
                                    }
                                    if (first) owns[t] |= static_cast<std::uint8_t>(1u << e);
                                  }
                                }
                              });
  }
  const std::int64_t total = nv + per_tri * static_cast<std::int64_t>(from.triangles.size());
  if (total == 0) return 0.0;
  // Sample i: a used vertex, then per triangle its centroid and three edge mid-points.
  auto sample = [&](std::int64_t i) -> Vec3 {
    if (i < nv) return from.points[used_points[i]];
    const std::int64_t j = i - nv;
    const auto& t = from.triangles[j / 4];
    const Vec3& a = from.points[t[0]];
    const Vec3& b = from.points[t[1]];
    const Vec3& c = from.points[t[2]];
    const int s = static_cast<int>(j % 4);
    if (s == 0) return {(a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3, (a[2] + b[2] + c[2]) / 3};
    const Vec3& p = from.points[t[s - 1]];
    const Vec3& q = from.points[t[s % 3]];
    return {(p[0] + q[0]) / 2, (p[1] + q[1]) / 2, (p[2] + q[2]) / 2};
  };
  const std::int64_t chunks = (total + kChunk - 1) / kChunk;
  std::vector<double> worst(static_cast<std::size_t>(chunks), 0.0);
  std::atomic<double> shared_worst{0.0};  // squared; only ever a distance some sample has
  // Visited-triangle marks, one array per worker thread, reused by all its chunks (one array per
  // chunk was a fresh allocation of the target's size per 4096 samples: on a 13.7 M-triangle
  // atlas surface that zero-filled ~160 GB and took 159 s of page faults).
  struct Scratch {
    std::vector<std::uint32_t> seen;
    std::uint32_t stamp = 0;
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  core::parallel_for_chunks(
      0, chunks, 1, options.threads, [&](std::int64_t c_begin, std::int64_t c_end, std::int64_t) {
        Scratch& local = scratch.local();
        if (local.seen.size() != grid.triangles()) local.seen.assign(grid.triangles(), 0);
        std::vector<std::uint32_t>& seen = local.seen;
        std::uint32_t& stamp = local.stamp;
        for (std::int64_t ch = c_begin; ch < c_end; ++ch) {
          const std::int64_t end = std::min(total, (ch + 1) * kChunk);
          Vec3 prev{0, 0, 0};
          double prev_d = kInf, w = 0;
          for (std::int64_t i = ch * kChunk; i < end; ++i) {
            if (i >= nv) {  // an edge mid-point another triangle samples
              const std::int64_t j = i - nv, s = j % 4;
              if (s != 0 && !(owns[j / 4] >> (s - 1) & 1)) continue;
            }
            const Vec3 q = sample(i);
            double bound2 = kInf;
            if (std::isfinite(prev_d)) {
              // Slightly enlarged so round-off cannot make the bound too small.
              const double b = (prev_d + std::sqrt(dot(sub(q, prev), sub(q, prev)))) * (1 + 1e-9);
              bound2 = b * b;
              // Only the maximum matters: a sample whose upper bound is no more than the largest
              // distance found so far (here or in another chunk) cannot raise it, so it is not
              // measured; the bound stays anchored at the last measured sample. The result is
              // the same.
              if (bound2 <= std::max(w, shared_worst.load(std::memory_order_relaxed))) continue;
            }
            const double d2 = grid.squared_distance(q, bound2, seen, stamp);
            if (d2 > w) {
              w = d2;
              double seen_worst = shared_worst.load(std::memory_order_relaxed);
              while (w > seen_worst && !shared_worst.compare_exchange_weak(seen_worst, w, std::memory_order_relaxed)) {
              }
            }
            prev = q;
            prev_d = std::sqrt(d2);
          }
          worst[static_cast<std::size_t>(ch)] = w;
        }
      });
  return std::sqrt(*std::max_element(worst.begin(), worst.end()));
}

}  // namespace

HausdorffResult hausdorff_distance(const SurfaceMesh& a, const SurfaceMesh& b,
                                   const HausdorffOptions& options) {
  HausdorffResult r;
  r.a_to_b = one_sided(a, b, options);
  r.b_to_a = one_sided(b, a, options);
  r.symmetric = std::max(r.a_to_b, r.b_to_a);
  return r;
}

}  // namespace labelmesh::meshing
