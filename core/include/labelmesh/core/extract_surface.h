// Extraction of the conforming non-manifold surface of a label volume: Algorithms 1 and 2 of
// Reitinger, Bornik and Beichel, WSCG 2005, section 3.
#pragma once

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::core {

struct ExtractOptions {
  // Worker threads (both passes run slab by slab in parallel); 0 = all hardware threads. The
  // output is identical for every thread count.
  int threads = 0;
};

// The raw surface: one vertex per distinct position (shared between cells), 8 triangles per voxel
// face between different labels, in physical coordinates, with labels and node classes set.
// The image is padded with background, so labels on the image border give closed regions.
// Errors: an empty volume, or one whose labels size does not match dims.
StatusOr<SurfaceMesh> extract_surface(const LabelVolume& volume, const ExtractOptions& options = {},
                                      const ProgressCallback& progress = {});

}  // namespace labelmesh::core
