// Close, unconnected vertex pairs by a hash grid (see close_pairs.h).
#include "close_pairs.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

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
  std::vector<std::pair<std::int32_t, std::int32_t>> edges;
  for (const Triangle& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) {
      const std::int32_t a = t[c], b = t[(c + 1) % 3];
      const Vec3 &p = mesh.points[a], &q = mesh.points[b];
      if (std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]) < length) edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

}  // namespace labelmesh::meshing::detail
