// Distances between two triangle surfaces, e.g. a surface before and after simplification.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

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
  // A sample of `a` at a_to_b from `b` (and of `b` at b_to_a from `a`), in the surfaces' space:
  // where to look. When several samples share the maximum, one of them (the same for any thread
  // count). The origin for an empty surface.
  Vec3 a_to_b_at{0, 0, 0}, b_to_a_at{0, 0, 0};
};
HausdorffResult hausdorff_distance(const SurfaceMesh& a, const SurfaceMesh& b,
                                   const HausdorffOptions& options = {});

// A spatial index over the triangles of one surface, for measuring distances to it (the calls
// below that take one). On a large surface, building it is a good part of a query's cost; a
// caller that measures against the same surface several times builds it once (the pipeline:
// the undo of far moves, round after round, and the Hausdorff figure, all against the smoothed
// surface). It refers to `surface`, which must outlive it and stay unchanged. Built on `threads`
// threads (0 = all); the index, and every result, is the same for any count.
class DistanceIndex {
 public:
  explicit DistanceIndex(const SurfaceMesh& surface, int threads = 0);
  ~DistanceIndex();
  DistanceIndex(const DistanceIndex&) = delete;
  DistanceIndex& operator=(const DistanceIndex&) = delete;
  const SurfaceMesh& surface() const { return *surface_; }
  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  const SurfaceMesh* surface_;
  std::unique_ptr<Impl> impl_;
};

// One direction of hausdorff_distance: the largest distance (mm) from a sample of `from` to the
// indexed surface (what hausdorff_distance(from, to.surface()) gives as a_to_b), and in *at such
// a sample (a_to_b_at). A caller that holds an index of one surface measures that direction with
// it, frees it, and measures the other direction with an index of the other surface, so that
// only one index is alive at a time.
double directed_hausdorff(const SurfaceMesh& from, const DistanceIndex& to, const HausdorffOptions& options = {},
                          Vec3* at = nullptr);

// The samples of `from` (as hausdorff_distance takes them with sample_triangles: vertices,
// centroids and edge mid-points) farther than `tolerance` (mm) from the surface `to`, farthest
// first (ties in triangle order; the same for any thread count). A sample shared by triangles
// may be listed once per triangle. from_triangle: the triangle of `from` it was taken on;
// to_triangle: the triangle of `to` nearest to it (-1 when `to` has none).
struct FarSample {
  Vec3 at{0, 0, 0};
  double distance = 0;
  std::int32_t from_triangle = -1, to_triangle = -1;
};
std::vector<FarSample> samples_farther_than(const SurfaceMesh& from, const SurfaceMesh& to, double tolerance,
                                            const HausdorffOptions& options = {});
// The same over the samples of the triangles of `from` listed in `only` (ascending ids): what the
// call above lists for those triangles, in the same order.
std::vector<FarSample> samples_farther_than(const SurfaceMesh& from, const std::vector<std::int32_t>& only,
                                            const SurfaceMesh& to, double tolerance,
                                            const HausdorffOptions& options = {});
// The two calls above, measuring against an index of `to` (options.threads is used for the
// queries only).
std::vector<FarSample> samples_farther_than(const SurfaceMesh& from, const DistanceIndex& to, double tolerance,
                                            const HausdorffOptions& options = {});
std::vector<FarSample> samples_farther_than(const SurfaceMesh& from, const std::vector<std::int32_t>& only,
                                            const DistanceIndex& to, double tolerance,
                                            const HausdorffOptions& options = {});

}  // namespace labelmesh::meshing
