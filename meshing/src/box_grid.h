// Internal to meshing: every pair of overlapping axis-aligned boxes, found in a uniform grid of
// "home" cells: the broad phase of the global self-intersection check and of the local re-checks.
//
// Each box is filed under the cell that holds its lower corner. The cell size c is a little more
// than a high quantile (99%) of the boxes' extents. Two boxes of extent under c/1.01 that overlap
// have lower corners less than c apart along every axis, so their home cells are at most one
// cell apart. Each unordered pair of such "small" boxes is then met exactly once by pairing every
// box with the later boxes of its own cell and with the boxes of the 13 cells of its forward
// half-neighbourhood (offsets (di, dj, dk) > (0, 0, 0) lexicographically). The few larger boxes
// ("big") are queried against the home cells their box can reach, and against each other with
// CGAL's box_intersection_d.
//
// Layout: the small boxes are stored sorted by home cell, column by column (x cell i) and inside
// a column by the plane index j * nz + k (a counting sort, stable in box index). A visit of a
// chunk of columns builds, for the current and the next column, a dense offset table over the
// (j, k) plane, so a neighbour cell's boxes are one contiguous range of the stored boxes.
//
// The work is cut into chunks whose bounds depend on the input only, so pairs collected per
// chunk and sorted afterwards are the same for any thread count. When no grid of bounded size
// fits (extents that vary by orders of magnitude, say), usable() is false and the caller uses
// another broad phase.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace labelmesh::meshing::detail {

struct FloatBox {
  std::array<float, 3> lo, hi;
};

// Closed boxes; evaluated without branches (most tests in a grid cell fail on one axis or
// another, unpredictably).
inline bool boxes_overlap(const FloatBox& a, const FloatBox& b) {
  return (a.lo[0] <= b.hi[0]) & (b.lo[0] <= a.hi[0]) & (a.lo[1] <= b.hi[1]) & (b.lo[1] <= a.hi[1]) &
         (a.lo[2] <= b.hi[2]) & (b.lo[2] <= a.hi[2]);
}

class BoxGrid {
 public:
  // The grid over `boxes` (taken: stored in home-cell order). `threads`: for building.
  BoxGrid(std::vector<FloatBox> boxes, int threads);

  bool usable() const { return usable_; }
  // Chunks of work: column chunks first, then chunks of big boxes, then one chunk for the pairs
  // of big boxes.
  std::int64_t chunks() const { return usable_ ? column_chunks() + big_chunks() + 1 : 0; }

  // The grid's own numbering of the boxes ("positions"): the small boxes in home-cell order, then
  // the big ones. Position -> index into the boxes given.
  std::int64_t positions() const { return static_cast<std::int64_t>(id_.size()); }
  std::int32_t box_of(std::int64_t position) const { return id_[position]; }

  // Calls pair(s, t) (positions, s != t, in either order) for the overlapping pairs of chunk
  // `chunk`. Over all chunks, every overlapping pair comes exactly once. Thread-safe for
  // distinct chunks.
  template <class F>
  void visit(std::int64_t chunk, F&& pair) const {
    if (chunk < column_chunks()) {
      visit_columns(chunk, pair);
    } else if (chunk < column_chunks() + big_chunks()) {
      visit_big(chunk - column_chunks(), pair);
    } else {
      visit_big_pairs(pair);
    }
  }

  // Calls f(position) for every small box overlapping `box` (any box, not only one of the
  // grid's); the big ones are positions() - big_boxes() .. positions() - 1, for the caller.
  template <class F>
  void query_small(const FloatBox& box, F&& f) const;
  const FloatBox& box_at(std::int64_t position) const { return box_[position]; }

  double cell_size() const { return cell_; }
  std::int64_t big_boxes() const { return static_cast<std::int64_t>(id_.size()) - n_small_; }

 private:
  std::int64_t column_chunks() const { return static_cast<std::int64_t>(chunk_columns_.size()) - 1; }
  std::int64_t big_chunks() const { return (big_boxes() + kBigPerChunk - 1) / kBigPerChunk; }
  std::array<std::int64_t, 3> cell_of(const std::array<float, 3>& p) const;
  // off[p] for p = 0 .. plane: the first position of column i whose plane cell is >= p.
  void build_offsets(std::int64_t i, std::vector<std::int64_t>& off) const;
  template <class F>
  void visit_columns(std::int64_t chunk, F& pair) const;
  template <class F>
  void visit_big(std::int64_t chunk, F& pair) const;
  void visit_big_pairs(const std::function<void(std::int64_t, std::int64_t)>& pair) const;

  static constexpr std::int64_t kBigPerChunk = 256;
  bool usable_ = false;
  double cell_ = 0;
  std::array<double, 3> origin_{0, 0, 0};
  std::array<std::int64_t, 3> n_{0, 0, 0};  // cells along x, y, z
  // Column i holds the small boxes at positions [col_begin_[i], col_begin_[i + 1]), position s
  // in plane cell plane_[s] = j * nz + k. Big boxes follow at [n_small_, positions()).
  std::int64_t n_small_ = 0;
  std::vector<std::int64_t> col_begin_;
  std::vector<FloatBox> box_;  // per position
  std::vector<std::int32_t> id_;
  std::vector<std::int32_t> plane_;
  std::vector<std::int64_t> chunk_columns_;  // column chunk c: columns [chunk_columns_[c], [c + 1])
};

template <class F>
void BoxGrid::visit_columns(std::int64_t chunk, F& pair) const {
  const std::int64_t nx = n_[0], ny = n_[1], nz = n_[2];
  thread_local std::vector<std::int64_t> off_a, off_b;
  std::vector<std::int64_t>* cur = &off_a;
  std::vector<std::int64_t>* next = &off_b;
  const std::int64_t i0 = chunk_columns_[chunk], i1 = chunk_columns_[chunk + 1];
  bool cur_built = false;
  for (std::int64_t i = i0; i < i1; ++i) {
    const std::int64_t b0 = col_begin_[i], b1 = col_begin_[i + 1];
    const bool has_next = i + 1 < nx && col_begin_[i + 2] > col_begin_[i + 1];
    if (b0 == b1) {
      cur_built = false;
      continue;
    }
    if (!cur_built) build_offsets(i, *cur);
    if (has_next) build_offsets(i + 1, *next);
    const std::int64_t* oc = cur->data();
    const std::int64_t* on = next->data();
    const FloatBox* box = box_.data();
    auto scan = [&](std::int64_t a, std::int64_t s, std::int64_t e) {
      const FloatBox ba = box[a];
      for (std::int64_t t = s; t < e; ++t) {
        if (boxes_overlap(ba, box[t])) pair(a, t);
      }
    };
    for (std::int64_t a = b0; a < b1; ++a) {
      const std::int64_t p = plane_[a], j = p / nz, k = p % nz;
      const std::int64_t klo = k > 0 ? k - 1 : 0, khi = k + 1 < nz ? k + 1 : nz - 1;
      scan(a, a + 1, oc[p + 1]);                      // own cell, later boxes
      if (k + 1 < nz) scan(a, oc[p + 1], oc[p + 2]);  // (0, 0, +1)
      if (j + 1 < ny) scan(a, oc[(j + 1) * nz + klo], oc[(j + 1) * nz + khi + 1]);  // (0, +1, *)
      if (has_next) {                                 // (+1, *, *)
        const std::int64_t jlo = j > 0 ? j - 1 : 0, jhi = j + 1 < ny ? j + 1 : ny - 1;
        for (std::int64_t jj = jlo; jj <= jhi; ++jj) scan(a, on[jj * nz + klo], on[jj * nz + khi + 1]);
      }
    }
    std::swap(cur, next);
    cur_built = has_next;
  }
}

template <class F>
void BoxGrid::query_small(const FloatBox& box, F&& f) const {
  const std::int64_t nz = n_[2];
  // A small box overlapping `box` has its lower corner less than a cell below box.lo.
  auto c0 = cell_of(box.lo);
  const auto c1 = cell_of(box.hi);
  for (int d = 0; d < 3; ++d) c0[d] = c0[d] > 0 ? c0[d] - 1 : 0;
  for (std::int64_t i = c0[0]; i <= c1[0]; ++i) {
    const auto first = plane_.begin() + col_begin_[i], last = plane_.begin() + col_begin_[i + 1];
    if (first == last) continue;
    for (std::int64_t j = c0[1]; j <= c1[1]; ++j) {
      const auto s = std::lower_bound(first, last, static_cast<std::int32_t>(j * nz + c0[2]));
      const auto e = std::upper_bound(s, last, static_cast<std::int32_t>(j * nz + c1[2]));
      for (auto it = s; it != e; ++it) {
        const std::int64_t t = it - plane_.begin();
        if (boxes_overlap(box, box_[t])) f(t);
      }
    }
  }
}

template <class F>
void BoxGrid::visit_big(std::int64_t chunk, F& pair) const {
  const std::int64_t g0 = n_small_ + chunk * kBigPerChunk;
  const std::int64_t g1 = std::min<std::int64_t>(g0 + kBigPerChunk, positions());
  for (std::int64_t g = g0; g < g1; ++g) query_small(box_[g], [&](std::int64_t t) { pair(g, t); });
}

}  // namespace labelmesh::meshing::detail
