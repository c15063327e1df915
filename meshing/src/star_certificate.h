// Internal to meshing: vertices whose star no self-intersection can involve. The global
// self-intersection check skips every pair of triangles that shares such a vertex.
//
// A vertex qualifies when its star (every triangle holding it) is one closed fan, each spoke
// (v, w) in exactly two of its triangles, and the projection along one coordinate axis maps that
// fan one-to-one onto the plane: every projected triangle has the same strict orientation, and
// the fan winds once around v (the direction of the first spoke lies in exactly one triangle's
// half-open angle). Then two triangles of the star meet only in v or along their shared spoke:
// their projections, cones of disjoint angles from v, meet only there, and the projection is
// one-to-one on each triangle. All tests are CGAL's exact 2D orientations on the coordinates as
// they are (dropping one coordinate rounds nothing).
#pragma once

#include <cstdint>
#include <vector>

#include "labelmesh/core/types.h"

namespace labelmesh::meshing::detail {

// Per point: 1 when its star qualifies (see above), else 0. With `only`, just the points marked
// there are examined (the rest get 0). All 0 when a triangle has an id out of range.
// threads: 0 = the current arena's.
std::vector<std::uint8_t> separated_stars(const SurfaceMesh& mesh, int threads,
                                          const std::vector<std::uint8_t>* only = nullptr);

}  // namespace labelmesh::meshing::detail
