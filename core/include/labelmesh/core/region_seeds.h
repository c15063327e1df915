// Region seeds of a labelled non-manifold surface: one point strictly inside every connected
// volumetric component of every label, background cavities included. Used to give TetGen its
// region attributes (regionlist) and holes (holelist).
#pragma once

#include <vector>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::core {

struct RegionSeed {
  Vec3 point{0, 0, 0};  // strictly inside the component (mm)
  Label label = 0;      // the component's label (0 for a background cavity or the outside)
  bool outer = false;   // true for the unbounded outside component (label 0); exactly one
  double volume = 0;    // enclosed volume of the component (mm^3); 0 for the outside
};

// One seed per connected volumetric component of every label, plus one for the unbounded outside
// (outer = true, its point beyond the bounding box), when the surface is not empty.
//
// Preconditions: every labelled region's boundary is closed and consistently oriented (labels[t][0]
// behind triangle t, labels[t][1] in front); triangles do not cross each other. Regions may touch
// along an edge or at a vertex only, and may be one voxel thin.
//
// Errors (kInvalidInput): the two sides of a wedge between triangles carry different labels
// (an open or inconsistently labelled surface), or a component's seed cannot be placed.
//
// Cost: O(n log n) in the number of triangles (edge sort, union-find, a uniform grid for the
// seed checks and the nesting rays).
StatusOr<std::vector<RegionSeed>> find_region_seeds(const SurfaceMesh& mesh);

}  // namespace labelmesh::core
