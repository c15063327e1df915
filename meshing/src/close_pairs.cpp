// Close, unconnected vertex pairs by a hash grid (see close_pairs.h).
#include "close_pairs.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "labelmesh/core/parallel.h"

namespace labelmesh::meshing::detail {
namespace {

std::uint64_t cell_key(std::int64_t x, std::int64_t y, std::int64_t z) {
  const auto u = [](std::int64_t v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1FFFFF; };
  return (u(x) << 42) | (u(y) << 21) | u(z);
}

}  // namespace

std::vector<std::pair<std::int32_t, std::int32_t>> close_vertex_pairs(
    const SurfaceMesh& mesh, const LiveStars& stars, double distance,
    const std::vector<std::int32_t>& candidates) {
  std::vector<std::pair<std::int32_t, std::int32_t>> pairs;
  if (!(distance > 0)) return pairs;
  std::unordered_map<std::uint64_t, std::vector<std::int32_t>> grid;
  auto cell = [&](const Vec3& p, int d) { return static_cast<std::int64_t>(std::floor(p[d] / distance)); };
  for (std::int32_t v : candidates)
    grid[cell_key(cell(mesh.points[v], 0), cell(mesh.points[v], 1), cell(mesh.points[v], 2))].push_back(v);
  const double d2max = distance * distance;
  std::vector<std::int32_t> star;
  for (std::int32_t v : candidates) {
    const Vec3& p = mesh.points[v];
    const std::int64_t cx = cell(p, 0), cy = cell(p, 1), cz = cell(p, 2);
    bool star_known = false;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find(cell_key(cx + dx, cy + dy, cz + dz));
          if (it == grid.end()) continue;
          for (std::int32_t w : it->second) {
            if (w <= v) continue;
            const Vec3& q = mesh.points[w];
            const double d2 = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                              (p[2] - q[2]) * (p[2] - q[2]);
            if (d2 > d2max) continue;
            if (!star_known) {
              stars.gather(mesh.triangles, v, star);
              star_known = true;
            }
            const bool adjacent = std::any_of(star.begin(), star.end(),
                                              [&](std::int32_t t) { return has_vertex(mesh.triangles[t], w); });
            if (!adjacent) pairs.emplace_back(v, w);
          }
        }
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

std::vector<std::pair<std::int32_t, std::int32_t>> short_edges(const SurfaceMesh& mesh, double length) {
  using Edge = std::pair<std::int32_t, std::int32_t>;
  if (!(length > 0)) return {};  // no length is below 0 (or NaN)
  // The test is hypot(d) < length, as before; the squared length decides it first wherever it
  // is 1e-9 relative away from the bound (both are within a few ulps of the true length), and
  // hypot (three-argument, slow) only near it. Triangles in fixed chunks on the arena's threads;
  // the sort makes the result independent of them.
  const double below = length * (1 - 1e-9), above = length * (1 + 1e-9);
  const double below2 = below * below, above2 = above * above;
  const auto nt = static_cast<std::int64_t>(mesh.triangles.size());
  constexpr std::int64_t kChunk = 1 << 18;
  std::vector<std::vector<Edge>> found(static_cast<std::size_t>((nt + kChunk - 1) / kChunk));
  core::parallel_for_chunks(0, nt, kChunk, 0, [&](std::int64_t b, std::int64_t e, std::int64_t ci) {
    std::vector<Edge>& mine = found[static_cast<std::size_t>(ci)];
    for (std::int64_t t = b; t < e; ++t)
      for (int c = 0; c < 3; ++c) {
        const Triangle& tr = mesh.triangles[static_cast<std::size_t>(t)];
        const std::int32_t x = tr[c], y = tr[(c + 1) % 3];
        const Vec3 &p = mesh.points[x], &q = mesh.points[y];
        const double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
        const double d2 = dx * dx + dy * dy + dz * dz;
        const bool short_edge = d2 < below2 ? true : d2 > above2 ? false : std::hypot(dx, dy, dz) < length;
        if (short_edge) mine.emplace_back(std::min(x, y), std::max(x, y));
      }
  });
  std::vector<Edge> edges = core::join_chunks(found);
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

}  // namespace labelmesh::meshing::detail
