// Internal pieces of report.html (pipelines/include/labelmesh/pipelines/report_html.h), one file
// per concern: palette.cpp (label names and colours), slice_overlay.cpp (label slices with the
// surface's cut contours), surface_view.cpp (z-buffer rendering of the surface),
// mesh_angles.cpp (angle histograms when report.json has no "quality" section), svg_charts.cpp
// (histograms, scatter plot) and html_writer.cpp (the page). Not installed.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "labelmesh/core/types.h"
#include "labelmesh/io/encode_png.h"

namespace labelmesh::pipelines::report {

using Rgb = std::array<std::uint8_t, 3>;

// --- palette.cpp ---
// The label's colour from the table when it has one, else a fixed palette of 24 distinct
// colours (label 1 -> entry 0, cycling). Background (0) is dark grey. Never pure white, which
// the slices use for contours.
Rgb label_color(Label label, const LabelTable& table);
// The table's name, else "label <value>".
std::string label_name(Label label, const LabelTable& table);
// "#rrggbb".
std::string css_color(const Rgb& c);
// Colour the pictures use where there is nothing (slice background, behind the surface).
inline constexpr Rgb kBackgroundColor{40, 40, 46};
inline constexpr Rgb kViewBackgroundColor{246, 247, 249};
inline constexpr Rgb kContourColor{255, 255, 255};

// --- slice_overlay.cpp ---
// Labelled voxels: bounding box (index space) and centroid per label and over all labels.
struct LabelExtent {
  std::array<std::int64_t, 3> min{0, 0, 0}, max{-1, -1, -1};
  std::array<double, 3> centroid{0, 0, 0};  // continuous index
  std::int64_t voxels = 0;
};
struct VolumeExtents {
  LabelExtent all;                          // every non-zero label
  std::vector<std::pair<Label, LabelExtent>> per_label;  // ascending label
};
VolumeExtents volume_extents(const LabelVolume& volume);

// A slice picture: index axis `axis` held at `index`, cropped to [crop_min, crop_max] in the
// two other axes, scaled to `pixel_mm` mm per pixel in both directions (square pixels in mm), oriented radiologically from the
// direction matrix (axial: patient left on the right, anterior up; coronal: left on the right,
// superior up; sagittal: posterior on the right, superior up).
struct SlicePicture {
  io::RgbImage image;
  std::string plane;                 // "axial", "coronal" or "sagittal" (dominant physical axis)
  std::array<char, 4> letters{};     // anatomical direction at the left, right, top, bottom edge
  double pixel_mm = 0;               // pixel size, mm
  std::int64_t contour_segments = 0; // surface triangles cut by the plane
};
// Surface points in continuous index coordinates of `volume` (inverse of index_to_physical).
std::vector<Vec3> surface_points_in_index_space(const LabelVolume& volume, const SurfaceMesh& surface);
// `index_points` from surface_points_in_index_space. Label colours fill the voxels; the
// surface's cut contours (triangles intersected with the plane through the voxel centres) are
// drawn in kContourColor.
SlicePicture render_slice(const LabelVolume& volume, const SurfaceMesh& surface,
                          const std::vector<Vec3>& index_points, int axis, std::int64_t index,
                          const std::array<std::int64_t, 3>& crop_min,
                          const std::array<std::int64_t, 3>& crop_max, double pixel_mm,
                          const LabelTable& table);

// --- surface_view.cpp ---
struct ViewDirection {
  std::string name;
  Vec3 forward;  // viewing direction (from the eye into the scene), LPS
  Vec3 up;       // screen up, LPS
};
// Anterior, left, superior and an oblique anterior-left-superior view.
std::vector<ViewDirection> standard_views();
// Orthographic view of the whole surface, `pixels` square, 2x2 supersampled.
io::RgbImage render_surface_view(const SurfaceMesh& surface, const ViewDirection& view, int pixels,
                                 const LabelTable& table);

// --- mesh_angles.cpp ---
struct AngleHistogram {
  std::vector<double> edges_deg;  // bin edges, ascending (bins = edges - 1)
  std::vector<double> counts;     // one per bin
  std::optional<double> min_deg;  // smallest angle seen; empty when there was nothing
};
// The "quality" section's dihedral bins, and 5-degree bins for triangle angles.
std::vector<double> default_dihedral_edges();
std::vector<double> default_triangle_angle_edges();
// The 6 dihedral angles of every tet with positive volume; when `min_per_label` is given it
// receives the smallest dihedral angle per label (ascending label).
AngleHistogram dihedral_histogram(const TetMesh& tets, const std::vector<double>& edges,
                                  std::vector<std::pair<Label, double>>* min_per_label = nullptr);
// The 3 angles of every non-degenerate triangle.
AngleHistogram triangle_angle_histogram(const SurfaceMesh& surface, const std::vector<double>& edges);

// --- svg_charts.cpp ---
// Bar chart of binned counts, one bar per bin (equal widths, edges labelled), y on a log scale
// (log10(1 + count)). Bars left of `mark_deg` (when given) are drawn in the warning colour.
std::string svg_histogram(const std::vector<double>& edges, const std::vector<double>& counts,
                          const std::string& x_label, std::optional<double> mark_deg);
struct ScatterPoint {
  double x = 0;       // > 0 (log axis)
  double y = 0;
  Rgb color{0, 0, 0};
  std::string tooltip;
};
// Scatter plot with a log10 x axis, with shaded bands |y| <= band_pass and |y| <= band_warn.
std::string svg_scatter_logx(const std::vector<ScatterPoint>& points, const std::string& x_label,
                             const std::string& y_label, double band_pass, double band_warn);

// --- html_writer.cpp helpers ---
std::string html_escape(const std::string& s);
// "data:image/png;base64,..." of an image, or empty when encoding failed.
std::string png_data_uri(const io::RgbImage& image);

}  // namespace labelmesh::pipelines::report
