// Repair of self-intersections that smoothing created, by locally undoing the smoothing.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::meshing {

struct RepairOptions {
  // Rounds of local undo (each: move the vertices around offending triangles back, re-check
  // locally). >= 0.
  int max_rounds = 30;
  // Also move back this many rings of neighbouring vertices around offending triangles. >= 0.
  // Triangles still offending after two rounds get one more ring per further round.
  int ring = 1;
  // The first time a vertex is touched it goes this fraction of the way back from its smoothed
  // position to its reference, twice as far each further time, then all the way. In (0, 1].
  // Most folds of smoothing (where junction curves cross, at four-label lines) are undone by a
  // small step, and the less is undone the closer the junctions stay to the truth, but the
  // thinner their wedges: on the cut ball (final surface, mean / p95 normal error) and
  // cgal_liver (tets under 5 deg, outside 10-165 deg), 1/2 gives 5.84 / 34.6 deg and 14, 325;
  // 1/4 4.06 / 19.0 and 10, 338; 1/8 3.50 / 14.0 and 27, 396; 1/16 3.33 / 12.9 and 29, 424.
  // The pipeline picks 1/2 (this default) when tets follow and 1/16 for a surface-only run.
  double first_step = 0.5;
  // Frozen vertices (node class kFrozen) are moved back like the others. Set it when the
  // smoothing moved them (core::SmoothOptions::contacts_follow_curves); otherwise they stay.
  bool move_frozen = false;
  // Worker threads for the intersection checks; 0 = all hardware threads. The result is
  // identical for any count.
  int threads = 0;
};

struct RepairReport {
  int rounds = 0;                    // rounds actually run
  std::int64_t initial_pairs = 0;    // intersecting triangle pairs before the repair
  std::int64_t initial_folded_edges = 0;  // junction edges whose fan was folded (wedge order)
  std::int64_t vertices_moved = 0;   // distinct vertices whose position changed
  std::int64_t remaining_pairs = 0;  // intersecting pairs after the repair
  // Centroids (mm) of still-intersecting triangles, at most 1000 (for the error report).
  std::vector<Vec3> remaining_locations;
};

// Removes self-intersections and folded junction fans (meshing/wedge_order.h; their triangles
// count as intersecting pairs) created by smoothing by locally undoing it: the vertices of
// offending triangles (and `ring` rings of neighbours around them) are moved back toward
// `reference_points` (positions known to be intersection-free, e.g. the raw surface; same size
// as mesh.points), by first_step of the way the first time a vertex is touched, twice as far
// each further time, then fully,
// re-checking only the triangles around moved vertices, until none remain or max_rounds.
// Frozen vertices (node class kFrozen) are never moved, unless options.move_frozen.
// Errors: kInvalidArgument for a size mismatch or negative options; kValidationFailed, with the
// count and the positions of the first remaining intersections, when intersections remain.
// `known_pairs`, when given, must be every intersecting pair of `mesh` as it is now (as
// find_self_intersections returns them, e.g. from a validate_surface run just before): the
// initial global check is then skipped.
StatusOr<RepairReport> repair_self_intersections(SurfaceMesh& mesh,
                                                 std::span<const Vec3> reference_points,
                                                 const RepairOptions& options = {},
                                                 const std::vector<std::array<std::int32_t, 2>>* known_pairs = nullptr);

}  // namespace labelmesh::meshing
