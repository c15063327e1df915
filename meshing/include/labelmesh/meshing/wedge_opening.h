// Opening narrow wedges of the labelled surface: the step of remeshing that serves the tets.
//
// Where two triangles bounding one region meet at an edge at an angle alpha (a junction curve
// where three labels meet, or a crease of a region's boundary), every tet of that region on the
// edge has a dihedral angle of at most alpha, and in practice a worse one too: the tet spanning
// both triangles is flat unless their third vertices face each other exactly. TetGen may not
// change the surface (-Y), so a wedge of 10 degrees on the surface is a sliver in the tets. The
// smoothed surface makes such wedges where a curved interface meets another one at a grazing
// angle (a vessel touching a cut plane), which the voxels resolve only to within a voxel.
//
// Each wedge of a material narrower than the target is opened by turning the third vertex of
// each of its two triangles about the edge, away from the wedge, when that vertex lies inside a
// patch (its star one label pair, a closed fan, not frozen). Junction curves themselves and
// frozen points never move. The surface moves by at most a bounded distance.
#pragma once

#include <cstdint>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::meshing {

struct WedgeOpenOptions {
  // Material wedges narrower than this (degrees) are opened towards it.
  double target_deg = 20;
  // The farthest (mm) a vertex may end from where it began; must be > 0.
  double max_move = 0;
  // Each triangle around a moved vertex may turn its normal by at most this (degrees).
  double max_normal_turn_deg = 30;
  // A move may not leave a triangle around the vertex with a smallest angle under
  // min(this, what it had) (degrees).
  double min_triangle_angle_deg = 15;
  int max_rounds = 8;
  int threads = 0;  // for the intersection re-check; 0 = all cores
};

struct WedgeOpenReport {
  std::int64_t narrow_before = 0;  // material wedges narrower than target_deg
  std::int64_t narrow_after = 0;
  double min_wedge_deg_before = 180;  // the narrowest material wedge (180 when none is narrow)
  double min_wedge_deg_after = 180;
  std::int64_t moves = 0;         // vertex moves kept, over all rounds
  std::int64_t moves_undone = 0;  // moves that made an intersection, undone
  int rounds = 0;
  double max_move_mm = 0;  // largest distance a vertex ended from where it began
};

// Opens narrow wedges as described above, narrowest first, in rounds in which no two moved
// vertices share a triangle. A move is kept when it lowers the shortfall of the wedges around
// the moved vertex's star (the sum of squares of how far each is under the target), lets none
// of them get narrower than the narrowest was, keeps every junction fan in label order, turns no
// triangle's normal by more than max_normal_turn_deg, keeps triangle angles (see
// min_triangle_angle_deg), and (checked per round with exact predicates) makes no triangle
// intersect another. No vertex is added or removed and no triangle changes its vertices, so
// label pairs, closed regions and patch topology are kept. Volumes change a little (the caller
// restores them, as after relaxation).
// Errors: kInvalidArgument for out-of-range vertex ids, a labels array of the wrong size, a
// target outside (0, 90) or a max_move that is not positive.
StatusOr<WedgeOpenReport> open_narrow_wedges(SurfaceMesh& mesh, const WedgeOpenOptions& options);

}  // namespace labelmesh::meshing
