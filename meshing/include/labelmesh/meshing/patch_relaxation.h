// Tangential relaxation of interface-patch vertices: the second step of remeshing the labelled
// surface, after the edge flips (patch_flips.h).
//
// A vertex inside a patch (all its triangles between the same two labels, its star a closed
// fan) moves toward the area-weighted centroid of its star, or toward the point that would make
// its star's triangles equilateral (angle-based smoothing), within the tangent plane and is then
// projected back onto the surface as it was when the pass began, so that the surface's shape
// stays and its triangles become rounder. A vertex inside a junction curve (relax_curves) moves
// along the curve toward the mid-point of its two curve neighbours, back onto the curve as it
// was. Points where curves meet, frozen points and every other vertex whose star touches two
// patches stay where they are.
#pragma once

#include <cstdint>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::meshing {

struct PatchRelaxOptions {
  // Fraction of the way to the tangential target, (0, 1]; twice (up to 1), once and half this
  // are tried.
  double step = 0.5;
  // Also try the angle-based target (the mean of the apexes that would make each star triangle
  // equilateral over its far edge, after Zhou and Shimada 2000) beside the star's area-weighted
  // centroid; the best of the moves is kept. With the three step sizes, on the demo (96) this
  // took the triangles whose smallest angle is under 25 degrees from 712 to 496 and the tets
  // under 10 degrees from 24 to 9 (README, "Relaxation targets").
  bool angle_based = true;
  double min_gain_deg = 0.1;  // a move must raise its star's smallest angle by this
  // Each star triangle's normal may turn by at most this (degrees).
  double max_normal_turn_deg = 30;
  // Only vertices whose star is this flat move: no star triangle's normal more than this
  // (degrees) from the vertex normal, so corners (a cube's: 55 degrees) and sharp creases inside a
  // patch keep their shape. On the demo 25 / 40 / 60 / no bound gave tets under 10 degrees
  // 128 / 80 / 76 / 64 and wedges under 10 degrees 7 / 1 / 1 / 0.
  double max_star_fold_deg = 40;
  // Junction wedges next to a moved star stay in label order; one at least this wide before
  // the move must stay so (degrees).
  double min_wedge_deg = 10;
  // Also move the vertices inside junction curves (not frozen, not where curves meet) along
  // their curve, toward the mid-point of their two curve neighbours and back onto the curve as
  // it was, where that raises their star's smallest angle.
  bool relax_curves = true;
  int max_rounds = 5;
  // Surfaces of more triangles than this are relaxed in slabs, in parallel, with the vertices
  // next to the cuts pinned, then once more over the whole surface from those vertices
  // (patch_relaxation.cpp). 0 = always in one piece.
  std::int64_t block_triangles = 250'000;
  int threads = 0;  // for the blocks and the intersection re-check; 0 = all cores
};

struct PatchRelaxReport {
  std::int64_t moves = 0;         // vertex moves kept, over all rounds
  std::int64_t moves_undone = 0;  // moves that made an intersection, undone
  int rounds = 0;
  double max_move_mm = 0;         // largest distance a vertex ended from where it began
  double min_angle_deg_before = 0;
  double min_angle_deg_after = 0;
};

// Moves patch-interior (and curve) vertices as described above. A move is kept only when it
// raises the smallest angle of the vertex's star by min_gain_deg, turns no star triangle's normal
// by more than max_normal_turn_deg, keeps the junction wedges around it (see min_wedge_deg), and
// (checked per round with exact predicates) makes no triangle intersect another. In each round
// no two moved vertices share a triangle. No vertex is added or removed and no triangle changes
// its vertices, so label pairs, closed regions and patch topology are kept.
// Errors: kInvalidArgument for out-of-range vertex ids, a labels array of the wrong size or a
// step outside (0, 1].
StatusOr<PatchRelaxReport> relax_patch_vertices(SurfaceMesh& mesh, const PatchRelaxOptions& options);

}  // namespace labelmesh::meshing
