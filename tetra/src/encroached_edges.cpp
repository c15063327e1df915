#include "labelmesh/tetra/encroached_edges.h"

#include <algorithm>
#include <cstring>
#include <unordered_map>
#include <unordered_set>

#include "labelmesh/tetra/tet_quality.h"
#include "point_hash.h"

namespace labelmesh::tetra {
namespace {

using detail::PointHash;

std::uint64_t edge_key(std::int32_t a, std::int32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

}  // namespace

std::vector<std::array<std::int32_t, 2>> encroached_edges_of_bad_tets(const SurfaceMesh& surface, const TetMesh& tets,
                                                                      double min_dihedral_deg, double max_dihedral_deg) {
  std::vector<std::size_t> bad;
  for (std::size_t t = 0; t < tets.tets.size(); ++t) {
    const Tet& v = tets.tets[t];
    const TetShape s = tet_shape(tets.points[v[0]], tets.points[v[1]], tets.points[v[2]], tets.points[v[3]]);
    if (s.min_dihedral_deg < min_dihedral_deg || s.max_dihedral_deg > max_dihedral_deg) bad.push_back(t);
  }
  std::vector<std::array<std::int32_t, 2>> out;
  if (bad.empty()) return out;
  std::unordered_map<Vec3, std::int32_t, PointHash> surface_point;
  surface_point.reserve(surface.points.size());
  std::unordered_set<std::uint64_t> surface_edges;
  surface_edges.reserve(3 * surface.triangles.size());
  for (const Triangle& t : surface.triangles) {
    for (int c = 0; c < 3; ++c) {
      surface_point.emplace(surface.points[t[c]], t[c]);
      surface_edges.insert(edge_key(t[c], t[(c + 1) % 3]));
    }
  }
  std::vector<std::uint64_t> keys;
  for (const std::size_t t : bad) {
    const Tet& v = tets.tets[t];
    std::int32_t sid[4];
    for (int i = 0; i < 4; ++i) {
      const auto it = surface_point.find(tets.points[v[i]]);
      sid[i] = it == surface_point.end() ? -1 : it->second;
    }
    for (int i = 0; i < 4; ++i) {
      for (int j = i + 1; j < 4; ++j) {
        if (sid[i] < 0 || sid[j] < 0 || !surface_edges.count(edge_key(sid[i], sid[j]))) continue;
        const Vec3 &a = tets.points[v[i]], &b = tets.points[v[j]];
        for (int k = 0; k < 4; ++k) {
          if (k == i || k == j) continue;
          const Vec3& c = tets.points[v[k]];
          const double dot = (a[0] - c[0]) * (b[0] - c[0]) + (a[1] - c[1]) * (b[1] - c[1]) + (a[2] - c[2]) * (b[2] - c[2]);
          if (dot < 0) {  // c inside the ball with diameter ab
            keys.push_back(edge_key(sid[i], sid[j]));
            break;
          }
        }
      }
    }
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  out.reserve(keys.size());
  for (const std::uint64_t k : keys) {
    out.push_back({static_cast<std::int32_t>(k >> 32), static_cast<std::int32_t>(k & 0xffffffffu)});
  }
  return out;
}

}  // namespace labelmesh::tetra
