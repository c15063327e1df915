// Hash of a point's bit pattern, for matching tet points to surface points exactly (the tets of
// tetrahedralize keep the surface's coordinates). Used by the quality report and the
// encroached-edge search.
#pragma once

#include <cstdint>
#include <cstring>

#include "labelmesh/core/types.h"

namespace labelmesh::tetra::detail {

struct PointHash {
  std::size_t operator()(const Vec3& p) const {
    std::uint64_t h = 0x9E3779B97F4A7C15ull;
    for (double x : p) {
      std::uint64_t u;
      std::memcpy(&u, &x, sizeof u);
      h = (h ^ u) * 0xBF58476D1CE4E5B9ull;
      h ^= h >> 31;
    }
    return static_cast<std::size_t>(h);
  }
};

}  // namespace labelmesh::tetra::detail
