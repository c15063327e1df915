// Face-connectivity of voxel subsets of a 2x2x2 block (bit b = dx + 2 dy + 4 dz), shared by the
// extraction's node classes (extract_surface.cpp) and the contact resolution
// (contact_resolution.cpp). Internal to core.
#pragma once

#include <array>

namespace labelmesh::core::detail {

// connected[mask]: the voxels in `mask` form one face-connected set (connected[0] is false).
struct FaceConnectivityTable {
  std::array<bool, 256> connected{};
  FaceConnectivityTable() {
    for (int mask = 1; mask < 256; ++mask) {
      int first = 0;
      while (!(mask & (1 << first))) ++first;
      int reached = 1 << first, frontier = reached;
      while (frontier) {
        int next = 0;
        for (int b = 0; b < 8; ++b) {
          if (!(frontier & (1 << b))) continue;
          for (int axis = 0; axis < 3; ++axis) {
            const int n = b ^ (1 << axis);
            if ((mask & (1 << n)) && !(reached & (1 << n))) next |= 1 << n;
          }
        }
        reached |= next;
        frontier = next;
      }
      connected[mask] = reached == mask;
    }
  }
};

inline const FaceConnectivityTable& face_connectivity() {
  static const FaceConnectivityTable table;
  return table;
}

}  // namespace labelmesh::core::detail
