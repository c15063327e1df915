// Quadric-error-metric edge-collapse simplification (Garland and Heckbert 1997) of a labelled,
// non-manifold surface, as in section 5 of Reitinger, Bornik and Beichel (WSCG 2005), with the
// topological and geometric guards a tetrahedral mesher needs downstream.
#pragma once

#include <cstdint>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"
#include "labelmesh/meshing/sizing.h"

namespace labelmesh::meshing {

struct SimplifyOptions {
  // Stop when at most this many triangles remain; 0 = unused.
  std::int64_t target_triangles = 0;
  // Stop when at most ratio * (input triangles) remain; 0 = unused. When both targets are set the
  // stricter one (the smaller triangle count) wins. With neither set, simplification runs until no
  // admissible collapse is left (or max_error stops it).
  double target_ratio = 0.1;
  // mm. A collapse whose quadric error, expressed as an RMS distance (sqrt of the area-weighted
  // mean squared distance to the accumulated planes), exceeds this is never made. 0 = unbounded.
  double max_error = 0;
  // mm; 0 = off. No collapse takes the surface farther than this from any vertex of the input
  // (each input vertex is kept within this distance of the star of the vertex that absorbed it;
  // simplify/deviation.cpp). max_error bounds an area-weighted RMS distance, under which a
  // narrow bump or finger can still be flattened; this bounds the largest one-sided distance
  // from the input's vertices to the output (the Hausdorff distance in that direction, up to the
  // input's sampling).
  double max_deviation = 0;
  // Degrees. A collapse that creates a triangle with a smaller angle is rejected, unless its
  // worst new angle is no worse than the worst angle among the triangles it replaces.
  double min_angle_deg = 10;
  // Degrees. A collapse that turns any surviving triangle's normal by more than this is rejected
  // (90 would only catch flips; smaller keeps the surface smoother and self-intersections rarer).
  double max_normal_change_deg = 60;
  // Dimensionless. Weight of the Garland-Heckbert constraint planes along junction curves
  // (planes through a junction edge, perpendicular to each of its triangles, weighted by
  // feature_weight * edge length^2), relative to the area-weighted face planes.
  double feature_weight = 10;
  // Degrees; 0 = off. Edges inside a patch whose two triangles' normals differ by more than this
  // are treated like junction curves (kept straight, simplified only along themselves, their
  // meeting points fixed): keeps box corners and edges of the raw, unsmoothed surface. Leave it
  // off for curved raw surfaces, whose voxel staircase is all creases.
  double crease_angle_deg = 0;
  // Place the vertex of a collapse between two free vertices (inside one interface patch) so that
  // the volume enclosed by its star is unchanged (after Lindstrom and Turk): both labels of the
  // patch keep their volume. Collapses along junction curves and onto curve or fixed vertices
  // cannot move freely and are not volume-corrected.
  bool preserve_volume = true;
  // Reject collapses whose new triangles intersect nearby triangles (uniform-grid search, exact
  // predicates). Turning it off is faster but may produce self-intersections.
  bool check_self_intersections = true;
  // Surfaces of more triangles than this are simplified block by block: cut into slabs along the
  // longest axis, each simplified on its own in parallel with the vertices next to its cuts
  // fixed, then a second pass of blocks cut between the first's and one last run over the whole
  // surface finish the seams (meshing/src/simplify/blocks.h). Every guarantee below holds as in one piece, and the result does not depend on
  // the thread count. 0 = always in one piece.
  std::int64_t block_triangles = 250'000;
  // With blocks: a second pass of blocks, cut in the middle of the first pass' slabs, before the
  // last run (when the merged surface still makes two blocks). Off: the last run alone finishes
  // the seams, as before the second pass existed (for comparison and tests).
  bool second_pass = true;
  // Worker threads for the blocks; 0 = the current TBB arena's concurrency.
  int threads = 0;
  // Sizing mode (sizing.h). When sizing.enabled(), target_triangles and target_ratio are not
  // used: every edge shorter than 4/5 of its target (edge_target of its end points'
  // point_edge_lengths) is collapsed where the guards allow, and no collapse makes an edge
  // longer than 4/3 of its target. Edges without a target are collapsed only as far as they must
  // to follow their neighbours. max_error and every guard below still hold.
  EdgeSizing sizing;
};

struct SimplifyReport {
  std::int64_t triangles_before = 0, triangles_after = 0;
  std::int64_t points_before = 0, points_after = 0;
  std::int64_t collapses = 0;
  std::int64_t rejected_topology = 0;  // link condition, label-pair or patch-topology guard
  std::int64_t rejected_geometry = 0;  // normal change, minimum angle, self-intersection
  std::int64_t rejected_intersection = 0;  // of which by the self-intersection check
  std::int64_t rejected_deviation = 0;     // of which by max_deviation
  double min_angle_deg_after = 0;      // smallest triangle angle of the output (degrees)
  double max_collapse_error = 0;       // largest error (mm, as max_error) of a collapse made
  std::int64_t blocks = 1;             // slabs simplified on their own before the last run
  std::int64_t blocks_searched_again = 0;  // of which run again with the intersection search (see blocks.cpp)
  std::int64_t blocks_second_pass = 0;     // blocks of the second pass, cut between the first's (0: none)
  std::int64_t second_pass_searched_again = 0;  // of blocks_searched_again, the second pass' blocks
  // 1 when the last run over the merged blocks went without the per-collapse intersection search
  // (as the blocks did), crossed, and was run again with it (see blocks.cpp).
  std::int64_t last_run_searched_again = 0;
  // Blocks and last run: how many searched everywhere (from the start, when both probe blocks
  // or some block crossed, or after searching in zones did not do), and how many zones, boxes
  // around a crossing that a run's check found, the runs searched again (see blocks.cpp).
  std::int64_t full_search_runs = 0;
  std::int64_t search_zones = 0;
};

// Simplifies `mesh` in place. Guarantees, for a valid input (every region closed and consistently
// oriented, label pairs in the convention of core/types.h):
// - every triangle keeps its label pair; no label pair or interface patch disappears; no new
//   contact between labels appears;
// - junction curves (edges whose triangles carry different label pairs, or non-manifold edges) are
//   only simplified along themselves; their meeting points, vertices on edges where regions touch
//   only diagonally, vertices whose star is not a single fan per sector, and vertices classified
//   kFrozen never move and are never removed;
// - every region stays closed and consistently oriented; each collapse passes a link condition
//   generalised to non-manifold edges;
// - no triangle normal turns by more than max_normal_change_deg, no new triangle with an angle
//   below min_angle_deg (unless it improves on the angles it replaces), and (when
//   check_self_intersections) no new intersection between triangles.
// node_classes (if present) stay valid; the output is compacted (no unused points).
// Errors: inconsistent array sizes, out-of-range vertex ids, or out-of-range options.
StatusOr<SimplifyReport> simplify_surface(SurfaceMesh& mesh, const SimplifyOptions& options,
                                          const ProgressCallback& progress = {});

}  // namespace labelmesh::meshing
