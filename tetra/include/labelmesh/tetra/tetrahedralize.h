// Tetrahedralization of a labelled non-manifold surface with TetGen 1.5 (Si 2015, "TetGen, a
// Delaunay-based quality tetrahedral mesh generator", ACM TOMS 41(2)). The surface is given to
// TetGen as one piecewise linear complex; every region gets its label as attribute.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::tetra {

struct TetrahedralizeOptions {
  // Quality refinement (TetGen -q): adds interior Steiner points until every tet's radius-edge
  // ratio is at most max_radius_edge and its dihedral angles are at least min_dihedral_deg.
  bool quality = true;
  double max_radius_edge = 1.6;  // circumradius / shortest edge; must be >= 1.0 (-q ratio)
  double min_dihedral_deg = 10;  // degrees, in [0, 70); TetGen 1.5 syntax -q<ratio>/<angle>
  // Global maximum tet volume in mm^3 (TetGen -a<v>); 0 = none.
  double max_volume = 0;
  // Maximum tet volume in mm^3 per label (regional -a via the region list); labels not listed
  // (and values <= 0) have no regional constraint. Labels absent from the surface are ignored.
  std::map<Label, double> max_volume_per_label;
  // No Steiner points on the surface (TetGen -Y): the boundary triangles of the output are
  // exactly the input triangles. Refinement then happens in the interior only.
  bool preserve_surface = false;
  // Largest accepted relative difference between a label's tet volume and the volume its
  // surface encloses (core::enclosed_volume_per_label); beyond it the result is an error,
  // which catches a misplaced region seed or a region TetGen did not fill. Unitless, >= 0.
  double volume_tolerance = 1e-6;
  // Mesh optimisation (TetGen -O<level>/7: flips, smoothing, vertex insertion/deletion), 0..9;
  // higher removes more slivers at more cost. TetGen's own default is 2.
  int optimize_level = 2;
  // Target of the optimiser (TetGen -o/<deg>): it works on tets whose largest dihedral angle
  // exceeds this, degrees in (90, 180); 0 = TetGen's default (165).
  double optimize_max_dihedral_deg = 0;
  // With preserve_surface, a surface of more triangles than this is meshed in parts: its labels
  // are grouped (by centroid along the longest axis) into parts of about this many boundary
  // triangles, each part's closed surface is meshed by its own TetGen run, the runs go in
  // parallel on `threads`, and the meshes are merged at the surface points. Since -Y keeps every
  // surface triangle as a face, the parts conform along their shared interfaces. The parts, and
  // so the result, depend on the surface only, not on the thread count. 0 = always one run.
  std::int64_t part_triangles = 250'000;
  int threads = 0;  // for the parts; 0 = all cores
  // Expert use: further TetGen switches appended as given (e.g. "o/150" for the optimiser's
  // dihedral target). Empty by default.
  std::string extra_switches;
};

// What was asked of TetGen, for reports and logs.
struct TetrahedralizeReport {
  std::string switches;                // the TetGen switch string used, e.g. "pzQAq1.6/10a"
  std::int64_t input_points = 0;       // surface points given to TetGen (unused ones dropped)
  std::int64_t input_triangles = 0;    // facets given to TetGen
  std::int64_t regions = 0;            // region seeds (one per non-background component)
  std::int64_t holes = 0;              // hole seeds (background cavities)
  // With preserve_surface, every tet's label is taken from the surface triangles around its
  // face-connected component (not from TetGen's region attribute); tets whose attribute
  // disagreed (a seed that landed in a neighbouring piece) are counted here.
  std::int64_t relabelled_tets = 0;
  std::int64_t parts = 1;              // TetGen runs (see TetrahedralizeOptions::part_triangles)
  // TetGen runs that aborted with -Y and were run again with -Y/2 (its second rule for placing
  // the Steiner points that recover segments), over all parts; switches shows the first part's.
  std::int64_t steiner_rule_retries = 0;
  // Of those, the runs whose output did not keep every surface triangle as a face between its two
  // labels (TetGen reports no error then); each such run's output is checked, and a run that
  // does not conform with -Y/2 either is a kTetgenFailed error.
  std::int64_t nonconforming_retries = 0;
};

// Tetrahedralizes the regions bounded by `surface` (closed per label; regions may touch along
// edges or at vertices). Returns points, positively oriented tets and one label per tet;
// background (including cavities) is not meshed, and every point is used by a tet.
//
// Errors: kInvalidInput for an empty or malformed surface or one whose regions cannot be seeded
// (see core::find_region_seeds); kInvalidArgument for out-of-range options; kTetgenFailed when
// TetGen fails (the message explains its error code: self-intersection, close facets, ...), or
// when a label is missing from the result or its tet volume differs from the enclosed volume, or
// with preserve_surface when the tets do not conform to the surface (see nonconforming_retries).
// TetGen prints nothing (-Q) and never ends the process. Thread-safe: calls into TetGen, which
// keeps global state, are serialized. After a TetGen failure a small amount of memory is leaked
// (TetGen 1.5.0 cannot clean up after itself there; see tetrahedralize.cpp).
StatusOr<TetMesh> tetrahedralize(const SurfaceMesh& surface, const TetrahedralizeOptions& options,
                                 TetrahedralizeReport* report = nullptr,
                                 const ProgressCallback& progress = {});

}  // namespace labelmesh::tetra
