// report.html: a validation report a person reads in about a minute, beside report.json.
// One self-contained file (inline CSS, JS, PNG data: URIs and SVG; no network access):
//  - a summary of pass/warn/fail checks with the thresholds used (ReportThresholds);
//  - per-label tables, sortable, worst cases first;
//  - three orthogonal label slices with the final surface's cut contours, optionally through
//    each label's centroid; rendered views of the surface coloured by label;
//  - histograms of tet dihedral angles and surface triangle angles, and per-label volume error
//    against label size.
// Sections "agreement" and "quality" of report.json are shown when present; what is absent is
// said to be "not computed" (the angle histograms are then computed from the meshes given).
#pragma once

#include <string>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::pipelines {

// Thresholds of the summary's checks. A check passes at or beyond `pass`, warns up to `warn`
// and fails beyond it. All are shown on the page.
struct ReportThresholds {
  double dice_pass = 0.9;                  // Dice >= 0.9 passes, >= 0.8 warns, lower fails
  double dice_warn = 0.8;
  double volume_difference_pass = 2.0;     // |volume difference| <= 2 % passes, <= 5 % warns
  double volume_difference_warn = 5.0;
  double hd95_voxels_pass = 1.0;           // HD95 <= 1 voxel passes, <= 2 voxels warns
  double hd95_voxels_warn = 2.0;
  double min_dihedral_pass_deg = 5.0;      // smallest tet dihedral >= 5 deg passes, >= 1 deg warns
  double min_dihedral_warn_deg = 1.0;
  double min_triangle_angle_pass_deg = 5.0;  // smallest surface triangle angle >= 5 deg passes,
  double min_triangle_angle_warn_deg = 1.0;  // >= 1 deg warns
  // Hausdorff distance of the final surface to the smoothed one (report.json
  // surface.hausdorff_to_smoothed): <= 0.5 voxel passes, <= 1 voxel warns.
  double smoothed_distance_voxels_pass = 0.5;
  double smoothed_distance_voxels_warn = 1.0;
  // Closed surface, no self-intersection and every input label present must hold exactly
  // (otherwise fail); a lost connected component warns.
};

struct ReportHtmlOptions {
  ReportThresholds thresholds;
  bool label_slices = false;  // also three slices through each label's centroid
  int max_label_slices = 24;  // at most this many labels get their own slices (largest first)
  int slice_pixels = 340;     // longer side of the three main slices, px (square pixels in mm)
  int label_slice_pixels = 200;  // longer side of per-label slices, px
  int view_pixels = 264;      // side of each rendered surface view, px (4 views)
  std::string title;          // page title; empty: "labelmesh report: <input path>"
};

// Builds the page. `report_json` is report.json's text (sections used: input, surface, tets,
// agreement, quality, timing_seconds, program). `volume` is the input label volume the mesh was
// made from (for slices), `surface` the final surface and `tets` the final tets (may be empty)
// in the volume's physical frame (LPS mm). `table` gives names and colours (else a fixed
// palette). Pictures that cannot be made are replaced by a note; kInvalidInput only when
// report_json is not a JSON object.
StatusOr<std::string> render_report_html(const std::string& report_json, const LabelVolume& volume,
                                         const SurfaceMesh& surface, const TetMesh& tets,
                                         const LabelTable& table, const ReportHtmlOptions& options = {});

// render_report_html written to `path` (kIoError "<path>: cannot write" on failure).
Status write_report_html(const std::string& report_json, const LabelVolume& volume,
                         const SurfaceMesh& surface, const TetMesh& tets, const LabelTable& table,
                         const ReportHtmlOptions& options, const std::string& path);

}  // namespace labelmesh::pipelines
