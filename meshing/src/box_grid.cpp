// The home-cell grid of boxes (see box_grid.h).
#include "box_grid.h"

#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <tbb/enumerable_thread_specific.h>

#include "labelmesh/core/parallel.h"

namespace labelmesh::meshing::detail {

namespace {

constexpr std::int64_t kBoxesPerChunk = 1 << 15;  // small boxes per column chunk (at least)
constexpr double kMargin = 1.01;                  // cell size / the largest small extent

double extent(const FloatBox& b) {
  return std::max({double(b.hi[0]) - double(b.lo[0]), double(b.hi[1]) - double(b.lo[1]),
                   double(b.hi[2]) - double(b.lo[2])});
}

// The box interface CGAL's box_intersection_d expects, for the pairs of big boxes.
struct CgalBox {
  using NT = float;
  using ID = std::size_t;
  const FloatBox* box;
  std::int32_t index;
  static int dimension() { return 3; }
  float min_coord(int d) const { return box->lo[d]; }
  float max_coord(int d) const { return box->hi[d]; }
  std::size_t id() const { return static_cast<std::size_t>(index); }
};

}  // namespace

std::array<std::int64_t, 3> BoxGrid::cell_of(const std::array<float, 3>& p) const {
  std::array<std::int64_t, 3> c;
  for (int d = 0; d < 3; ++d) {
    const double x = std::floor((double(p[d]) - origin_[d]) / cell_);
    c[d] = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::clamp(x, -1.0, double(n_[d]))), 0, n_[d] - 1);
  }
  return c;
}

BoxGrid::BoxGrid(std::vector<FloatBox> boxes, int threads) {
  const auto n = static_cast<std::int64_t>(boxes.size());
  if (n == 0 || n >= std::numeric_limits<std::int32_t>::max()) return;
  // The extent quantile from a fixed sample (every step-th box): no full sort of n floats.
  std::vector<double> sample;
  const std::int64_t step = std::max<std::int64_t>(1, n / 65536);
  for (std::int64_t b = 0; b < n; b += step) sample.push_back(extent(boxes[b]));
  auto q = sample.begin() + static_cast<std::ptrdiff_t>(0.99 * double(sample.size() - 1));
  std::nth_element(sample.begin(), q, sample.end());
  double small_extent = *q;
  if (!(small_extent > 0) || !std::isfinite(small_extent)) return;

  std::array<double, 3> lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (const FloatBox& b : boxes) {
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], double(b.lo[d]));
      hi[d] = std::max(hi[d], double(b.hi[d]));
    }
  }
  for (int d = 0; d < 3; ++d)
    if (!std::isfinite(lo[d]) || !std::isfinite(hi[d])) return;
  // Cells: at most 2^20 per axis, and a (j, k) plane of at most max(2^16, 2 n) cells, and 2^30
  // (its offset table is built once per column; plane indices are 32-bit); coarser cells where
  // the quantile would exceed that.
  const double plane_cap = std::min<double>(std::max<double>(1 << 16, 2.0 * double(n)), double(1 << 30));
  for (int attempt = 0;; ++attempt) {
    if (attempt > 64) return;
    cell_ = kMargin * small_extent;
    for (int d = 0; d < 3; ++d) n_[d] = static_cast<std::int64_t>(std::floor((hi[d] - lo[d]) / cell_)) + 1;
    const double plane = double(n_[1]) * double(n_[2]);
    const double longest = double(std::max({n_[0], n_[1], n_[2]}));
    if (plane <= plane_cap && longest <= double(1 << 20)) break;
    small_extent *= std::max({1.01, std::sqrt(plane / plane_cap), longest / double(1 << 20)});
  }
  origin_ = lo;

  // Big boxes apart; the small ones bucketed by column (stable).
  col_begin_.assign(static_cast<std::size_t>(n_[0]) + 1, 0);
  std::vector<std::int32_t> big_id;
  std::vector<std::int32_t> column(static_cast<std::size_t>(n), -1);
  double big_rows = 0;  // (columns x rows) the big boxes' queries walk: bounded, or no grid
  for (std::int64_t b = 0; b < n; ++b) {
    const FloatBox& box = boxes[b];
    if (extent(box) > small_extent) {
      big_id.push_back(static_cast<std::int32_t>(b));
      const auto c0 = cell_of(box.lo), c1 = cell_of(box.hi);
      big_rows += double(c1[0] - c0[0] + 2) * double(c1[1] - c0[1] + 2);
      continue;
    }
    column[b] = static_cast<std::int32_t>(cell_of(box.lo)[0]);
    ++col_begin_[column[b] + 1];
  }
  if (big_rows > 16.0 * double(n) + 1e6) return;
  for (std::int64_t i = 0; i < n_[0]; ++i) col_begin_[i + 1] += col_begin_[i];
  const std::int64_t n_small = col_begin_[n_[0]];
  std::vector<std::int32_t> by_column(static_cast<std::size_t>(n_small));
  {
    std::vector<std::int64_t> fill(col_begin_.begin(), col_begin_.end() - 1);
    for (std::int64_t b = 0; b < n; ++b)
      if (column[b] >= 0) by_column[fill[column[b]]++] = static_cast<std::int32_t>(b);
  }
  column = {};
  // Column chunks: cut where a chunk has reached kBoxesPerChunk boxes (input-only bounds).
  chunk_columns_.push_back(0);
  for (std::int64_t i = 0; i < n_[0]; ++i) {
    if (col_begin_[i + 1] - col_begin_[chunk_columns_.back()] >= kBoxesPerChunk) chunk_columns_.push_back(i + 1);
  }
  if (chunk_columns_.back() != n_[0]) chunk_columns_.push_back(n_[0]);

  // Inside each column, a counting sort by plane cell; boxes copied in that order, the big ones
  // after them.
  n_small_ = n_small;
  const std::size_t total = static_cast<std::size_t>(n_small) + big_id.size();
  box_.resize(total);
  id_.resize(total);
  plane_.resize(static_cast<std::size_t>(n_small));
  const std::int64_t plane = n_[1] * n_[2];
  tbb::enumerable_thread_specific<std::vector<std::int64_t>> counts_tls;
  core::parallel_for_chunks(0, column_chunks(), 1, threads, [&](std::int64_t c, std::int64_t, std::int64_t) {
    std::vector<std::int64_t>& count = counts_tls.local();
    count.resize(static_cast<std::size_t>(plane) + 1);
    for (std::int64_t i = chunk_columns_[c]; i < chunk_columns_[c + 1]; ++i) {
      const std::int64_t b0 = col_begin_[i], b1 = col_begin_[i + 1];
      if (b0 == b1) continue;
      std::fill(count.begin(), count.end(), 0);
      for (std::int64_t s = b0; s < b1; ++s) {
        const auto cell = cell_of(boxes[by_column[s]].lo);
        plane_[s] = static_cast<std::int32_t>(cell[1] * n_[2] + cell[2]);  // scratch: cell of by_column[s]
        ++count[plane_[s] + 1];
      }
      for (std::int64_t p = 0; p < plane; ++p) count[p + 1] += count[p];
      // Stable placement: positions b0 + count[p]++, in box order. plane_ of the column is read
      // before it is overwritten, so the cells go to a small buffer first.
      thread_local std::vector<std::int32_t> cells;
      cells.assign(plane_.begin() + b0, plane_.begin() + b1);
      for (std::int64_t s = b0; s < b1; ++s) {
        const std::int32_t p = cells[s - b0];
        const std::int64_t at = b0 + count[p]++;
        const std::int32_t b = by_column[s];
        box_[at] = boxes[b];
        id_[at] = b;
        plane_[at] = p;
      }
    }
  });
  for (std::size_t g = 0; g < big_id.size(); ++g) {
    box_[n_small + g] = boxes[big_id[g]];
    id_[n_small + g] = big_id[g];
  }
  usable_ = true;
}

void BoxGrid::build_offsets(std::int64_t i, std::vector<std::int64_t>& off) const {
  const std::int64_t plane = n_[1] * n_[2];
  off.resize(static_cast<std::size_t>(plane) + 1);
  std::int64_t s = col_begin_[i];
  const std::int64_t e = col_begin_[i + 1];
  if (s == e) {
    std::fill(off.begin(), off.end(), s);
    return;
  }
  for (std::int64_t p = 0; p <= plane; ++p) {
    while (s < e && plane_[s] < p) ++s;
    off[p] = s;
  }
}

void BoxGrid::visit_big_pairs(const std::function<void(std::int64_t, std::int64_t)>& pair) const {
  if (big_boxes() < 2) return;
  std::vector<CgalBox> boxes;
  boxes.reserve(static_cast<std::size_t>(big_boxes()));
  for (std::int64_t g = n_small_; g < positions(); ++g) boxes.push_back({&box_[g], static_cast<std::int32_t>(g)});
  CGAL::box_self_intersection_d(
      boxes.begin(), boxes.end(),
      [&](const CgalBox& a, const CgalBox& b) {
        if (a.index != b.index) pair(a.index, b.index);
      },
      CGAL::Box_intersection_d::Box_traits_d<CgalBox>(), 2000, CGAL::Box_intersection_d::CLOSED);
}

}  // namespace labelmesh::meshing::detail
