// Edge flips inside interface patches: the first step of remeshing the labelled surface.
//
// After simplification a patch (the triangles between one pair of labels) still has triangles
// that a flip of their longest edge would make much better: the collapse loop only ever removes
// edges, so it cannot turn a diagonal. Such pairs of triangles, with the other diagonal
// shorter, are what TetGen, which may not change the surface (-Y), fills with a flat tet: the
// slivers "that come from the surface". Flipping each interior edge of a patch to the diagonal
// that maximises the smaller angle (the Delaunay criterion, Lawson's flip algorithm) on
// (nearly) flat pairs removes them without moving any vertex.
#pragma once

#include <cstdint>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::meshing {

struct PatchFlipOptions {
  // Only pairs of triangles whose normals differ by at most this (degrees) are flipped, and each
  // new triangle's normal must stay within it of both old ones.
  double max_fold_deg = 30;
  // Largest distance (mm) a flip may move the surface: the height of the tetrahedron spanned by
  // the two triangles over the larger of them. 0 = no bound beyond max_fold_deg.
  double max_deviation = 0;
  // A flip must raise the pair's smallest angle by at least this (degrees).
  double min_gain_deg = 1;
  // Junction wedges (between consecutive triangles around an edge shared by 3 or more) are kept
  // in label order; one at least this wide (degrees) before a flip must stay so.
  double min_wedge_deg = 10;
  int max_rounds = 10;
  // Surfaces of more triangles than this are flipped in slabs, in parallel, with the vertices
  // next to the cuts pinned, then once more over the whole surface from the triangles at the
  // cuts (patch_flips.cpp). 0 = always in one piece.
  std::int64_t block_triangles = 250'000;
  int threads = 0;  // for the blocks and the intersection re-check; 0 = all cores
};

struct PatchFlipReport {
  std::int64_t flips = 0;           // flips kept
  std::int64_t flips_undone = 0;    // flips that made two triangles intersect, undone
  int rounds = 0;
  double min_angle_deg_before = 0;  // over the whole surface
  double min_angle_deg_after = 0;
  double volume_moved_mm3 = 0;      // sum over the kept flips of the tetrahedron each swept
};

// Flips interior edges of patches: an edge with exactly two triangles, both of the same label
// pair and consistently oriented, none of its four vertices frozen, whose opposite diagonal is
// no edge yet, whose end points keep at least three triangles each, and whose flip raises the
// smaller of the two triangles' smallest angles by min_gain_deg within the fold and deviation
// bounds. Junction curves, label pairs, frozen points and every region's closedness are kept
// (no vertex moves and no edge with three or more triangles changes); flips whose new triangles
// intersect another triangle (exact predicates) are undone. Edges are taken worst pair first,
// in rounds, until a round flips nothing.
// Errors: kInvalidArgument for out-of-range vertex ids or a labels array of the wrong size.
StatusOr<PatchFlipReport> flip_patch_edges(SurfaceMesh& mesh, const PatchFlipOptions& options);

}  // namespace labelmesh::meshing
