// Validation of a labelled, possibly non-manifold triangle surface: self-intersections (exact
// predicates), degenerate triangles and open edges per label.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <vector>

#include "labelmesh/core/types.h"

namespace labelmesh::meshing {

struct ValidateOptions {
  // Worker threads; 0 = all hardware threads. The result is identical for any count.
  int threads = 0;
  // How many intersecting pairs to list in ValidationReport::intersecting_pairs (the smallest,
  // in sorted order); all pairs are still counted. 0 lists none.
  std::size_t max_reported_pairs = 100;
  // Run the global self-intersection test. Callers that know the surface is intersection-free
  // (the raw extracted surface lies on the voxel lattice; the simplifier guards every collapse
  // with an exact local test; repair re-checks locally) may turn it off: the other checks still
  // run, and ValidationReport::self_intersections_checked says it was skipped.
  bool check_self_intersections = true;
};

struct ValidationReport {
  bool self_intersections_checked = true;  // false: ValidateOptions::check_self_intersections off
  std::int64_t self_intersecting_pairs = 0;                     // count of all pairs
  std::vector<std::array<std::int32_t, 2>> intersecting_pairs;  // first max_reported_pairs, sorted
  std::vector<std::int32_t> intersecting_triangles;  // every triangle in any pair, sorted unique
  std::int64_t degenerate_triangles = 0;
  std::vector<std::int32_t> degenerate;                // ids of all degenerate triangles, ascending
  std::map<Label, std::int64_t> open_edges_per_label;  // as core::open_edges_per_label
  // Non-manifold edges whose triangles are folded out of label order (see wedge_order.h).
  std::vector<std::array<std::int32_t, 2>> wedge_violations;

  // No self-intersection, no degenerate triangle, no open edge for any label, no wedge violation.
  bool ok() const;
};

// Runs every check below plus core::open_edges_per_label. mesh.labels must hold one pair per
// triangle; if it does not, open_edges_per_label is {0: triangle count} (so ok() is false).
ValidationReport validate_surface(const SurfaceMesh& mesh, const ValidateOptions& options = {});

// Pairs {i, j} (i < j, sorted ascending) of triangles that intersect other than in their shared
// vertices or shared edge. Touching only at a shared vertex / along a shared edge is not an
// intersection; sharing a vertex or edge and otherwise overlapping (a coplanar fold-over, an edge
// of one piercing the other) is. Vertices at identical positions count as shared even when
// their ids differ. Exact predicates. Degenerate triangles (see find_degenerate_triangles) are
// skipped here: they are reported separately. threads: 0 = all hardware threads; the result does
// not depend on it.
std::vector<std::array<std::int32_t, 2>> find_self_intersections(const SurfaceMesh& mesh,
                                                                 int threads = 0);

// Same, but only the pairs with at least one triangle in `subset` (triangle ids, any order,
// duplicates allowed): for local re-checks after moving a few vertices.
std::vector<std::array<std::int32_t, 2>> find_self_intersections_among(
    const SurfaceMesh& mesh, std::span<const std::int32_t> subset, int threads = 0);

// Ids (ascending) of triangles that are degenerate: a repeated vertex id, a vertex id out of
// range, or three exactly collinear points.
std::vector<std::int32_t> find_degenerate_triangles(const SurfaceMesh& mesh);

}  // namespace labelmesh::meshing
