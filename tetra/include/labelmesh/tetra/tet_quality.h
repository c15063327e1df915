// Quality measures of a labelled tet mesh: counts and volumes per label, dihedral angles,
// radius-edge ratio, inverted tets.
#pragma once

#include <cstdint>
#include <map>

#include "labelmesh/core/types.h"

namespace labelmesh::tetra {

struct TetMeasures {
  std::int64_t tets = 0;
  std::map<Label, std::int64_t> count_per_label;
  std::map<Label, double> volume_per_label;  // mm^3, signed volumes summed
  // Over all tets with positive volume (0 when there is none):
  double min_dihedral_deg = 0, max_dihedral_deg = 0;  // degrees
  double max_radius_edge = 0;  // circumradius / shortest edge; 0.612 for a regular tet
  std::int64_t inverted = 0;   // tets with non-positive volume
};

TetMeasures measure_tets(const TetMesh& tets);

}  // namespace labelmesh::tetra
