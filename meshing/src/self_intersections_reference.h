// Internal to meshing: the self-intersection check with CGAL's box_intersection_d as the broad
// phase and every box pair given to the exact test (no star certificate). It is what
// find_self_intersections falls back to when no grid fits, and the tests' reference.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "labelmesh/core/types.h"

namespace labelmesh::meshing::detail {

std::vector<std::array<std::int32_t, 2>> self_intersections_by_box_intersection(const SurfaceMesh& mesh,
                                                                                int threads);

}  // namespace labelmesh::meshing::detail
