// Distances between two triangle surfaces, e.g. a surface before and after simplification.
#pragma once

#include "labelmesh/core/types.h"

namespace labelmesh::meshing {

struct HausdorffOptions {
  // Sample each triangle's centroid and edge mid-points besides the vertices. Without it only
  // vertices are measured (faster, but it misses deviations inside large triangles).
  bool sample_triangles = true;
  // Worker threads; 0 = hardware concurrency. The result does not depend on it.
  int threads = 0;
};

// Approximate Hausdorff distances (mm): a_to_b is the largest distance from a sample of `a`
// (its vertices, and with sample_triangles its triangle centroids and edge mid-points) to the
// surface `b`; b_to_a likewise; symmetric = max of both. Labels are ignored. An empty surface
// gives 0 towards it if the other is empty too, infinity otherwise.
struct HausdorffResult {
  double a_to_b = 0, b_to_a = 0, symmetric = 0;
};
HausdorffResult hausdorff_distance(const SurfaceMesh& a, const SurfaceMesh& b,
                                   const HausdorffOptions& options = {});

}  // namespace labelmesh::meshing
