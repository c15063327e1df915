// Separation of vertices that lie on top of each other without sharing an edge (and, as an
// option, of the end points of edges too short for TetGen).
//
// The windowed-sinc smoothing can draw two junction curves, or two branches of one curve around
// a diagonal contact, to within 1e-8 mm of each other. Nothing intersects, but TetGen merges such
// points and then finds duplicated facets (it refuses the surface), or builds 0-degree tets
// between them. This pass moves each vertex of such a pair toward the centre of its own ring of
// neighbours until the pair is min_distance apart, and checks the moved stars for intersections
// with exact predicates, undoing any move that made one.
#pragma once

#include <cstdint>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::meshing {

struct VertexSeparationOptions {
  double min_distance = 0;  // mm; pairs closer than this are separated. > 0.
  int threads = 0;          // for the intersection re-check; 0 = all
  // mm; edges shorter than this are lengthened the same way (0 = off). TetGen merges points
  // closer than 1e-8 of the bounding box diagonal whether an edge joins them or not, and then
  // refuses the surface; such edges are left where two fixed points of the voxel lattice (a
  // junction's meeting point, a frozen contact) end up next to a moved vertex.
  double min_edge_length = 0;
};

struct VertexSeparationReport {
  std::int64_t pairs_found = 0;      // unconnected vertex pairs closer than min_distance
  std::int64_t pairs_separated = 0;  // now min_distance apart or more
  std::int64_t pairs_left = 0;       // still closer (no step toward the rings sufficed, or undone)
  double closest_before_mm = 0;      // smallest distance of a found pair (0 when none)
  std::int64_t short_edges_found = 0;      // edges shorter than min_edge_length
  std::int64_t short_edges_lengthened = 0;  // now min_edge_length long or more
  double shortest_edge_before_mm = 0;      // of the short edges found (0 when none)
};

// Frozen vertices (node class kFrozen) never move; a pair is moved by its other vertex alone.
// Errors: kInvalidArgument when min_distance <= 0 or a triangle references a missing vertex.
StatusOr<VertexSeparationReport> separate_close_vertices(SurfaceMesh& mesh,
                                                          const VertexSeparationOptions& options);

}  // namespace labelmesh::meshing
