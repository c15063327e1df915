// A uniform grid for nearest-item queries over items with bounding boxes (triangles, voxel
// faces). The same idea as the private grid of distance.cpp (cells in one CSR array, each item
// listed in every cell its box overlaps, the query's own cell first, then rings of cells until
// no unvisited cell can be nearer); it is kept in its own file, generic over the item's distance
// function, so that the two can be unified later. Internal to meshing/.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "labelmesh/core/types.h"

namespace labelmesh::meshing::detail {

struct Box3 {
  Vec3 lo, hi;
};

class ClosestGrid {
 public:
  // `boxes[i]` bounds item i. `cell_size` (mm, > 0) is typically 1.5 to 2 mean item sizes; it is
  // enlarged when the grid would have more than 8 cells per item.
  void build(const std::vector<Box3>& boxes, double cell_size) {
    boxes_ = &boxes;
    if (boxes.empty()) return;
    lo_ = boxes[0].lo;
    Vec3 hi = boxes[0].hi;
    for (const Box3& b : boxes) {
      for (int i = 0; i < 3; ++i) {
        lo_[i] = std::min(lo_[i], b.lo[i]);
        hi[i] = std::max(hi[i], b.hi[i]);
      }
    }
    double h = std::max(cell_size, 1e-300);
    const double extent = std::max({hi[0] - lo_[0], hi[1] - lo_[1], hi[2] - lo_[2]});
    h = std::max(h, extent / 1024);
    const auto n = static_cast<std::int64_t>(boxes.size());
    for (;;) {
      for (int i = 0; i < 3; ++i) {
        dims_[i] = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::floor((hi[i] - lo_[i]) / h)) + 1);
      }
      if (dims_[0] * dims_[1] * dims_[2] <= 8 * n + 64) break;
      h *= 1.25;
    }
    h_ = h;
    inv_ = 1.0 / h;
    const std::int64_t cells = dims_[0] * dims_[1] * dims_[2];
    begin_.assign(static_cast<std::size_t>(cells + 1), 0);
    auto for_cells = [&](const Box3& r, auto&& f) {
      std::int64_t c0[3], c1[3];
      for (int i = 0; i < 3; ++i) {
        c0[i] = cell(r.lo[i], i);
        c1[i] = cell(r.hi[i], i);
      }
      for (std::int64_t z = c0[2]; z <= c1[2]; ++z)
        for (std::int64_t y = c0[1]; y <= c1[1]; ++y)
          for (std::int64_t x = c0[0]; x <= c1[0]; ++x) f((z * dims_[1] + y) * dims_[0] + x);
    };
    for (const Box3& r : boxes) for_cells(r, [&](std::int64_t c) { ++begin_[c + 1]; });
    for (std::int64_t c = 0; c < cells; ++c) begin_[c + 1] += begin_[c];
    refs_.resize(static_cast<std::size_t>(begin_[cells]));
    std::vector<std::int64_t> fill(begin_.begin(), begin_.end() - 1);
    for (std::size_t t = 0; t < boxes.size(); ++t) {
      for_cells(boxes[t], [&](std::int64_t c) { refs_[fill[c]++] = static_cast<std::int32_t>(t); });
    }
  }

  bool empty() const { return boxes_ == nullptr || boxes_->empty(); }

  // Squared distance from p to the nearest item; sq_dist(item, p) gives an item's squared
  // distance. Infinity when the grid is empty. An item may be measured more than once (it is
  // listed in several cells); the minimum does not change.
  template <class SqDist>
  double closest(const Vec3& p, SqDist&& sq_dist) const {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    if (empty()) return kInf;
    const std::vector<Box3>& boxes = *boxes_;
    double best = kInf;
    std::int64_t pc[3];
    for (int i = 0; i < 3; ++i) pc[i] = cell(p[i], i);
    auto visit_cell = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
      double d2 = 0;
      const std::int64_t c3[3] = {x, y, z};
      for (int i = 0; i < 3; ++i) {
        const double clo = lo_[i] + h_ * static_cast<double>(c3[i]);
        const double chi = clo + h_;
        const double d = p[i] < clo ? clo - p[i] : (p[i] > chi ? p[i] - chi : 0.0);
        d2 += d * d;
      }
      if (d2 >= best) return;
      const std::int64_t c = (z * dims_[1] + y) * dims_[0] + x;
      for (std::int64_t k = begin_[c]; k < begin_[c + 1]; ++k) {
        const std::int32_t t = refs_[k];
        const Box3& r = boxes[t];
        double b2 = 0;
        for (int i = 0; i < 3; ++i) {
          const double d = p[i] < r.lo[i] ? r.lo[i] - p[i] : (p[i] > r.hi[i] ? p[i] - r.hi[i] : 0.0);
          b2 += d * d;
        }
        if (b2 >= best) continue;
        best = std::min(best, sq_dist(t, p));
      }
    };
    visit_cell(pc[0], pc[1], pc[2]);
    const std::int64_t max_ring = std::max({dims_[0], dims_[1], dims_[2]});
    for (std::int64_t ring = 1; ring <= max_ring; ++ring) {
      if (std::isfinite(best)) {
        // Cells outside the rings visited so far are at least `gap` from p.
        double gap = kInf;
        const std::int64_t r = ring - 1;
        for (int i = 0; i < 3; ++i) {
          if (pc[i] - r > 0) gap = std::min(gap, p[i] - (lo_[i] + h_ * static_cast<double>(pc[i] - r)));
          if (pc[i] + r < dims_[i] - 1) gap = std::min(gap, lo_[i] + h_ * static_cast<double>(pc[i] + r + 1) - p[i]);
        }
        if (gap == kInf || (gap > 0 && gap * gap >= best)) break;
      }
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
    }
    return best;
  }

 private:
  std::int64_t cell(double x, int i) const {
    const double c = std::floor((x - lo_[i]) * inv_);
    return static_cast<std::int64_t>(std::clamp(c, 0.0, static_cast<double>(dims_[i] - 1)));
  }

  const std::vector<Box3>* boxes_ = nullptr;
  Vec3 lo_{0, 0, 0};
  double h_ = 1, inv_ = 1;
  std::int64_t dims_[3] = {1, 1, 1};
  std::vector<std::int64_t> begin_;
  std::vector<std::int32_t> refs_;
};

}  // namespace labelmesh::meshing::detail
