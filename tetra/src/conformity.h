// Whether a tet mesh conforms to a labelled surface: every surface triangle is a face of the
// tets, with the tets of labels[0] behind it and of labels[1] in front (no tet in front when
// labels[1] is background), and every tet is positively oriented. The tetrahedralization checks
// TetGen's output with it, and the sliver pass its input and its result.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "labelmesh/core/types.h"

namespace labelmesh::tetra::internal {

// "" when `mesh` conforms to `surface`, else what is wrong (the first offending triangle or tet).
// Surface points are found among the tet points by exact position. `ids`, when given, receives
// the surface triangles as tet point ids.
std::string check_conformity(const SurfaceMesh& surface, const TetMesh& mesh,
                             std::vector<std::array<std::int32_t, 3>>* ids = nullptr);

}  // namespace labelmesh::tetra::internal
