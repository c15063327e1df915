// How far a surface is from the true interfaces of an analytic phantom (core/analytic_phantoms.h).
#pragma once

#include <cstdint>

#include "labelmesh/core/analytic_phantoms.h"
#include "labelmesh/core/types.h"

namespace labelmesh::core {

struct TruthError {
  // Per triangle (unweighted), over the triangles whose label pair is a true interface: the angle
  // between its normal and the true normal at its centroid, and its centroid's distance to the
  // true interface (in voxels: mm divided by the smallest spacing).
  double mean_normal_deg = 0, p95_normal_deg = 0, max_normal_deg = 0;
  double rms_distance_voxels = 0, max_distance_voxels = 0;
  std::int64_t measured = 0;  // triangles measured
  std::int64_t skipped = 0;   // triangles between labels that share no true interface, or degenerate
  double min_triangle_angle_deg = 180;  // over all triangles
};

TruthError measure_truth_error(const SurfaceMesh& mesh, const AnalyticPhantom& phantom);

// Largest relative difference (percent) between a label's enclosed volume in `mesh` and its voxel
// volume in `volume`, over the labels of at least min_voxels voxels (a label missing from the
// mesh counts as 100%).
double worst_label_volume_error_percent(const SurfaceMesh& mesh, const LabelVolume& volume,
                                        std::int64_t min_voxels = 1);

}  // namespace labelmesh::core
