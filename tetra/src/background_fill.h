// Internal to tetra/: tets filling the background around a labelled surface, up to a box.
#pragma once

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::tetra::internal {

// Tetrahedralizes (TetGen -pYzQ, no refinement) everything inside an axis-aligned box around
// `surface` (margin: 10% of its bounding-box diagonal) that is not inside a labelled region:
// the outside and the background cavities. Every surface triangle is a face of the result (-Y).
// Labels of the result are 0; tets are positively oriented. The box's boundary is convex, so
// region tets + these tets form a triangulation of a convex domain.
StatusOr<TetMesh> fill_background(const SurfaceMesh& surface);

}  // namespace labelmesh::tetra::internal
