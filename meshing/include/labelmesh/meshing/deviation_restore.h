// Where the passes after simplification (relaxation, wedge opening) moved the surface farther
// from a reference (the smoothed surface) than a tolerance, their moves are undone locally.
#pragma once

#include <cstdint>
#include <vector>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::meshing {

class DistanceIndex;  // labelmesh/meshing/distance.h

struct DeviationRestoreOptions {
  double tolerance = 0;  // mm, > 0
  int max_rounds = 4;
  int threads = 0;
  // After a round, search both surfaces whole again, instead of only where the round changed
  // them (the same far samples either way; for tests and measurements).
  bool full_search_each_round = false;
};

struct DeviationRestoreReport {
  std::int64_t far_samples_before = 0;  // samples of either surface farther than the tolerance from the other
  std::int64_t far_samples_after = 0;
  std::int64_t vertices_restored = 0;   // vertices put back (and kept back)
  std::int64_t restores_refused = 0;    // vertices left moved: putting them back made a crossing or a fold
  int rounds = 0;
  double before_mm = 0, after_mm = 0;   // the largest distance of a far sample, before and after (0: none)
};

// `before` holds a position per vertex of `surface` (the same vertices; the triangles may have
// been flipped since). Each round finds the samples (vertices, centroids, edge mid-points) of
// `reference` farther than the tolerance from `surface`, and of `surface` farther from
// `reference`; the vertices of the triangles nearest to them and their neighbours go back to
// `before` where they moved. A vertex whose return makes a triangle cross another (exact
// predicates) or turn by more than 60 degrees stays where it was. Vertices that never moved are
// never touched: what the simplification left is not changed here.
StatusOr<DeviationRestoreReport> restore_far_moves(SurfaceMesh& surface, const SurfaceMesh& reference,
                                                   const std::vector<Vec3>& before,
                                                   const DeviationRestoreOptions& options);

// The same, measuring against an index of the reference (reference.surface()), which a caller
// that measures against it again afterwards builds once (meshing/distance.h).
StatusOr<DeviationRestoreReport> restore_far_moves(SurfaceMesh& surface, const DistanceIndex& reference,
                                                   const std::vector<Vec3>& before,
                                                   const DeviationRestoreOptions& options);

}  // namespace labelmesh::meshing
