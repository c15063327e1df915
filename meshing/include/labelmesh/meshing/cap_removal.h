// Removal of caps: triangles one of whose vertices lies (almost) on the opposite edge.
//
// Smoothing makes them where four labels meet along a line (two oblique cut planes crossing,
// as between Couinaud segments): the voxel surface holds two triple-junction curves there, a thin
// strip of a diagonal pair's interface between them, and smoothing, rightly, draws both curves
// onto the one true junction line. The strip's triangles end up 1e-5 mm wide. No vertex motion
// can fix them; they make 0-degree tets and defeat the simplifier, whose guards keep every label
// pair. The fix is topological: each cap's apex is inserted into the opposite edge, which zips
// the two curves into one junction curve shared by four labels.
#pragma once

#include <cstdint>
#include <vector>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::meshing {

struct CapRemovalOptions {
  // A triangle is a cap when one of its vertices lies within this distance (mm) of the opposite
  // edge, strictly between its ends. Also the largest distance any surface point moves. > 0.
  double max_distance = 0;
  // Caps with a vertex here (or whose edge's other triangles have one) are kept: a caller's
  // retry around spots where an earlier attempt made an intersection. Ascending vertex ids.
  std::vector<std::int32_t> locked_vertices;
};

struct CapRemovalReport {
  std::int64_t caps_found = 0;      // caps in the input
  std::int64_t caps_removed = 0;    // caps removed (including caps that the removals created)
  std::int64_t caps_kept = 0;       // caps left because a guard refused them (see below)
  std::int64_t triangles_split = 0;  // triangles across the caps' edges, each split in two
  std::vector<std::int32_t> changed_vertices;  // whose star changed, ascending (for local re-checks)
};

// Removes each cap (apex p within max_distance of the inside of its edge u-w) by splitting every
// other triangle on edge u-w at p and dropping the cap: the regions on the cap's two sides see
// an edge flip, the regions that only meet the edge see p inserted into it. No vertex is added,
// moved or removed; every label's region stays closed and consistently oriented; label pairs
// disappear only where their whole strip was caps. Caps are taken from the flattest first; the
// split triangles may be caps in turn (where both curves of a four-label line hold vertices on
// one line, removals cascade along it) when each new cap's edge is shorter than the removed
// one's, so that no chain cycles; at most 8 removals per cap found are made.
// A cap is kept when removing it would make a triangle that exists already, an edge that
// exists already, an edge shorter than max_distance (p next to u, w or a third vertex x: two
// points a weld, not a split, must handle), flip a split triangle's normal, or put p on the boundary of a label it does
// not already touch while that label's boundary passes p elsewhere (a pinch); or when its edge
// has no other triangle (an open surface).
// Errors: kInvalidArgument when max_distance <= 0 or a triangle references a missing vertex.
StatusOr<CapRemovalReport> remove_caps(SurfaceMesh& mesh, const CapRemovalOptions& options);

}  // namespace labelmesh::meshing
