// Internal to tetra/: the sliver pass's own method (see sliver_insertion.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "labelmesh/core/types.h"

namespace labelmesh::tetra::internal {

struct InsertionOptions {
  double min_dihedral_deg = 15;   // a tet is bad below this ...
  double max_dihedral_deg = 160;  // ... or above this (degrees)
  int rounds = 3;                 // passes over the bad tets
  int batch = 64;                 // bad tets evaluated in parallel before they are applied in order
};

struct InsertionReport {
  std::int64_t replaced = 0;      // cavities re-tetrahedralized (= points added)
  std::int64_t attempts = 0;      // bad tets tried
  std::int64_t reevaluated = 0;   // of which evaluated again: an earlier one of their batch changed what they read
};

// Replaces bad tets of `mesh` in place: for each bad tet (worst first), a cavity (the tet and its
// neighbours across faces that are not surface faces, 1 or 2 rings, so all of the tet's label)
// is re-tetrahedralized as a star from one new point, placed by a pattern search that maximizes
// the worst dihedral angle of the new tets; kept only when that beats the worst of the cavity's
// old tets. The cavity's boundary, with every surface face on it, is unchanged: the surface stays
// and the label keeps its volume (up to rounding). `surface_faces`: the surface triangles as
// point ids of `mesh`. Points no tet uses any more are removed at the end. Tets are counted in
// 32 bits: a mesh of 2^31 - 1 tets or more is left as it is, and no cavity is replaced past that.
InsertionReport insert_steiner_points(TetMesh& mesh, const std::vector<std::array<std::int32_t, 3>>& surface_faces,
                                      const InsertionOptions& options);

}  // namespace labelmesh::tetra::internal
