// Welding of junction curves that smoothing laid onto each other.
//
// Where four labels meet along a line (two oblique cut planes crossing, as between Couinaud
// segments), the voxel surface holds two triple-junction curves with a thin patch of a diagonal
// pair's interface between them. Smoothing rightly draws both curves onto the one true junction
// line, vertex onto vertex (both are respaced alike between the same end points), and the patch
// between them is left 1e-5 mm wide: it makes 0-degree tets and no vertex motion can mend it.
// Welding each such vertex pair into one vertex folds that patch onto itself; its triangles then
// come in coincident pairs of opposite orientation, which cancel. What is left is one junction
// curve shared by the four labels. meshing/cap_removal.h handles the other case, where the
// two curves' vertices interleave.
#pragma once

#include <cstdint>
#include <vector>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::meshing {

struct JunctionWeldOptions {
  // Junction vertices (three or more labels around them) closer than this (mm), not joined by
  // an edge and sharing two labels or more, are welded. >= 0.
  double max_distance = 0;
  // The end points of edges shorter than this (mm) are welded too, whatever their class: an edge
  // collapse, whose triangles on the edge vanish, under the same checks. The last surface
  // stages can leave a triangle of 1e-6 mm between three junction vertices at points of the
  // voxel lattice; TetGen merges such points and refuses the surface. 0 = off; at least one of
  // the two must be > 0.
  double collapse_edges_shorter = 0;
  // Refuse a group that would pinch a region at a welded vertex (see weld_junction_curves).
  // collapse_short_edges turns this off: its edges (a tenth of the pipeline's vertex gap, 0.002
  // voxel) are points TetGen would merge anyway, and a pinch there is the lesser harm.
  bool refuse_pinches = true;
  // Clusters with a vertex here are left as they are (their groups counted in groups_locked): a
  // caller's retry around spots where an earlier attempt made an intersection. Input ids,
  // ascending.
  std::vector<std::int32_t> locked_vertices;
};

struct JunctionWeldReport {
  std::int64_t pairs_found = 0;        // vertex pairs within max_distance
  std::int64_t vertices_welded = 0;    // vertices merged into another
  std::int64_t triangles_cancelled = 0;  // coincident, oppositely oriented triangles removed
  std::int64_t groups_welded = 0;      // connected groups of pairs welded
  std::int64_t groups_refused = 0;     // groups left as they were (see below)
  std::int64_t groups_locked = 0;      // groups left as they were for a locked vertex
  std::int64_t groups_pinching = 0;    // refusals because a welded vertex would pinch a region
  std::int64_t clusters_welded_alone = 0;  // clusters of refused groups welded one by one
  std::int64_t short_edges_found = 0;  // edges shorter than collapse_edges_shorter
  std::int64_t triangles_collapsed = 0;  // triangles on collapsed edges, removed
  std::vector<std::int32_t> changed_vertices;  // whose star changed (ids after the welding), ascending
  // Per vertex after the welding, its id before (ascending: the ids keep their order). Empty
  // when no pair was found (the ids are unchanged).
  std::vector<std::int32_t> input_ids;
};

// Welds each connected group of such pairs, or none of it (a refused or locked group's
// clusters, pairs joined transitively, are then tried one by one, but the locked ones): a group
// is refused when welding it
// would give a triangle a repeated vertex (other than a triangle on a collapsed edge), leave two coincident triangles that do not cancel, or
// leave some label's boundary unbalanced (an edge whose triangles of that label do not pair up
// with opposite directions) or with more than two triangles of one label on an edge at a welded
// vertex, or (with refuse_pinches) pinch a region at a welded vertex (its triangles there
// falling into more fans, sets joined through the edges at the vertex, than around any one of
// the group's vertices).
// A welded vertex sits at the mean of its group's positions (moving at most max_distance). Vertices no triangle uses any more are removed (node classes follow, and so
// does `companion` when given: a per-point array such as the raw positions repair goes back to).
// Errors: kInvalidArgument when both distances are 0 or one is negative, or the label pairs, node classes or companion
// do not match the triangles or points.
StatusOr<JunctionWeldReport> weld_junction_curves(SurfaceMesh& mesh, const JunctionWeldOptions& options,
                                                  std::vector<Vec3>* companion = nullptr);

struct ShortEdgeCollapseReport {
  std::int64_t edges_found = 0;        // edges shorter than max_length
  std::int64_t vertices_welded = 0;    // 0 when undone
  std::int64_t triangles_removed = 0;  // collapsed and cancelled; 0 when undone
  std::int64_t groups_refused = 0;     // left as they were by the weld's checks
  bool undone_for_a_crossing = false;  // the collapse made a crossing: the surface is as before
};

// Collapses the edges shorter than max_length (mm, > 0) with weld_junction_curves'
// collapse_edges_shorter (refuse_pinches off), re-checks the triangles around the welded vertices for crossings with
// exact predicates (find_self_intersections_among, `threads` threads) and puts the whole surface
// back when there is one. The surface is copied only when there is such an edge.
StatusOr<ShortEdgeCollapseReport> collapse_short_edges(SurfaceMesh& mesh, double max_length, int threads = 0);

}  // namespace labelmesh::meshing
