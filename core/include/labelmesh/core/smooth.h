// Constrained Laplacian and Taubin smoothing of a classified non-manifold surface
// (Reitinger et al. 2005, section 4).
#pragma once

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::core {

enum class SmoothMethod { kNone, kLaplacian, kTaubin };

struct SmoothOptions {
  SmoothMethod method = SmoothMethod::kTaubin;
  int iterations = 40;   // Laplacian steps, or Taubin (lambda, mu) pairs
  double lambda = 0.7;   // 0 < lambda < 1
  double mu = -0.73;     // Taubin only; mu < -lambda
  int threads = 0;       // 0 = all hardware threads; the result is identical for any count
  // After smoothing, restore every label's enclosed volume to its value before smoothing by
  // moving domain and interface nodes along their normals (one offset per label, solved
  // together; junction, domain-junction and frozen nodes stay). Default on.
  bool preserve_volume = true;
  int volume_iterations = 3;  // Newton-like correction rounds (each re-measures the volumes)
};

// Moves the points of `mesh` (which must have node_classes) in place.
// With preserve_volume, label volumes are then corrected as described at SmoothOptions. Domain and interface nodes
// average all neighbours, domain-junction nodes only domain and domain-junction neighbours,
// junction nodes only junction and domain-junction neighbours; frozen nodes never move.
Status smooth_surface(SurfaceMesh& mesh, const SmoothOptions& options,
                      const ProgressCallback& progress = {});

}  // namespace labelmesh::core
