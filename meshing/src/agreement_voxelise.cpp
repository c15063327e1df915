// Voxelisation of a final mesh back onto the input grid, for the agreement measures.
//
// Tets (scan of each tet's bounding box): each tet's vertices are mapped to continuous index
// coordinates only to find the voxel centres in its bounding box (enlarged by 1e-6 voxel against
// round-off); each candidate centre, in physical millimetres from LabelVolume::index_to_physical,
// is tested against the four face planes with an exact orientation predicate (doubles with
// Shewchuk's static error bound, CGAL's exact predicate when that is not conclusive). A centre
// exactly on a face plane is decided by the simulation-of-simplicity rule: it counts as moved by
// (d, d^2, d^3), d -> 0+, so it is inside when the face's inward normal is lexicographically
// positive (first non-zero of its x, y, z components, each an exact 2D orientation). Both tets of
// a shared face use the same plane, so a centre on it goes to exactly one of them; centres on
// edges and vertices likewise. Claims go through an atomic minimum of the tet index, so the
// result does not depend on the thread count even where tets overlap (non-conforming meshes).
//
// Surfaces (ray parity): for every line of voxel centres along the image's first axis (index i,
// at integer j, k), every triangle's vertices are mapped to continuous index coordinates; the
// line crosses the triangle when (j, k) is inside its projection, decided with exact 2D
// orientations on the mapped coordinates and a symbolic perturbation of (j, k) by (d^2, d)
// for ties, so a line through a shared edge or vertex crosses exactly one triangle of a closed
// surface. Each crossing is recorded for both labels of the triangle (0 excluded); per line and
// label the sorted crossings t1 <= t2 <= ... bound the inside: centre i is inside when an odd
// number of crossings have t <= i. (t itself is interpolated in floating point, exactly for
// triangles normal to the lines.)
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <vector>

#include "labelmesh/core/parallel.h"
#include "labelmesh/meshing/agreement.h"

namespace labelmesh::meshing {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P3 = K::Point_3;
using P2 = K::Point_2;

// Physical -> continuous index coordinates: inverse of origin + direction * diag(spacing) * idx.
struct IndexMap {
  std::array<double, 9> inv{};
  Vec3 origin{};
  explicit IndexMap(const LabelVolume& v) {
    const auto& d = v.direction;
    std::array<double, 9> m{};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m[r * 3 + c] = d[r * 3 + c] * v.spacing[c];
    const double det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
                       m[2] * (m[3] * m[7] - m[4] * m[6]);
    inv = {(m[4] * m[8] - m[5] * m[7]) / det, (m[2] * m[7] - m[1] * m[8]) / det, (m[1] * m[5] - m[2] * m[4]) / det,
           (m[5] * m[6] - m[3] * m[8]) / det, (m[0] * m[8] - m[2] * m[6]) / det, (m[2] * m[3] - m[0] * m[5]) / det,
           (m[3] * m[7] - m[4] * m[6]) / det, (m[1] * m[6] - m[0] * m[7]) / det, (m[0] * m[4] - m[1] * m[3]) / det};
    origin = v.origin;
  }
  Vec3 operator()(const Vec3& p) const {
    const double x = p[0] - origin[0], y = p[1] - origin[1], z = p[2] - origin[2];
    return {inv[0] * x + inv[1] * y + inv[2] * z, inv[3] * x + inv[4] * y + inv[5] * z,
            inv[6] * x + inv[7] * y + inv[8] * z};
  }
};

int sign_of(CGAL::Orientation o) { return o == CGAL::POSITIVE ? 1 : (o == CGAL::NEGATIVE ? -1 : 0); }

constexpr std::int32_t kNone = std::numeric_limits<std::int32_t>::max();

// Sign of det[b - a, c - a, d - a] (CGAL::orientation's convention): in doubles when the result
// is certain by Shewchuk's bound for this expression (errboundA, "Adaptive Precision
// Floating-Point Arithmetic and Fast Robust Geometric Predicates", 1997), else CGAL's exact
// filtered predicate.
int orient3d(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2];
  const double vx = c[0] - a[0], vy = c[1] - a[1], vz = c[2] - a[2];
  const double wx = d[0] - a[0], wy = d[1] - a[1], wz = d[2] - a[2];
  const double m1 = vy * wz, m2 = vz * wy, m3 = vz * wx, m4 = vx * wz, m5 = vx * wy, m6 = vy * wx;
  const double det = ux * (m1 - m2) + uy * (m3 - m4) + uz * (m5 - m6);
  const double permanent = std::abs(ux) * (std::abs(m1) + std::abs(m2)) + std::abs(uy) * (std::abs(m3) + std::abs(m4)) +
                           std::abs(uz) * (std::abs(m5) + std::abs(m6));
  const double bound = 7.7715611723761027e-16 * permanent;
  if (det > bound) return 1;
  if (det < -bound) return -1;
  return sign_of(CGAL::orientation(P3(a[0], a[1], a[2]), P3(b[0], b[1], b[2]), P3(c[0], c[1], c[2]), P3(d[0], d[1], d[2])));
}

// orient3d(a, b, c, p) for one face (a, b, c) and many points p: the face's 2x2 minors and their
// absolute values are computed once. The sign of w . ((b - a) x (c - a)), w = p - a, is the
// same determinant expanded along w instead of b - a: the same form (a difference times a minor
// of two differences, three terms), so the same error bound holds; CGAL's exact predicate
// decides where it is not conclusive.
struct FacePlane {
  const Vec3 *a, *b, *c;
  double n[3], nabs[3];
  void set(const Vec3* pa, const Vec3* pb, const Vec3* pc) {
    a = pa;
    b = pb;
    c = pc;
    const double ux = (*b)[0] - (*a)[0], uy = (*b)[1] - (*a)[1], uz = (*b)[2] - (*a)[2];
    const double vx = (*c)[0] - (*a)[0], vy = (*c)[1] - (*a)[1], vz = (*c)[2] - (*a)[2];
    n[0] = uy * vz - uz * vy;
    n[1] = uz * vx - ux * vz;
    n[2] = ux * vy - uy * vx;
    nabs[0] = std::abs(uy * vz) + std::abs(uz * vy);
    nabs[1] = std::abs(uz * vx) + std::abs(ux * vz);
    nabs[2] = std::abs(ux * vy) + std::abs(uy * vx);
  }
  int orient(const Vec3& p) const {
    const double wx = p[0] - (*a)[0], wy = p[1] - (*a)[1], wz = p[2] - (*a)[2];
    const double det = wx * n[0] + wy * n[1] + wz * n[2];
    const double permanent = std::abs(wx) * nabs[0] + std::abs(wy) * nabs[1] + std::abs(wz) * nabs[2];
    const double bound = 7.7715611723761027e-16 * permanent;
    if (det > bound) return 1;
    if (det < -bound) return -1;
    return sign_of(CGAL::orientation(P3((*a)[0], (*a)[1], (*a)[2]), P3((*b)[0], (*b)[1], (*b)[2]),
                                     P3((*c)[0], (*c)[1], (*c)[2]), P3(p[0], p[1], p[2])));
  }
};

// Where a centre exactly on the plane of (a, b, c) goes: +1 to the positive side when the
// plane's normal (b - a) x (c - a) is lexicographically positive. Its x, y, z signs are exact 2D
// orientations in the (y, z), (z, x) and (x, y) planes.
int tie_side(const Vec3& a, const Vec3& b, const Vec3& c) {
  int s = sign_of(CGAL::orientation(P2(a[1], a[2]), P2(b[1], b[2]), P2(c[1], c[2])));
  if (s == 0) s = sign_of(CGAL::orientation(P2(a[2], a[0]), P2(b[2], b[0]), P2(c[2], c[0])));
  if (s == 0) s = sign_of(CGAL::orientation(P2(a[0], a[1]), P2(b[0], b[1]), P2(c[0], c[1])));
  return s;
}

}  // namespace

std::vector<Label> voxelise_tets(const LabelVolume& grid, const TetMesh& tets, int threads,
                                 std::int64_t* overlaps, std::int64_t* degenerate) {
  const std::size_t n = grid.voxel_count();
  // Claims (tet indices) are made in the output array itself, then turned into labels.
  static_assert(sizeof(Label) == sizeof(std::int32_t));
  std::vector<Label> claim(n, kNone);
  const IndexMap to_index(grid);
  const auto nt = static_cast<std::int64_t>(tets.tets.size());
  constexpr std::int64_t kChunk = 4096;
  const std::int64_t chunks = (nt + kChunk - 1) / kChunk;
  std::vector<std::int64_t> chunk_overlaps(static_cast<std::size_t>(chunks), 0);
  std::vector<std::int64_t> chunk_degenerate(static_cast<std::size_t>(chunks), 0);
  core::parallel_for_chunks(0, nt, kChunk, threads, [&](std::int64_t b, std::int64_t e, std::int64_t c) {
    std::int64_t extra = 0, flat = 0;
    for (std::int64_t t = b; t < e; ++t) {
      if (tets.labels[static_cast<std::size_t>(t)] == 0) continue;
      const Tet& tet = tets.tets[static_cast<std::size_t>(t)];
      const Vec3* v[4];
      for (int i = 0; i < 4; ++i) v[i] = &tets.points[static_cast<std::size_t>(tet[i])];
      const int orientation = orient3d(*v[0], *v[1], *v[2], *v[3]);
      if (orientation == 0) {
        ++flat;
        continue;
      }
      // Face f: the three other vertices, ordered so that the opposite vertex is on the
      // positive side (the table is for positive tets; a negative one swaps two of them).
      static constexpr int kFaces[4][3] = {{1, 3, 2}, {0, 2, 3}, {0, 3, 1}, {0, 1, 2}};
      std::array<FacePlane, 4> face;
      for (int f = 0; f < 4; ++f) {
        const Vec3* q[3] = {v[kFaces[f][0]], v[kFaces[f][1]], v[kFaces[f][2]]};
        if (orientation < 0) std::swap(q[1], q[2]);
        face[f].set(q[0], q[1], q[2]);
      }
      Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
      for (int i = 0; i < 4; ++i) {
        const Vec3 q = to_index(tets.points[static_cast<std::size_t>(tet[i])]);
        for (int a = 0; a < 3; ++a) {
          lo[a] = std::min(lo[a], q[a]);
          hi[a] = std::max(hi[a], q[a]);
        }
      }
      std::int64_t i0[3], i1[3];
      bool empty = false;
      for (int a = 0; a < 3; ++a) {
        i0[a] = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil(lo[a] - 1e-6)));
        i1[a] = std::min<std::int64_t>(grid.dims[a] - 1, static_cast<std::int64_t>(std::floor(hi[a] + 1e-6)));
        if (i0[a] > i1[a]) empty = true;
      }
      if (empty) continue;
      for (std::int64_t k = i0[2]; k <= i1[2]; ++k)
        for (std::int64_t j = i0[1]; j <= i1[1]; ++j)
          for (std::int64_t i = i0[0]; i <= i1[0]; ++i) {
            const Vec3 c = grid.index_to_physical(static_cast<double>(i), static_cast<double>(j), static_cast<double>(k));
            bool inside = true;
            for (int f = 0; f < 4 && inside; ++f) {
              const int s = face[f].orient(c);
              inside = s > 0 || (s == 0 && tie_side(*face[f].a, *face[f].b, *face[f].c) > 0);
            }
            if (!inside) continue;
            std::atomic_ref<std::int32_t> slot(claim[grid.index(i, j, k)]);
            std::int32_t old = slot.load(std::memory_order_relaxed);
            if (old != kNone) ++extra;
            const auto me = static_cast<std::int32_t>(t);
            while (me < old && !slot.compare_exchange_weak(old, me, std::memory_order_relaxed)) {
            }
          }
    }
    chunk_overlaps[static_cast<std::size_t>(c)] = extra;
    chunk_degenerate[static_cast<std::size_t>(c)] = flat;
  });
  for (Label& c : claim) c = c == kNone ? 0 : tets.labels[static_cast<std::size_t>(c)];
  if (overlaps) {
    *overlaps = 0;
    for (auto x : chunk_overlaps) *overlaps += x;
  }
  if (degenerate) {
    *degenerate = 0;
    for (auto x : chunk_degenerate) *degenerate += x;
  }
  return claim;
}

namespace {

struct Crossing {
  std::int64_t line;
  Label label;
  double t;
};

// Side of (j, k) perturbed by (d^2, d) relative to the directed edge u -> v, when exactly on
// its line: sign of cross(v - u, (d^2, d)) = (v - u)_j d - (v - u)_k d^2.
int edge_tie(const P2& u, const P2& v) {
  if (v.x() != u.x()) return v.x() > u.x() ? 1 : -1;
  return v.y() > u.y() ? -1 : (v.y() < u.y() ? 1 : 0);
}

}  // namespace

std::vector<Label> voxelise_surface(const LabelVolume& grid, const SurfaceMesh& surface, int threads,
                                    std::int64_t* overlaps, std::int64_t* odd_lines) {
  const std::size_t n = grid.voxel_count();
  std::vector<Label> out(n, 0);
  const std::int64_t lines = grid.dims[1] * grid.dims[2];
  const IndexMap to_index(grid);
  std::vector<Vec3> q(surface.points.size());
  for (std::size_t i = 0; i < q.size(); ++i) q[i] = to_index(surface.points[i]);
  const auto nt = static_cast<std::int64_t>(surface.triangles.size());
  constexpr std::int64_t kChunk = 4096;
  const std::int64_t chunks = (nt + kChunk - 1) / kChunk;
  std::vector<std::vector<Crossing>> found(static_cast<std::size_t>(chunks));
  core::parallel_for_chunks(0, nt, kChunk, threads, [&](std::int64_t b, std::int64_t e, std::int64_t c) {
    std::vector<Crossing>& mine = found[static_cast<std::size_t>(c)];
    for (std::int64_t t = b; t < e; ++t) {
      const auto& tri = surface.triangles[static_cast<std::size_t>(t)];
      const LabelPair lp = surface.labels[static_cast<std::size_t>(t)];
      if (lp[0] == 0 && lp[1] == 0) continue;
      const Vec3 &a = q[tri[0]], &bq = q[tri[1]], &cq = q[tri[2]];
      const std::array<P2, 3> v{P2(a[1], a[2]), P2(bq[1], bq[2]), P2(cq[1], cq[2])};
      const int s0 = sign_of(CGAL::orientation(v[0], v[1], v[2]));
      if (s0 == 0) continue;  // parallel to the lines
      const double jlo = std::min({a[1], bq[1], cq[1]}), jhi = std::max({a[1], bq[1], cq[1]});
      const double klo = std::min({a[2], bq[2], cq[2]}), khi = std::max({a[2], bq[2], cq[2]});
      const auto j0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil(jlo)));
      const auto j1 = std::min<std::int64_t>(grid.dims[1] - 1, static_cast<std::int64_t>(std::floor(jhi)));
      const auto k0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil(klo)));
      const auto k1 = std::min<std::int64_t>(grid.dims[2] - 1, static_cast<std::int64_t>(std::floor(khi)));
      std::array<int, 3> tie{};
      for (int ed = 0; ed < 3; ++ed) tie[ed] = edge_tie(v[ed], v[(ed + 1) % 3]);
      const double area = (v[1].x() - v[0].x()) * (v[2].y() - v[0].y()) - (v[1].y() - v[0].y()) * (v[2].x() - v[0].x());
      for (std::int64_t k = k0; k <= k1; ++k)
        for (std::int64_t j = j0; j <= j1; ++j) {
          const P2 p(static_cast<double>(j), static_cast<double>(k));
          bool inside = true;
          for (int ed = 0; ed < 3 && inside; ++ed) {
            int s = sign_of(CGAL::orientation(v[ed], v[(ed + 1) % 3], p));
            if (s == 0) s = tie[ed];
            inside = s == s0;
          }
          if (!inside) continue;
          // Barycentric weights of (j, k) in the projected triangle give the crossing's i.
          auto w = [&](const P2& u, const P2& x) {
            return ((x.x() - u.x()) * (p.y() - u.y()) - (x.y() - u.y()) * (p.x() - u.x())) / area;
          };
          // Relative to a, so that a triangle normal to the lines gives its i exactly.
          const double wb = w(v[2], v[0]), wc = w(v[0], v[1]);
          const double ti = a[0] + wb * (bq[0] - a[0]) + wc * (cq[0] - a[0]);
          const std::int64_t line = j + grid.dims[1] * k;
          for (Label l : lp) {
            if (l != 0) mine.push_back({line, l, ti});
          }
        }
    }
  });
  // Group the crossings by line (counting sort), then fill each line.
  std::vector<std::int64_t> begin(static_cast<std::size_t>(lines + 1), 0);
  for (const auto& f : found)
    for (const Crossing& x : f) ++begin[static_cast<std::size_t>(x.line + 1)];
  for (std::int64_t l = 0; l < lines; ++l) begin[l + 1] += begin[l];
  std::vector<Crossing> by_line(static_cast<std::size_t>(begin[lines]));
  {
    std::vector<std::int64_t> fill(begin.begin(), begin.end() - 1);
    for (auto& f : found) {
      for (const Crossing& x : f) by_line[static_cast<std::size_t>(fill[x.line]++)] = x;
      std::vector<Crossing>().swap(f);
    }
  }
  constexpr std::int64_t kLineChunk = 1024;
  const std::int64_t lchunks = (lines + kLineChunk - 1) / kLineChunk;
  std::vector<std::int64_t> chunk_overlaps(static_cast<std::size_t>(lchunks), 0), chunk_odd(static_cast<std::size_t>(lchunks), 0);
  core::parallel_for_chunks(0, lines, kLineChunk, threads, [&](std::int64_t b, std::int64_t e, std::int64_t c) {
    std::int64_t extra = 0, odd = 0;
    for (std::int64_t line = b; line < e; ++line) {
      auto first = by_line.begin() + begin[line], last = by_line.begin() + begin[line + 1];
      if (first == last) continue;
      std::sort(first, last, [](const Crossing& x, const Crossing& y) {
        return x.label != y.label ? x.label < y.label : x.t < y.t;
      });
      const std::int64_t j = line % grid.dims[1], k = line / grid.dims[1];
      const std::size_t row = grid.index(0, j, k);
      for (auto it = first; it != last;) {
        auto end = it;
        while (end != last && end->label == it->label) ++end;
        if ((end - it) % 2 != 0) ++odd;
        for (auto x = it; x + 1 < end; x += 2) {
          // Inside: t1 <= i < t2.
          const auto i0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil(x->t)));
          const auto i1 = std::min<std::int64_t>(grid.dims[0], static_cast<std::int64_t>(std::ceil((x + 1)->t)));
          for (std::int64_t i = i0; i < i1; ++i) {
            Label& slot = out[row + static_cast<std::size_t>(i)];
            if (slot != 0) {
              ++extra;  // labels ascend: the smallest keeps the voxel
            } else {
              slot = x->label;
            }
          }
        }
        it = end;
      }
    }
    chunk_overlaps[static_cast<std::size_t>(c)] = extra;
    chunk_odd[static_cast<std::size_t>(c)] = odd;
  });
  if (overlaps) {
    *overlaps = 0;
    for (auto x : chunk_overlaps) *overlaps += x;
  }
  if (odd_lines) {
    *odd_lines = 0;
    for (auto x : chunk_odd) *odd_lines += x;
  }
  return out;
}

}  // namespace labelmesh::meshing
