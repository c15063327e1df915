// Replays a contact resolution's changes (core::resolve_contacts) on its input, checking each:
// the voxel had the label the change says, the new label differs, and one of the voxel's six face
// neighbours had it when the change was made. Shared by tests/core/contact_resolution_test.cpp and
// fuzz/fuzz_contacts.cpp.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "labelmesh/core/contact_resolution.h"

namespace labelmesh::testing {

// The volume after the changes; *error says which change failed (empty when none did).
inline LabelVolume replay_contact_changes(const LabelVolume& input, const std::vector<core::VoxelChange>& changes,
                                          std::string* error) {
  LabelVolume v = input;
  error->clear();
  for (std::size_t n = 0; n < changes.size(); ++n) {
    const auto& c = changes[n];
    const auto [i, j, k] = c.index;
    bool neighbour = false;
    for (int a = 0; a < 3; ++a)
      for (int s = -1; s <= 1; s += 2) {
        std::int64_t q[3] = {i, j, k};
        q[a] += s;
        neighbour = neighbour || v.at(q[0], q[1], q[2]) == c.to;
      }
    if (v.at(i, j, k) != c.from || c.from == c.to || !neighbour) {
      *error = "change " + std::to_string(n) + " at (" + std::to_string(i) + ", " + std::to_string(j) + ", " +
               std::to_string(k) + ")";
      return v;
    }
    v.labels[v.index(i, j, k)] = c.to;
  }
  return v;
}

}  // namespace labelmesh::testing
