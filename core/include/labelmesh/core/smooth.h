// Constrained smoothing of a classified non-manifold surface (Reitinger et al. 2005, section 4):
// the paper's Laplacian and Taubin filters, and a windowed-sinc low-pass filter (Taubin, Zhang
// and Golub 1996) under the same node-class constraints, which is the default.
#pragma once

#include <cstdint>
#include <vector>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::core {

enum class SmoothMethod { kNone, kLaplacian, kTaubin, kWindowedSinc };

// A displacement (mm) of one node's raw position (core/junction_placement.h).
struct StartOffset {
  std::int32_t node = 0;
  Vec3 offset{0, 0, 0};
};

struct SmoothOptions {
  SmoothMethod method = SmoothMethod::kWindowedSinc;
  // Laplacian steps, Taubin (lambda, mu) pairs, or the degree of the windowed-sinc polynomial
  // (one neighbour average per degree and per constraint level).
  int iterations = 60;
  double lambda = 0.7;   // Laplacian and Taubin: 0 < lambda < 1
  double mu = -0.73;     // Taubin only; mu < -lambda
  // Windowed sinc: pass band k_PB in (0, 2) of the uniform graph Laplacian K = I - W. Spatial
  // frequencies (eigenvalues of K) below it pass, higher ones are removed. The raw surface has
  // vertices every half voxel, so a terrace of period p voxels sits at k ~ 2 (pi / (2 p))^2.
  double pass_band = 0.01;
  // Feature guard (windowed sinc): a low pass that removes the voxel terraces also flattens what
  // is as small as they are: a tube two voxels across would shrink to its axis, a lone voxel to a
  // point. Where the result departs further than guard_start_voxels (in voxels along the image
  // axes) from that of a gentle filter (pass band guard_pass_band, degree guard_iterations), which
  // keeps such structures, it is blended towards the gentle result, fully at guard_end_voxels; on
  // large shapes the two differ by the terraces only, under half a voxel. Where even the gentle
  // filter moves a vertex that far from its raw position, it is blended towards the raw one. The blend weights are spread over two rings of
  // neighbours so that no seam forms. Measured in the voxels of voxel_spacing/voxel_direction (the
  // pipeline sets them); when voxel_spacing is zero, isotropic voxels of twice the raw surface's
  // median edge length are assumed.
  bool feature_guard = true;
  double guard_start_voxels = 0.6;
  double guard_end_voxels = 1.0;
  double guard_pass_band = 0.1;
  int guard_iterations = 20;
  Vec3 voxel_spacing{0, 0, 0};                        // mm; zero = estimate from the surface
  std::array<double, 9> voxel_direction{1, 0, 0, 0, 1, 0, 0, 0, 1};  // image axes (columns)
  // The image's extent along each image axis (mm, dot product of a point with the axis), its
  // outer voxel faces; when lo < hi on every axis, no vertex leaves it (no true boundary lies
  // outside the image; without it the volume correction pushes the flat faces of labels cut by
  // the image border outwards to make up for their rounded rims).
  Vec3 image_lo{0, 0, 0}, image_hi{0, 0, 0};
  // Sets voxel_spacing, voxel_direction, image_lo and image_hi from `volume`.
  void set_voxel_frame(const LabelVolume& volume);
  int threads = 0;       // 0 = all hardware threads; the result is identical for any count
  // After smoothing, restore the volume enclosed by every closed piece of every label (each
  // connected component of each label separately, see core/side_components.h) to its value
  // before smoothing, by moving domain and interface nodes along their normals (one offset per
  // piece, solved together on the graph of touching pieces); junction, domain-junction and
  // frozen nodes stay. Default on.
  bool preserve_volume = true;
  int volume_iterations = 8;  // Newton-like correction rounds (each re-measures the volumes)
  // Frozen nodes (regions that touch only along a voxel edge or at a corner) move along the
  // junction curves through them, as junction nodes do, instead of staying on the lattice (the
  // paper). Each fixed contact leaves a dimple two voxels wide in the smoothed patches around it
  // (on the cut-ball phantom, 12% of the simplified triangles lie within two voxels of one and
  // carry most of its normal error). Moving them removes the dimple, but a contact edge then
  // shrinks like a spur of its curve and squeezes the triangles on it, and TetGen fails on some
  // of the flattened contacts: the pipeline leaves it off unless asked (--contacts-follow-curves).
  bool contacts_follow_curves = false;
  // Added to these nodes' raw positions before filtering (the pipeline passes
  // core::domain_junction_offsets). The raw positions stay the reference of the feature guard's
  // blend to raw and of the volume targets. Nodes must be distinct and in range.
  std::vector<StartOffset> start_offsets;
};

// Moves the points of `mesh` (which must have node_classes) in place.
// Node-class constraints (all methods): domain and interface nodes average all neighbours,
// domain-junction nodes domain-junction (and, for Laplacian/Taubin, domain) neighbours, junction
// nodes junction and domain-junction neighbours (windowed sinc: only those along curve edges, the
// edges of three or more triangles); frozen nodes never move (unless contacts_follow_curves).
// The filters start from the raw positions plus start_offsets. The windowed sinc then re-spaces
// curve vertices evenly along their curves and relaxes the surfaces tangentially, and applies the
// feature guard. With preserve_volume, volumes are then corrected as described at SmoothOptions.
Status smooth_surface(SurfaceMesh& mesh, const SmoothOptions& options,
                      const ProgressCallback& progress = {});

}  // namespace labelmesh::core
