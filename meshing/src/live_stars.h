// Internal to meshing: vertex -> live triangles of a surface whose triangles are edited in
// place, dropped (alive = 0) or appended while a pass runs (cap removal, vertex welding).
#pragma once

#include <algorithm>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/types.h"

namespace labelmesh::meshing::detail {

inline bool has_vertex(const Triangle& t, std::int32_t v) { return t[0] == v || t[1] == v || t[2] == v; }

// Does triangle t run a -> b in its own vertex order?
inline bool runs(const Triangle& t, std::int32_t a, std::int32_t b) {
  for (int c = 0; c < 3; ++c)
    if (t[c] == a && t[(c + 1) % 3] == b) return true;
  return false;
}

// The vertex of t that is neither a nor b (-1 if none).
inline std::int32_t third(const Triangle& t, std::int32_t a, std::int32_t b) {
  for (std::int32_t v : t)
    if (v != a && v != b) return v;
  return -1;
}

class LiveStars {
 public:
  // Built from the mesh as it is; alive flags start at 1 for every triangle.
  explicit LiveStars(const SurfaceMesh& mesh)
      : incident_(core::vertex_triangles(mesh)), alive(mesh.triangles.size(), 1) {}

  // Triangle t (new, or edited so that it now holds v) belongs to v's star from now on.
  void add(std::int32_t v, std::int32_t t) { extra_[v].push_back(t); }

  // The live triangles holding v, ascending and distinct.
  void gather(const std::vector<Triangle>& tris, std::int32_t v, std::vector<std::int32_t>& out) const {
    out.clear();
    if (static_cast<std::size_t>(v) + 1 < incident_.offsets.size())
      for (std::int64_t k = incident_.offsets[v]; k < incident_.offsets[v + 1]; ++k) {
        const std::int32_t t = incident_.ids[k];
        if (alive[t] && has_vertex(tris[t], v)) out.push_back(t);
      }
    const auto it = extra_.find(v);
    if (it != extra_.end())
      for (std::int32_t t : it->second)
        if (alive[t] && has_vertex(tris[t], v)) out.push_back(t);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }

 private:
  core::Csr incident_;  // of the mesh the pass started from
  std::unordered_map<std::int32_t, std::vector<std::int32_t>> extra_;  // added since

 public:
  std::vector<std::uint8_t> alive;  // per triangle (append one per appended triangle)
};

}  // namespace labelmesh::meshing::detail
