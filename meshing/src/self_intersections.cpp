// Self-intersection test of an indexed, possibly non-manifold triangle set.
//
// Broad phase: one axis-aligned box per non-degenerate triangle (float, rounded outward so it is
// conservative), and CGAL's box_intersection_d (Zomorodian and Edelsbrunner's streamed segment
// tree) for the pairs of overlapping boxes. For threads, the boxes are cut into slabs along x at
// fixed quantiles of the boxes' lower x (the count of slabs depends only on the input size); a
// box goes into every slab it overlaps, and a pair is kept only in the slab that holds the larger
// of its two lower x coordinates, so each pair is found exactly once. The pairs are sorted at the
// end, so the result does not depend on the thread count.
//
// Narrow phase, exact: detail::triangles_intersect (triangle_intersection.h), the same case
// analysis as CGAL PMP's do_faces_intersect (self_intersections.h) but on vertex ids instead of
// halfedges, and with vertices at the same position treated as shared. The simplifier decides
// with the same predicate.
// Degenerate triangles (repeated or invalid vertex ids, collinear points) are left out of the
// test; validate_surface reports them separately.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <unordered_set>
#include <utility>

#include "labelmesh/core/parallel.h"
#include "labelmesh/meshing/validate.h"
#include "box_grid.h"
#include "self_intersections_reference.h"
#include "star_certificate.h"
#include "triangle_intersection.h"

namespace labelmesh::meshing {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Pair = std::array<std::int32_t, 2>;

// The box of one triangle, in the interface box_intersection_d expects.
struct TriBox {
  using NT = float;
  using ID = std::size_t;
  std::array<float, 3> lo;
  std::array<float, 3> hi;
  std::int32_t tri;
  static int dimension() { return 3; }
  float min_coord(int d) const { return lo[d]; }
  float max_coord(int d) const { return hi[d]; }
  std::size_t id() const { return static_cast<std::size_t>(tri); }
};

float round_down(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) > x) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}
float round_up(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) < x) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

Point to_point(const Vec3& p) { return Point(p[0], p[1], p[2]); }

bool ids_valid(const Triangle& t, std::size_t n_points) {
  for (std::int32_t v : t) {
    if (v < 0 || static_cast<std::size_t>(v) >= n_points) return false;
  }
  return true;
}

bool is_degenerate(const SurfaceMesh& mesh, const Triangle& t) {
  if (!ids_valid(t, mesh.points.size())) return true;
  if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return true;
  // A filter first: each difference is rounded with relative error 2^-53 and each cross product
  // component of those has an error under 8 * 2^-53 * |e1|max * |e2|max, so a component above
  // 1e-14 times that proves the points are not collinear. CGAL's exact test decides the rest.
  const Vec3 &p = mesh.points[t[0]], &q = mesh.points[t[1]], &r = mesh.points[t[2]];
  const double e1[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
  const double e2[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
  const double m1 = std::max({std::abs(e1[0]), std::abs(e1[1]), std::abs(e1[2])});
  const double m2 = std::max({std::abs(e2[0]), std::abs(e2[1]), std::abs(e2[2])});
  const double bound = 1e-14 * m1 * m2;
  if (std::abs(e1[1] * e2[2] - e1[2] * e2[1]) > bound || std::abs(e1[2] * e2[0] - e1[0] * e2[2]) > bound ||
      std::abs(e1[0] * e2[1] - e1[1] * e2[0]) > bound) {
    return false;
  }
  return CGAL::collinear(to_point(p), to_point(q), to_point(r));
}

TriBox make_box(const SurfaceMesh& mesh, std::int32_t id) {
  const Triangle& t = mesh.triangles[id];
  TriBox box;
  box.tri = id;
  for (int d = 0; d < 3; ++d) {
    const double a = mesh.points[t[0]][d], b = mesh.points[t[1]][d], c = mesh.points[t[2]][d];
    box.lo[d] = round_down(std::min({a, b, c}));
    box.hi[d] = round_up(std::max({a, b, c}));
  }
  return box;
}

// The narrow phase for two non-degenerate triangles (see the overview).
bool triangles_intersect(const SurfaceMesh& mesh, std::int32_t ta, std::int32_t tb) {
  const Triangle& a = mesh.triangles[ta];
  const Triangle& b = mesh.triangles[tb];
  const std::array<Vec3, 3> pa{mesh.points[a[0]], mesh.points[a[1]], mesh.points[a[2]]};
  const std::array<Vec3, 3> pb{mesh.points[b[0]], mesh.points[b[1]], mesh.points[b[2]]};
  return detail::triangles_intersect(pa, pb, detail::shared_corners(a, pa, b, pb));
}

// Boxes of the non-degenerate triangles among `ids` (all triangles when ids is null), keeping
// only those that overlap `clip` when given.
std::vector<TriBox> make_boxes(const SurfaceMesh& mesh, const std::vector<std::int32_t>* ids,
                               const TriBox* clip) {
  std::vector<TriBox> boxes;
  const std::size_t n = ids ? ids->size() : mesh.triangles.size();
  boxes.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::int32_t t = ids ? (*ids)[k] : static_cast<std::int32_t>(k);
    if (!ids_valid(mesh.triangles[t], mesh.points.size())) continue;
    TriBox box = make_box(mesh, t);
    if (clip) {  // the cheap box test first: the exact degeneracy test only for what is kept
      bool overlap = true;
      for (int d = 0; d < 3; ++d) {
        overlap = overlap && box.lo[d] <= clip->hi[d] && box.hi[d] >= clip->lo[d];
      }
      if (!overlap) continue;
    }
    if (is_degenerate(mesh, mesh.triangles[t])) continue;
    boxes.push_back(box);
  }
  return boxes;
}

// The cells of a uniform grid (hashed) that the query boxes cover: a local re-check after
// changes spread over the whole surface then tests the triangles near the changes, not all
// triangles inside their common bounding box. `usable` is false when the queries are too few or
// too large for the grid to help.
class QueryCells {
 public:
  QueryCells() = default;  // not usable
  QueryCells(const std::vector<TriBox>& queries, const TriBox& clip) {
    if (queries.size() < 16) return;
    std::vector<float> extent;
    extent.reserve(queries.size());
    for (const TriBox& b : queries)
      extent.push_back(std::max({b.hi[0] - b.lo[0], b.hi[1] - b.lo[1], b.hi[2] - b.lo[2]}));
    std::nth_element(extent.begin(), extent.begin() + extent.size() / 2, extent.end());
    cell_ = 2.0 * extent[extent.size() / 2];
    if (!(cell_ > 0)) return;
    for (int d = 0; d < 3; ++d) origin_[d] = queries.front().lo[d];
    for (const TriBox& b : queries) {
      std::int64_t lo[3], hi[3];
      for (int d = 0; d < 3; ++d) {
        lo[d] = key(b.lo[d], d);
        hi[d] = key(b.hi[d], d);
        if (lo[d] < -(1 << 19) || hi[d] > (1 << 19)) return;
      }
      if ((hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1) > kMaxCells) return;
      for (std::int64_t i = lo[0]; i <= hi[0]; ++i)
        for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
          for (std::int64_t k = lo[2]; k <= hi[2]; ++k) cells_.insert(pack(i, j, k));
    }
    // A dense byte map of coarser cells over `clip` answers most misses without hashing: cells
    // `scale` fine cells wide, at most 2^24 of them.
    std::int64_t n[3];
    for (scale_ = 1;; scale_ *= 2) {
      for (int d = 0; d < 3; ++d) n[d] = coarse(clip.hi[d], d) - coarse(clip.lo[d], d) + 1;
      if (n[0] * n[1] * n[2] <= (1 << 24)) break;
    }
    for (int d = 0; d < 3; ++d) {
      coarse_lo_[d] = coarse(clip.lo[d], d);
      coarse_n_[d] = n[d];
    }
    coarse_map_.assign(static_cast<std::size_t>(n[0] * n[1] * n[2]), 0);
    for (const TriBox& b : queries) for_coarse(b, [&](std::size_t c) { coarse_map_[c] = 1; return false; });
    usable_ = true;
  }
  bool usable() const { return usable_; }
  // Does box b (a TriBox, or any box with lo[3], hi[3]) overlap a query cell? (A target too
  // large to walk its cells counts as a hit.)
  template <class Box>
  bool hit(const Box& b) const {
    if (!for_coarse(b, [&](std::size_t c) { return coarse_map_[c] != 0; })) return false;
    std::int64_t lo[3], hi[3];
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::max<std::int64_t>(key(b.lo[d], d), -(1 << 19));
      hi[d] = std::min<std::int64_t>(key(b.hi[d], d), 1 << 19);
    }
    if ((hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1) > kMaxCells) return true;
    for (std::int64_t i = lo[0]; i <= hi[0]; ++i)
      for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
        for (std::int64_t k = lo[2]; k <= hi[2]; ++k)
          if (cells_.count(pack(i, j, k))) return true;
    return false;
  }

 private:
  static constexpr std::int64_t kMaxCells = 512;  // per box; a larger one makes the filter pointless
  std::int64_t key(double x, int d) const { return static_cast<std::int64_t>(std::floor((x - origin_[d]) / cell_)); }
  static std::uint64_t pack(std::int64_t i, std::int64_t j, std::int64_t k) {
    return (static_cast<std::uint64_t>(i + (1 << 20)) << 42) ^ (static_cast<std::uint64_t>(j + (1 << 20)) << 21) ^
           static_cast<std::uint64_t>(k + (1 << 20));
  }
  std::int64_t coarse(double x, int d) const {
    const std::int64_t k = key(x, d);
    return k >= 0 ? k / scale_ : -((-k + scale_ - 1) / scale_);  // floor division
  }
  // Calls f on the coarse cells (clamped to the map) that box b covers; true as soon as f is.
  template <class Box, class F>
  bool for_coarse(const Box& b, F&& f) const {
    std::int64_t lo[3], hi[3];
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::max<std::int64_t>(coarse(b.lo[d], d) - coarse_lo_[d], 0);
      hi[d] = std::min<std::int64_t>(coarse(b.hi[d], d) - coarse_lo_[d], coarse_n_[d] - 1);
      if (lo[d] > hi[d]) return false;
    }
    for (std::int64_t k = lo[2]; k <= hi[2]; ++k)
      for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
        for (std::int64_t i = lo[0]; i <= hi[0]; ++i)
          if (f(static_cast<std::size_t>((k * coarse_n_[1] + j) * coarse_n_[0] + i))) return true;
    return false;
  }
  bool usable_ = false;
  double cell_ = 0;
  std::int64_t scale_ = 1, coarse_lo_[3] = {0, 0, 0}, coarse_n_[3] = {1, 1, 1};
  std::vector<std::uint8_t> coarse_map_;
  double origin_[3] = {0, 0, 0};
  std::unordered_set<std::uint64_t> cells_;
};

// Boxes of the non-degenerate triangles that overlap `clip` and, when `near` is usable, a
// query cell. The cheap tests come first and nothing is stored for the triangles they drop (a
// local re-check on a 1.3 M-triangle surface built 37 MB of boxes and ran the exact degeneracy
// test on every triangle before filtering: 360 ms a call). In ascending triangle order: the
// triangles are scanned in fixed chunks on up to `threads` threads (a local re-check of the
// atlas phantom's 13.7 M raw triangles scanned them all on one), each chunk's boxes appended in
// chunk order.
std::vector<TriBox> near_boxes(const SurfaceMesh& mesh, const TriBox& clip, const QueryCells& near, int threads) {
  struct Exact {  // the triangle's box in doubles, for the filters (no rounding to floats yet)
    double lo[3], hi[3];
  };
  constexpr std::int64_t kScanChunk = 1 << 18;
  const auto n = static_cast<std::int64_t>(mesh.triangles.size());
  std::vector<std::vector<TriBox>> found(static_cast<std::size_t>((n + kScanChunk - 1) / kScanChunk));
  core::parallel_for_chunks(0, n, kScanChunk, threads, [&](std::int64_t b, std::int64_t e, std::int64_t c) {
    std::vector<TriBox>& mine = found[static_cast<std::size_t>(c)];
    for (std::int64_t k = b; k < e; ++k) {
      const auto t = static_cast<std::int32_t>(k);
      const Triangle& tr = mesh.triangles[t];
      if (!ids_valid(tr, mesh.points.size())) continue;
      Exact ex;
      bool overlap = true;
      for (int d = 0; d < 3 && overlap; ++d) {
        const double x = mesh.points[tr[0]][d], y = mesh.points[tr[1]][d], z = mesh.points[tr[2]][d];
        ex.lo[d] = std::min({x, y, z});
        ex.hi[d] = std::max({x, y, z});
        overlap = ex.lo[d] <= clip.hi[d] && ex.hi[d] >= clip.lo[d];
      }
      if (!overlap || (near.usable() && !near.hit(ex))) continue;
      if (is_degenerate(mesh, tr)) continue;
      mine.push_back(make_box(mesh, t));
    }
  });
  return core::join_chunks(found);
}

// The pairs found per chunk, in one sorted list without repeats.
std::vector<Pair> merged_pairs(const std::vector<std::vector<Pair>>& found) {
  std::vector<Pair> pairs;
  std::size_t total = 0;
  for (const auto& f : found) total += f.size();
  pairs.reserve(total);
  for (const auto& f : found) pairs.insert(pairs.end(), f.begin(), f.end());
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

// All intersecting pairs between `queries` and `targets` (self: the two are the same list and
// each unordered pair is wanted once), sorted, as {min, max}.
std::vector<Pair> intersecting_pairs(const SurfaceMesh& mesh, const std::vector<TriBox>& queries,
                                     const std::vector<TriBox>& targets, bool self, int threads) {
  if (queries.empty() || targets.empty()) return {};
  // Slab limits along x: fixed quantiles of the queries' lower x; count depends on size only.
  constexpr std::size_t kBoxesPerSlab = 1 << 16;
  const std::size_t slabs = std::clamp<std::size_t>(queries.size() / kBoxesPerSlab, 1, 64);
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> limits(slabs + 1);
  limits[0] = -inf;
  limits[slabs] = inf;
  if (slabs > 1) {
    std::vector<float> lows(queries.size());
    for (std::size_t i = 0; i < queries.size(); ++i) lows[i] = queries[i].lo[0];
    std::sort(lows.begin(), lows.end());
    for (std::size_t s = 1; s < slabs; ++s) limits[s] = lows[s * lows.size() / slabs];
  }
  std::vector<std::vector<Pair>> found(slabs);
  core::parallel_for_chunks(
      0, static_cast<std::int64_t>(slabs), 1, threads,
      [&](std::int64_t s_begin, std::int64_t s_end, std::int64_t) {
        for (std::int64_t s = s_begin; s < s_end; ++s) {
          const float x0 = limits[s], x1 = limits[s + 1];
          const auto in_slab = [&](const TriBox& b) { return b.lo[0] < x1 && b.hi[0] >= x0; };
          std::vector<TriBox> q, t;
          if (slabs == 1) {
            q = queries;
          } else {
            for (const TriBox& b : queries)
              if (in_slab(b)) q.push_back(b);
          }
          std::vector<Pair>& out = found[s];
          const auto callback = [&](const TriBox& a, const TriBox& b) {
            if (a.tri == b.tri) return;
            const float ref = std::max(a.lo[0], b.lo[0]);
            if (ref < x0 || ref >= x1) return;  // this pair belongs to another slab
            if (triangles_intersect(mesh, a.tri, b.tri)) {
              out.push_back({std::min(a.tri, b.tri), std::max(a.tri, b.tri)});
            }
          };
          if (self) {
            CGAL::box_self_intersection_d(q.begin(), q.end(), callback,
                                          CGAL::Box_intersection_d::Box_traits_d<TriBox>(), 2000,
                                          CGAL::Box_intersection_d::CLOSED);
          } else {
            if (slabs == 1) {
              t = targets;
            } else {
              for (const TriBox& b : targets)
                if (in_slab(b)) t.push_back(b);
            }
            CGAL::box_intersection_d(q.begin(), q.end(), t.begin(), t.end(), callback,
                                     CGAL::Box_intersection_d::Box_traits_d<TriBox>(), 2000,
                                     CGAL::Box_intersection_d::CLOSED,
                                     CGAL::Box_intersection_d::BIPARTITE);
          }
        }
      });
  return merged_pairs(found);
}

// Does some vertex of `a` with a separated star (star_certificate.h) also belong to `b`? Then
// the two triangles meet only there or along their shared edge.
bool share_separated_vertex(const Triangle& a, const Triangle& b, const std::vector<std::uint8_t>& separated) {
  for (const std::int32_t v : a) {
    if (separated[v] && (b[0] == v || b[1] == v || b[2] == v)) return true;
  }
  return false;
}

// The local re-check's pairs: every query against the targets (which hold the queries too), with
// the home-cell grid over the targets (box_grid.h) and the star certificate for the queries'
// corners; box_intersection_d when no grid fits, and for the big targets when they are many.
std::vector<Pair> pairs_with_queries(const SurfaceMesh& mesh, const std::vector<TriBox>& queries,
                                     const std::vector<TriBox>& targets, int threads) {
  if (queries.empty() || targets.empty()) return {};
  std::vector<detail::FloatBox> boxes(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) boxes[i] = {targets[i].lo, targets[i].hi};
  const detail::BoxGrid grid(std::move(boxes), threads);
  if (!grid.usable()) return intersecting_pairs(mesh, queries, targets, /*self=*/false, threads);
  std::vector<std::uint8_t> corner(mesh.points.size(), 0);
  for (const TriBox& q : queries)
    for (std::int32_t v : mesh.triangles[q.tri]) corner[v] = 1;
  const std::vector<std::uint8_t> separated = detail::separated_stars(mesh, threads, &corner);
  if (queries.size() * 4 >= targets.size()) {
    // Queries are a large share of the targets: every overlapping pair among the targets, kept
    // when it holds a query (cheaper than one grid query per query box).
    std::vector<std::uint8_t> is_query(mesh.triangles.size(), 0);
    for (const TriBox& q : queries) is_query[q.tri] = 1;
    std::vector<std::vector<Pair>> found(static_cast<std::size_t>(grid.chunks()));
    core::parallel_for_chunks(0, grid.chunks(), 1, threads, [&](std::int64_t c, std::int64_t, std::int64_t) {
      std::vector<Pair>& out = found[static_cast<std::size_t>(c)];
      grid.visit(c, [&](std::int64_t s, std::int64_t t) {
        const std::int32_t a = targets[grid.box_of(s)].tri, b = targets[grid.box_of(t)].tri;
        if (!is_query[a] && !is_query[b]) return;
        const Triangle& ta = mesh.triangles[a];
        const Triangle& tb = mesh.triangles[b];
        // Only query corners have certificates: test from the query's side.
        if (share_separated_vertex(is_query[a] ? ta : tb, is_query[a] ? tb : ta, separated)) return;
        if (triangles_intersect(mesh, a, b)) out.push_back({std::min(a, b), std::max(a, b)});
      });
    });
    return merged_pairs(found);
  }
  const std::int64_t big0 = grid.positions() - grid.big_boxes();
  constexpr std::int64_t kBruteForceBig = 1 << 20;  // query x big box tests done one by one
  const auto nq = static_cast<std::int64_t>(queries.size());
  const bool brute_big = nq * grid.big_boxes() <= kBruteForceBig;
  constexpr std::int64_t kChunk = 512;
  std::vector<std::vector<Pair>> found(static_cast<std::size_t>((nq + kChunk - 1) / kChunk));
  core::parallel_for_chunks(0, nq, kChunk, threads, [&](std::int64_t q0, std::int64_t q1, std::int64_t c) {
    std::vector<Pair>& out = found[static_cast<std::size_t>(c)];
    for (std::int64_t q = q0; q < q1; ++q) {
      const TriBox& qb = queries[q];
      const Triangle& qt = mesh.triangles[qb.tri];
      const detail::FloatBox box{qb.lo, qb.hi};
      auto test = [&](std::int64_t position) {
        const std::int32_t t = targets[grid.box_of(position)].tri;
        if (t == qb.tri || share_separated_vertex(qt, mesh.triangles[t], separated)) return;
        if (triangles_intersect(mesh, qb.tri, t)) out.push_back({std::min(qb.tri, t), std::max(qb.tri, t)});
      };
      grid.query_small(box, test);
      if (brute_big) {
        for (std::int64_t g = big0; g < grid.positions(); ++g)
          if (detail::boxes_overlap(box, grid.box_at(g))) test(g);
      }
    }
  });
  if (!brute_big) {
    std::vector<TriBox> big;
    for (std::int64_t g = big0; g < grid.positions(); ++g) big.push_back(targets[grid.box_of(g)]);
    found.push_back(intersecting_pairs(mesh, queries, big, /*self=*/false, threads));
  }
  return merged_pairs(found);
}

}  // namespace

namespace detail {

std::vector<std::array<std::int32_t, 2>> self_intersections_by_box_intersection(const SurfaceMesh& mesh,
                                                                                int threads) {
  const std::vector<TriBox> boxes = make_boxes(mesh, nullptr, nullptr);
  return intersecting_pairs(mesh, boxes, boxes, /*self=*/true, threads);
}

}  // namespace detail

std::vector<std::int32_t> find_degenerate_triangles(const SurfaceMesh& mesh) {
  std::vector<std::int32_t> ids;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (is_degenerate(mesh, mesh.triangles[t])) ids.push_back(static_cast<std::int32_t>(t));
  }
  return ids;
}

// The global check: the home-cell grid (box_grid.h) as broad phase, and no exact test for pairs
// that share a vertex whose star cannot self-intersect (star_certificate.h). Those pairs are
// most of the overlapping ones on a smooth surface. Falls back to box_intersection_d when no
// grid fits.
std::vector<std::array<std::int32_t, 2>> find_self_intersections(const SurfaceMesh& mesh,
                                                                 int threads) {
  // Boxes of the non-degenerate triangles, in triangle order: flags, then counts per chunk,
  // then each chunk writes at its offset.
  const auto nt = static_cast<std::int64_t>(mesh.triangles.size());
  constexpr std::int64_t kChunk = 1 << 14;
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(nt), 0);
  std::vector<std::int64_t> start(static_cast<std::size_t>((nt + kChunk - 1) / kChunk) + 1, 0);
  core::parallel_for_chunks(0, nt, kChunk, threads, [&](std::int64_t t0, std::int64_t t1, std::int64_t c) {
    std::int64_t kept = 0;
    for (std::int64_t t = t0; t < t1; ++t) {
      const Triangle& tr = mesh.triangles[t];
      keep[t] = ids_valid(tr, mesh.points.size()) && !is_degenerate(mesh, tr);
      kept += keep[t];
    }
    start[c + 1] = kept;
  });
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  std::vector<std::int32_t> tri(static_cast<std::size_t>(start.back()));
  std::vector<detail::FloatBox> boxes(tri.size());
  core::parallel_for_chunks(0, nt, kChunk, threads, [&](std::int64_t t0, std::int64_t t1, std::int64_t c) {
    std::int64_t at = start[c];
    for (std::int64_t t = t0; t < t1; ++t) {
      if (!keep[t]) continue;
      const TriBox b = make_box(mesh, static_cast<std::int32_t>(t));
      tri[at] = static_cast<std::int32_t>(t);
      boxes[at++] = {b.lo, b.hi};
    }
  });
  keep = {};
  const detail::BoxGrid grid(std::move(boxes), threads);
  if (!grid.usable()) return detail::self_intersections_by_box_intersection(mesh, threads);
  const std::vector<std::uint8_t> separated = detail::separated_stars(mesh, threads);
  // Per grid position: the triangle, its corners, and which of them have separated stars (read
  // in the grid's order, so a pair's data is near its boxes').
  struct Corners {
    Triangle v;
    std::int32_t tri;
    std::uint32_t separated;
  };
  std::vector<Corners> at(static_cast<std::size_t>(grid.positions()));
  core::parallel_for_chunks(0, grid.positions(), 1 << 14, threads, [&](std::int64_t s0, std::int64_t s1, std::int64_t) {
    for (std::int64_t s = s0; s < s1; ++s) {
      const std::int32_t t = tri[grid.box_of(s)];
      const Triangle& tr = mesh.triangles[t];
      at[s] = {tr, t, std::uint32_t(separated[tr[0]]) | std::uint32_t(separated[tr[1]]) << 1 |
                          std::uint32_t(separated[tr[2]]) << 2};
    }
  });
  std::vector<std::vector<Pair>> found(static_cast<std::size_t>(grid.chunks()));
  core::parallel_for_chunks(0, grid.chunks(), 1, threads, [&](std::int64_t c, std::int64_t, std::int64_t) {
    std::vector<Pair>& out = found[static_cast<std::size_t>(c)];
    grid.visit(c, [&](std::int64_t s, std::int64_t t) {
      const Corners& A = at[s];
      const Corners& B = at[t];
      for (int k = 0; k < 3; ++k) {
        const std::int32_t v = A.v[k];
        if ((A.separated >> k & 1) && (B.v[0] == v || B.v[1] == v || B.v[2] == v)) return;
      }
      if (triangles_intersect(mesh, A.tri, B.tri)) out.push_back({std::min(A.tri, B.tri), std::max(A.tri, B.tri)});
    });
  });
  return merged_pairs(found);
}

std::vector<std::array<std::int32_t, 2>> find_self_intersections_among(
    const SurfaceMesh& mesh, std::span<const std::int32_t> subset, int threads) {
  std::vector<std::int32_t> ids;
  ids.reserve(subset.size());
  for (std::int32_t t : subset) {
    if (t >= 0 && static_cast<std::size_t>(t) < mesh.triangles.size()) ids.push_back(t);
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  const std::vector<TriBox> queries = make_boxes(mesh, &ids, nullptr);
  if (queries.empty()) return {};
  // Only targets that overlap the bounding box of the queries can matter.
  TriBox clip = queries.front();
  for (const TriBox& b : queries) {
    for (int d = 0; d < 3; ++d) {
      clip.lo[d] = std::min(clip.lo[d], b.lo[d]);
      clip.hi[d] = std::max(clip.hi[d], b.hi[d]);
    }
  }
  // Query cells pay off for a few queries spread over the surface; for many, the clip alone.
  const bool many = queries.size() * 8 >= mesh.triangles.size();
  const std::vector<TriBox> targets = near_boxes(mesh, clip, many ? QueryCells() : QueryCells(queries, clip), threads);
  return pairs_with_queries(mesh, queries, targets, threads);
}

}  // namespace labelmesh::meshing
