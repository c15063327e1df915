// Internal to meshing: undoing vertex moves that made the surface intersect itself, shared by
// the passes that move vertices in rounds (patch relaxation, wedge opening).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "labelmesh/core/types.h"
#include "live_stars.h"

namespace labelmesh::meshing::detail {

// `moved` holds (vertex, position before the round) for the moves of one round. Checks the
// moved stars with exact predicates (find_self_intersections_among) and puts back every moved
// vertex of an intersecting triangle, until none intersects or only crossings no move made
// remain. Undone vertices get locked[v] = 1 and leave `moved`. Returns how many were undone.
std::int64_t undo_crossing_moves(SurfaceMesh& mesh, const LiveStars& stars,
                                 std::vector<std::pair<std::int32_t, Vec3>>& moved,
                                 std::vector<std::uint8_t>& locked, int threads);

}  // namespace labelmesh::meshing::detail
