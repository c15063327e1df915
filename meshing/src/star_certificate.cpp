// Vertices whose star cannot self-intersect (see star_certificate.h).
#include "star_certificate.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/parallel.h"

namespace labelmesh::meshing::detail {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point2 = Kernel::Point_2;

constexpr int kMaxStar = 64;  // larger stars are left to the exact pair tests

// Does the star of v, triangles refs[0..m), qualify?
bool qualifies(const SurfaceMesh& mesh, std::int32_t v, const std::int32_t* refs, int m) {
  if (m < 3 || m > kMaxStar) return false;
  std::array<std::array<std::int32_t, 2>, kMaxStar> spoke;  // the other two corners, in order
  for (int i = 0; i < m; ++i) {
    const Triangle& t = mesh.triangles[refs[i]];
    const int c = t[0] == v ? 0 : (t[1] == v ? 1 : 2);
    spoke[i] = {t[(c + 1) % 3], t[(c + 2) % 3]};
  }
  // Every spoke end in exactly two triangles of the star.
  for (int i = 0; i < m; ++i) {
    for (const std::int32_t w : spoke[i]) {
      int seen = 0;
      for (int l = 0; l < m; ++l) seen += (spoke[l][0] == w) + (spoke[l][1] == w);
      if (seen != 2) return false;
    }
  }
  // The fan as one cycle w_0, w_1, ..., w_{m-1}: triangle i of the cycle is (v, w_i, w_{i+1}).
  std::array<std::int32_t, kMaxStar + 1> ring;
  std::uint64_t used = 1;
  ring[0] = spoke[0][0];
  ring[1] = spoke[0][1];
  for (int step = 1; step < m; ++step) {
    const std::int32_t at = ring[step];
    int found = -1;
    for (int l = 0; l < m && found < 0; ++l) {
      if (!(used >> l & 1) && (spoke[l][0] == at || spoke[l][1] == at)) found = l;
    }
    if (found < 0) return false;
    used |= std::uint64_t{1} << found;
    ring[step + 1] = spoke[found][0] == at ? spoke[found][1] : spoke[found][0];
  }
  if (ring[m] != ring[0]) return false;  // more than one cycle

  // The axis to project along: the largest component of the fan's area vector.
  const Vec3& pv = mesh.points[v];
  double n[3] = {0, 0, 0};
  for (int i = 0; i < m; ++i) {
    const Vec3& a = mesh.points[ring[i]];
    const Vec3& b = mesh.points[ring[i + 1]];
    const double ax = a[0] - pv[0], ay = a[1] - pv[1], az = a[2] - pv[2];
    const double bx = b[0] - pv[0], by = b[1] - pv[1], bz = b[2] - pv[2];
    n[0] += ay * bz - az * by;
    n[1] += az * bx - ax * bz;
    n[2] += ax * by - ay * bx;
  }
  int axis = 0;
  for (int d = 1; d < 3; ++d)
    if (std::abs(n[d]) > std::abs(n[axis])) axis = d;
  const int x = (axis + 1) % 3, y = (axis + 2) % 3;
  const auto flat = [&](std::int32_t p) { return Point2(mesh.points[p][x], mesh.points[p][y]); };
  const Point2 c = flat(v);
  std::array<Point2, kMaxStar + 1> w;
  for (int i = 0; i <= m; ++i) w[i] = flat(ring[i]);
  const CGAL::Orientation s = CGAL::orientation(c, w[0], w[1]);
  if (s == CGAL::COLLINEAR) return false;
  // Direction w_0 lies in the half-open angle [w_0, w_1) of the first triangle and not in
  // [w_{m-1}, w_0) of the last; the other triangles are tested. (The two known cases are not
  // evaluated: an exactly zero orientation defeats the static filter.)
  int winding = 1;
  for (int i = 1; i < m; ++i) {
    if (CGAL::orientation(c, w[i], w[i + 1]) != s) return false;
    if (i + 1 < m && CGAL::orientation(c, w[i], w[0]) != -s && CGAL::orientation(c, w[0], w[i + 1]) == s) {
      ++winding;
    }
  }
  return winding == 1;
}

}  // namespace

namespace {

// The stars of the marked points only, as (point, triangle) pairs gathered in one pass and sorted
// (a triangle listed once per corner, as core::vertex_triangles does): no table of the size of
// the points for a local re-check of a few triangles.
// The triangles are scanned in fixed chunks on the arena's threads (the sort orders the pairs
// totally, so the chunks' order does not matter).
void separated_few(const SurfaceMesh& mesh, const std::vector<std::uint8_t>& only, int threads,
                   std::vector<std::uint8_t>& out) {
  using Ref = std::pair<std::int32_t, std::int32_t>;  // (point, triangle), point marked
  const auto nt = static_cast<std::int64_t>(mesh.triangles.size());
  constexpr std::int64_t kChunk = 1 << 18;
  std::vector<std::vector<Ref>> found(static_cast<std::size_t>((nt + kChunk - 1) / kChunk));
  core::parallel_for_chunks(0, nt, kChunk, threads, [&](std::int64_t b, std::int64_t e, std::int64_t c) {
    std::vector<Ref>& mine = found[static_cast<std::size_t>(c)];
    for (std::int64_t t = b; t < e; ++t)
      for (std::int32_t a : mesh.triangles[static_cast<std::size_t>(t)])
        if (only[a]) mine.push_back({a, static_cast<std::int32_t>(t)});
  });
  std::vector<Ref> star = core::join_chunks(found);
  std::sort(star.begin(), star.end());
  std::vector<std::int32_t> refs;
  for (std::size_t i = 0; i < star.size();) {
    std::size_t j = i;
    refs.clear();
    for (; j < star.size() && star[j].first == star[i].first; ++j) refs.push_back(star[j].second);
    const std::int32_t v = star[i].first;
    out[v] = qualifies(mesh, v, refs.data(), static_cast<int>(refs.size())) ? 1 : 0;
    i = j;
  }
}

}  // namespace

std::vector<std::uint8_t> separated_stars(const SurfaceMesh& mesh, int threads,
                                          const std::vector<std::uint8_t>* only) {
  const auto np = static_cast<std::int64_t>(mesh.points.size());
  std::vector<std::uint8_t> out(static_cast<std::size_t>(np), 0);
  // A mesh with an id out of range (validation reads other tools' meshes) gets no certificates:
  // every pair then takes the exact test. A triangle with a repeated corner needs no such care:
  // one of its points projects onto the centre or repeats in the ring, and the orientation test
  // of that triangle fails.
  {
    const auto nt = static_cast<std::int64_t>(mesh.triangles.size());
    constexpr std::int64_t kChunk = 1 << 18;
    std::vector<std::uint8_t> bad(static_cast<std::size_t>((nt + kChunk - 1) / kChunk), 0);
    core::parallel_for_chunks(0, nt, kChunk, threads, [&](std::int64_t b, std::int64_t e, std::int64_t c) {
      for (std::int64_t t = b; t < e; ++t)
        for (std::int32_t a : mesh.triangles[static_cast<std::size_t>(t)])
          if (a < 0 || a >= np) bad[static_cast<std::size_t>(c)] = 1;
    });
    for (std::uint8_t x : bad)
      if (x) return out;
  }
  if (only) {
    std::int64_t marked = 0;
    for (std::uint8_t m : *only) marked += m;
    if (marked * 16 < np) {
      separated_few(mesh, *only, threads, out);
      return out;
    }
  }
  const core::Csr stars = core::vertex_triangles(mesh);
  core::parallel_for_chunks(0, np, 1 << 14, threads, [&](std::int64_t v0, std::int64_t v1, std::int64_t) {
    for (std::int64_t v = v0; v < v1; ++v) {
      if (only && !(*only)[v]) continue;
      out[v] = qualifies(mesh, static_cast<std::int32_t>(v), stars.ids.data() + stars.offsets[v],
                         static_cast<int>(stars.offsets[v + 1] - stars.offsets[v]))
                   ? 1
                   : 0;
    }
  });
  return out;
}

}  // namespace labelmesh::meshing::detail
