// Internal to meshing: pairs of surface vertices closer than a distance and joined by no edge,
// found in a hash grid of that cell size; and the edges shorter than a length. Shared by junction
// welding (and its short-edge collapse) and vertex separation.
#pragma once

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "labelmesh/core/types.h"
#include "live_stars.h"

namespace labelmesh::meshing::detail {

// Pairs (a < b) of vertices with `candidate(v)` true, at most `distance` apart, with no live
// triangle holding both; ascending by (a, b).
std::vector<std::pair<std::int32_t, std::int32_t>> close_vertex_pairs(
    const SurfaceMesh& mesh, const LiveStars& stars, double distance,
    const std::vector<std::int32_t>& candidates);

// The edges (a < b) of `mesh`'s triangles shorter than `length`, each once, ascending.
std::vector<std::pair<std::int32_t, std::int32_t>> short_edges(const SurfaceMesh& mesh, double length);

}  // namespace labelmesh::meshing::detail
