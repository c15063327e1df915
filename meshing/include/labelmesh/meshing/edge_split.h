// Splitting the edges of a labelled surface that are longer than its sizing allows: the
// refining half of remeshing to a target edge length (sizing.h). An edge is split at its
// mid-point in every triangle around it, so a junction curve is resampled once for all the
// patches that meet at it, and the surface's shape, volumes, label pairs and closed regions do
// not change at all (each new triangle lies in an old one).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"
#include "labelmesh/meshing/sizing.h"

namespace labelmesh::meshing {

struct EdgeSplitOptions {
  EdgeSizing sizing;
  // An edge is split when longer than this times its target (edge_target of its end points).
  double long_factor = kSizingLongFactor;
  // Rounds over the surface; each splits every long edge whose triangles no other split of the
  // round has touched, longest first.
  int max_rounds = 12;
};

struct EdgeSplitReport {
  std::int64_t splits = 0;
  int rounds = 0;
  std::int64_t long_edges_left = 0;  // edges still longer than long_factor x their target
};

// Splits long edges in place. New points get the node class of the edge they split: frozen
// when both ends are frozen, else J or DJ on a junction curve (an edge whose triangles carry
// two or more label pairs) and I or D inside a patch, by whether the background is among the
// labels around it. node_classes (if present) stay one per point.
// Errors: kInvalidArgument for out-of-range vertex ids, a triangle with a repeated vertex, arrays
// of the wrong size, a long_factor
// <= 1 or a sizing whose lengths are not positive; kInvalidInput past 2^31 - 1 points or triangles.
StatusOr<EdgeSplitReport> split_long_edges(SurfaceMesh& mesh, const EdgeSplitOptions& options);

// Splits each listed edge (pairs of vertex ids, in either order; duplicates and pairs that are
// not edges are ignored) at its mid-point in every triangle around it, with the node classes as
// above. The shape does not change. Returns the number of edges split. Errors as above.
StatusOr<std::int64_t> split_edges(SurfaceMesh& mesh, const std::vector<std::array<std::int32_t, 2>>& edges);

}  // namespace labelmesh::meshing
