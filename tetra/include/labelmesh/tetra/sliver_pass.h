// A sliver pass over a labelled tet mesh that leaves its surface untouched. Two methods:
// Steiner point insertion into small cavities around each bad tet (our own, the default), or
// CGAL 5.5's tetrahedral_isotropic_remeshing with remesh_boundaries(false) (Faraj, Thiery,
// Boubekeur 2016, "Multi-material adaptive volume remesher") over the cells near bad tets.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::tetra {

enum class SliverMethod {
  kInsertion,      // one new interior point per cavity (tet + 1 or 2 rings), placed by search
  kCgalRemeshing,  // CGAL tetrahedral_isotropic_remeshing, boundaries protected
};

struct SliverPassOptions {
  // Measured on the phantom (96, after TetGen -O9/7 -o/150): insertion took tets under 5 degrees
  // from 62 to 29 and under 10 from 561 to 459, in 5.7 s (simplification 8.4 s in the same run).
  // CGAL (phantom 64) left the worst tets as they were (0.75/178.4 degrees: they span surface
  // triangles), grew 24k tets to 38k and took 16 s (simplification 3.5 s).
  SliverMethod method = SliverMethod::kInsertion;
  // Insertion: passes over the bad tets, >= 1.
  int rounds = 3;
  // CGAL: rounds of split, collapse, flip and smoothing (number_of_iterations); CGAL adds 3
  // rounds of flips and smoothing. >= 1.
  int iterations = 3;
  // CGAL: target edge length, mm; 0 = the median edge length of the input tets.
  double target_edge_length = 0;
  // A tet is bad when its smallest dihedral angle is below min_dihedral_deg or its largest above
  // max_dihedral_deg (degrees). CGAL: only cells whose centroid lies within `radius_edges`
  // target edge lengths of a bad tet's centroid are remeshed (the rest is kept as is);
  // radius_edges <= 0 remeshes every cell.
  double min_dihedral_deg = 15;
  double max_dihedral_deg = 160;
  double radius_edges = 3;
};

struct SliverPassReport {
  std::int64_t tets_before = 0, tets_after = 0;
  std::int64_t bad_before = 0;       // bad tets (per the options) in the input
  std::int64_t bad_after = 0;        // bad tets in the returned mesh
  std::int64_t background_tets = 0;  // CGAL: tets filling the convex hull around the regions
  std::int64_t points_added = 0;     // insertion: cavities replaced (one new point each)
  double min_dihedral_before = 0, max_dihedral_before = 0;  // degrees
  double min_dihedral_after = 0, max_dihedral_after = 0;    // degrees (of the returned mesh)
  // True when the remeshed result failed a check (a surface triangle lost, a label's volume
  // changed, an inverted tet) or was not better; the input is then returned unchanged.
  bool kept_input = false;
  std::string note;  // why the input was kept, or empty
  // When the returned tets were checked to conform to the surface (always, unless the input did
  // not conform): every surface triangle as the ids of its corners among the returned tets'
  // points, what a later stage on the same tets (SurfaceMoveOptions::surface_faces) need not
  // find again. Empty otherwise.
  std::vector<std::array<std::int32_t, 3>> surface_faces;
};

// Improves the worst dihedral angles of `tets`, the tetrahedralization of the regions bounded by
// `surface` (tetrahedralize with preserve_surface: every surface triangle is a face of `tets`).
// Every surface point stays where it is and every surface triangle stays a face between the
// same labels; interior points move, appear or go. Labels keep their volume (to rounding).
//
// The background (outside and cavities) is filled by a second TetGen run so that CGAL gets a
// triangulation of a convex box (background = subdomain 0). The result is checked: positive
// tets, each surface triangle a face with its two labels, per-label volume within 1e-9
// (relative); when a check fails, or the worst angles got worse, the input is returned and
// report->kept_input says why.
//
// When `tets` does not contain every surface triangle as a face between its labels (TetGen may
// drop one on inputs of many tiny pieces), the pass does nothing: the input is returned with
// kept_input and a note saying so.
//
// Errors: kInvalidArgument for bad options; kTetgenFailed when the background fill (CGAL method)
// fails.
StatusOr<TetMesh> remove_slivers(const SurfaceMesh& surface, const TetMesh& tets,
                                 const SliverPassOptions& options,
                                 SliverPassReport* report = nullptr);

}  // namespace labelmesh::tetra
