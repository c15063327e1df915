// Synthetic label volumes for tests: the hard cases of multi-label extraction, built in code.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>

#include "labelmesh/core/types.h"

namespace labelmesh::testing {

// A volume of dims nx x ny x nz with labels f(i, j, k), spacing and origin as given.
inline LabelVolume make_volume(std::int64_t nx, std::int64_t ny, std::int64_t nz,
                               const std::function<Label(std::int64_t, std::int64_t, std::int64_t)>& f,
                               Vec3 spacing = {1, 1, 1}, Vec3 origin = {0, 0, 0}) {
  LabelVolume v;
  v.dims = {nx, ny, nz};
  v.spacing = spacing;
  v.origin = origin;
  v.labels.resize(v.voxel_count());
  for (std::int64_t k = 0; k < nz; ++k)
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i) v.labels[v.index(i, j, k)] = f(i, j, k);
  return v;
}

// 8 labels (1..8) in one 2x2x2 cell, surrounded by background (4x4x4 image).
inline LabelVolume eight_labels_in_a_cell() {
  return make_volume(4, 4, 4, [](auto i, auto j, auto k) -> Label {
    if (i < 1 || i > 2 || j < 1 || j > 2 || k < 1 || k > 2) return 0;
    return static_cast<Label>(1 + (i - 1) + 2 * (j - 1) + 4 * (k - 1));
  });
}

// A 3D checkerboard of labels a and b filling the whole n^3 image (touches the border).
inline LabelVolume checkerboard(int n, Label a = 1, Label b = 2) {
  return make_volume(n, n, n, [=](auto i, auto j, auto k) { return ((i + j + k) % 2) ? a : b; });
}

// Two voxels of label 1 and 2 touching only along an edge, and a third (3) touching 1 only at a corner.
inline LabelVolume diagonal_contacts() {
  return make_volume(5, 5, 5, [](auto i, auto j, auto k) -> Label {
    if (i == 1 && j == 1 && k == 1) return 1;
    if (i == 2 && j == 2 && k == 1) return 2;  // edge contact with 1
    if (i == 2 && j == 2 && k == 2) return 2;
    if (i == 2 && j == 0 && k == 2) return 3;  // corner contact with 1 (2,0,2) vs (1,1,1)
    return 0;
  });
}

// A one-voxel-thin sheet (label 3) crossing a block split into labels 1 and 2.
inline LabelVolume thin_sheet(int n = 10) {
  return make_volume(n, n, n, [=](auto i, auto j, auto k) -> Label {
    if (i < 1 || j < 1 || k < 1 || i >= n - 1 || j >= n - 1 || k >= n - 1) return 0;
    if (k == n / 2) return 3;
    return i < n / 2 ? 1 : 2;
  });
}

// Nested shells: a ball (label 1) inside a one-voxel shell (label 2) inside a shell of label 3,
// with a background gap between 1 and 2 (a background cavity).
inline LabelVolume nested_shells(int n = 16) {
  const double c = (n - 1) / 2.0;
  return make_volume(n, n, n, [=](auto i, auto j, auto k) -> Label {
    const double r = std::sqrt((i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c));
    if (r < 2.5) return 1;
    if (r < 3.5) return 0;
    if (r < 4.5) return 2;
    if (r < 6.5) return 3;
    return 0;
  });
}

// A ball of radius r voxels, split into labels 1 and 2 by the plane k = centre.
inline LabelVolume split_ball(int n, double r) {
  const double c = (n - 1) / 2.0;
  return make_volume(n, n, n, [=](auto i, auto j, auto k) -> Label {
    const double d = std::sqrt((i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c));
    if (d > r) return 0;
    return k < c ? 1 : 2;
  });
}

}  // namespace labelmesh::testing
