// The uniform grid behind labelmesh's point queries. Items (triangles, voxel faces) with bounding
// boxes are listed in every cell their box overlaps; the cells are one CSR array. Nearest and
// within-a-distance queries start in the query point's own cell and widen until no unvisited
// cell can hold anything nearer; a ray walk visits the cells a ray crosses, in order. Used by
// the Hausdorff distance and the undo of far moves (meshing/src/distance.cpp, behind
// DistanceIndex), the agreement's distances (meshing/src/agreement_distance.cpp) and the region
// seeds' neighbourhoods and ray casts (core/src/region_seeds.cpp). What an item is and how far it
// is from a point is the caller's, given as functions.
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "labelmesh/core/parallel.h"
#include "labelmesh/core/types.h"

namespace labelmesh::core {

struct Box3 {
  Vec3 lo, hi;
};

// Squared distance from p to the nearest point of the box [lo, hi] (0 inside).
inline double box_distance2(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  double d2 = 0;
  for (int i = 0; i < 3; ++i) {
    const double d = p[i] < lo[i] ? lo[i] - p[i] : (p[i] > hi[i] ? p[i] - hi[i] : 0.0);
    d2 += d * d;
  }
  return d2;
}

class UniformGrid {
 public:
  // Cubic cells over [lo, hi] of side at least `cell_size`, at least a 1024th of the largest
  // extent, and enlarged in steps of 1.25 until there are at most 8 cells per item (+ 64). Item i
  // (box_of(i) is its box, inside [lo, hi]) is listed in every cell its box overlaps, each cell's
  // list ascending. Built in fixed chunks on `threads` (0 = all); the grid is the same for any
  // count.
  template <class BoxOf>
  void build(std::int64_t n, const Vec3& lo, const Vec3& hi, double cell_size, BoxOf&& box_of, int threads) {
    lo_ = lo;
    const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    double h = std::max({cell_size, extent / 1024, 1e-300});
    for (;;) {
      for (int i = 0; i < 3; ++i) {
        dims_[i] = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::floor((hi[i] - lo[i]) / h)) + 1);
      }
      if (dims_[0] * dims_[1] * dims_[2] <= 8 * n + 64) break;
      h *= 1.25;
    }
    h_ = h;
    inv_ = 1.0 / h;
    const std::int64_t cells = dims_[0] * dims_[1] * dims_[2];
    begin_.assign(static_cast<std::size_t>(cells + 1), 0);
    auto for_cells = [&](std::int64_t k, auto&& f) {
      const Box3 r = box_of(k);
      std::int64_t c0[3], c1[3];
      for (int i = 0; i < 3; ++i) {
        c0[i] = cell(r.lo[i], i);
        c1[i] = cell(r.hi[i], i);
      }
      for (std::int64_t z = c0[2]; z <= c1[2]; ++z)
        for (std::int64_t y = c0[1]; y <= c1[1]; ++y)
          for (std::int64_t x = c0[0]; x <= c1[0]; ++x) f((z * dims_[1] + y) * dims_[0] + x);
    };
    // Counts (atomic: items of different chunks share cells), exclusive prefix sums, a fill that
    // advances each cell's start to its end, and a shift back, so no second offsets array (the
    // offsets are the grid's largest fresh allocation). The fill's order within a cell depends
    // on the threads' timing; sorting each cell's list makes the grid deterministic.
    constexpr std::int64_t kChunk = 1 << 16;
    core::parallel_for_chunks(0, n, kChunk, threads, [&](std::int64_t k0, std::int64_t k1, std::int64_t) {
      for (std::int64_t k = k0; k < k1; ++k) {
        for_cells(k, [&](std::int64_t c) {
          std::atomic_ref<std::int64_t>(begin_[static_cast<std::size_t>(c)]).fetch_add(1, std::memory_order_relaxed);
        });
      }
    });
    std::int64_t sum = 0;
    for (std::int64_t c = 0; c < cells; ++c) {
      const std::int64_t n_c = begin_[c];
      begin_[c] = sum;
      sum += n_c;
    }
    refs_.resize(static_cast<std::size_t>(sum));
    core::parallel_for_chunks(0, n, kChunk, threads, [&](std::int64_t k0, std::int64_t k1, std::int64_t) {
      for (std::int64_t k = k0; k < k1; ++k) {
        for_cells(k, [&](std::int64_t c) {
          const std::int64_t at =
              std::atomic_ref<std::int64_t>(begin_[static_cast<std::size_t>(c)]).fetch_add(1, std::memory_order_relaxed);
          refs_[static_cast<std::size_t>(at)] = static_cast<std::int32_t>(k);
        });
      }
    });
    std::copy_backward(begin_.begin(), begin_.end() - 1, begin_.end());
    begin_[0] = 0;
    core::parallel_for_chunks(0, cells, kChunk, threads, [&](std::int64_t c0, std::int64_t c1, std::int64_t) {
      for (std::int64_t c = c0; c < c1; ++c) {
        if (begin_[c + 1] - begin_[c] > 1) std::sort(refs_.begin() + begin_[c], refs_.begin() + begin_[c + 1]);
      }
    });
  }

  // Whether some item lies within sqrt(cut2) of p: within(item) decides for one item (and may
  // record it); the search stops at the first yes, in p's own cell first. False also when the
  // cells to search would be more than 125: the caller then measures, so the answer is only
  // ever a true "within".
  template <class Within>
  bool any_within(const Vec3& p, double cut2, Within&& within) const {
    if (!(cut2 > 0)) return false;
    const double r = std::sqrt(cut2);
    std::int64_t pc[3], c0[3], c1[3], box_cells = 1;
    for (int i = 0; i < 3; ++i) {
      pc[i] = cell(p[i], i);
      c0[i] = cell(p[i] - r, i);
      c1[i] = cell(p[i] + r, i);
      box_cells *= c1[i] - c0[i] + 1;
    }
    if (box_cells > 125) return false;
    auto search_cell = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
      if (cell_distance2(p, x, y, z) > cut2) return false;
      const std::int64_t c = (z * dims_[1] + y) * dims_[0] + x;
      for (std::int64_t k = begin_[c]; k < begin_[c + 1]; ++k) {
        if (within(refs_[k])) return true;
      }
      return false;
    };
    if (search_cell(pc[0], pc[1], pc[2])) return true;
    for (std::int64_t z = c0[2]; z <= c1[2]; ++z)
      for (std::int64_t y = c0[1]; y <= c1[1]; ++y)
        for (std::int64_t x = c0[0]; x <= c1[0]; ++x) {
          if ((x != pc[0] || y != pc[1] || z != pc[2]) && search_cell(x, y, z)) return true;
        }
    return false;
  }

  // The squared distance from p to the nearest item, given an upper bound `bound2` on it
  // (infinity if none): bound2 itself when no item is nearer. measure(item, best) gives the
  // item's squared distance, or anything not below `best` when it can tell cheaply that the item
  // is not nearer (its box; an item already measured: items are listed in several cells).
  // *nearest gets the item at the returned distance, or stays as it is.
  template <class Measure>
  double closest(const Vec3& p, double bound2, Measure&& measure, std::int32_t* nearest) const {
    double best = bound2;
    std::int64_t pc[3];
    for (int i = 0; i < 3; ++i) pc[i] = cell(p[i], i);
    auto visit_cell = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
      // An item nearer than best has its nearest point in a cell nearer than best (the grid
      // covers every item), where it is listed: farther cells can be skipped.
      if (cell_distance2(p, x, y, z) >= best) return;
      const std::int64_t c = (z * dims_[1] + y) * dims_[0] + x;
      for (std::int64_t k = begin_[c]; k < begin_[c + 1]; ++k) {
        const std::int32_t t = refs_[k];
        const double d2 = measure(t, best);
        if (d2 < best) {
          best = d2;
          *nearest = t;
        }
      }
    };
    visit_cell(pc[0], pc[1], pc[2]);
    std::int64_t c0[3], c1[3], box_cells = 0;
    if (std::isfinite(best)) {
      // Every item nearer than sqrt(best) has its nearest point within that radius of p.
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
        double gap = std::numeric_limits<double>::infinity();
        for (int i = 0; i < 3; ++i) {
          const double clo = lo_[i] + h_ * static_cast<double>(pc[i] - ring);
          const double chi = lo_[i] + h_ * static_cast<double>(pc[i] + ring + 1);
          if (pc[i] - ring > 0) gap = std::min(gap, p[i] - clo);
          if (pc[i] + ring < dims_[i] - 1) gap = std::min(gap, chi - p[i]);
        }
        if (gap == std::numeric_limits<double>::infinity() || (gap > 0 && gap * gap >= best)) break;
      }
    }
    return best;
  }

  // Calls f(item) for every item listed in a cell that overlaps the box [a, b] (an item may be
  // reported more than once).
  template <class F>
  void for_each_in_box(const Vec3& a, const Vec3& b, F&& f) const {
    std::int64_t c0[3], c1[3];
    for (int i = 0; i < 3; ++i) {
      c0[i] = cell(a[i], i);
      c1[i] = cell(b[i], i);
    }
    for (std::int64_t z = c0[2]; z <= c1[2]; ++z)
      for (std::int64_t y = c0[1]; y <= c1[1]; ++y)
        for (std::int64_t x = c0[0]; x <= c1[0]; ++x) {
          const std::int64_t c = (z * dims_[1] + y) * dims_[0] + x;
          for (std::int64_t k = begin_[c]; k < begin_[c + 1]; ++k) f(refs_[k]);
        }
  }

  // Visits the cells that the ray origin + t dir, t > 0, passes through, in order of t (grid
  // traversal after Amanatides and Woo, "A fast voxel traversal algorithm", 1987), starting in
  // the cell of the origin clamped into the grid. on_cell(first, last, t_exit) gets the items
  // [first, last) of a cell and the ray parameter where the ray leaves it, and returns false to
  // stop the walk. After the ray has left the grid, on_cell(nullptr, nullptr, infinity) is
  // called once (unless the walk stopped before).
  template <class OnCell>
  void walk(const Vec3& origin, const Vec3& dir, OnCell&& on_cell) const {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    std::int64_t at[3], step[3];
    double t_max[3], t_delta[3];
    for (int i = 0; i < 3; ++i) {
      at[i] = cell(origin[i], i);
      if (dir[i] > 0) {
        step[i] = 1;
        t_max[i] = (lo_[i] + static_cast<double>(at[i] + 1) * h_ - origin[i]) / dir[i];
        t_delta[i] = h_ / dir[i];
      } else if (dir[i] < 0) {
        step[i] = -1;
        t_max[i] = (lo_[i] + static_cast<double>(at[i]) * h_ - origin[i]) / dir[i];
        t_delta[i] = -h_ / dir[i];
      } else {
        step[i] = 0;
        t_max[i] = t_delta[i] = kInf;
      }
    }
    for (;;) {
      const std::int64_t c = (at[2] * dims_[1] + at[1]) * dims_[0] + at[0];
      const double t_exit = std::min({t_max[0], t_max[1], t_max[2]});
      if (!on_cell(refs_.data() + begin_[c], refs_.data() + begin_[c + 1], t_exit)) return;
      int axis = 0;
      if (t_max[1] < t_max[axis]) axis = 1;
      if (t_max[2] < t_max[axis]) axis = 2;
      at[axis] += step[axis];
      t_max[axis] += t_delta[axis];
      if (at[axis] < 0 || at[axis] >= dims_[axis]) {
        on_cell(nullptr, nullptr, kInf);
        return;
      }
    }
  }

 private:
  // Squared distance from p to cell (x, y, z).
  double cell_distance2(const Vec3& p, std::int64_t x, std::int64_t y, std::int64_t z) const {
    const std::int64_t c3[3] = {x, y, z};
    Vec3 clo, chi;
    for (int i = 0; i < 3; ++i) {
      clo[i] = lo_[i] + h_ * static_cast<double>(c3[i]);
      chi[i] = clo[i] + h_;
    }
    return box_distance2(p, clo, chi);
  }
  std::int64_t cell(double x, int i) const {
    const double c = std::floor((x - lo_[i]) * inv_);
    return static_cast<std::int64_t>(std::clamp(c, 0.0, static_cast<double>(dims_[i] - 1)));
  }

  Vec3 lo_{0, 0, 0};
  double h_ = 1, inv_ = 1;
  std::int64_t dims_[3] = {1, 1, 1};
  std::vector<std::int64_t> begin_;
  std::vector<std::int32_t> refs_;
};

}  // namespace labelmesh::core
