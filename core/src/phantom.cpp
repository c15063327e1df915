// The built-in liver phantom: an ellipsoid-like solid, tapered along x like a liver's left lobe,
// split into 8 "Couinaud-like" segments by three tilted planes through a point near its centre,
// with a curved tube ("vessel", label 9) crossing several segments. All arithmetic is on the
// voxel centres in normalised coordinates, so the phantom is the same shape at every size.
#include "labelmesh/core/phantom.h"

#include <algorithm>
#include <cmath>

namespace labelmesh::core {

LabelVolume make_liver_phantom(int size) {
  size = std::max(size, 8);
  LabelVolume v;
  v.dims = {size, size, size};
  const double h = 200.0 / size;
  v.spacing = {h, h, h};
  v.origin = {-100.0 + h / 2, -100.0 + h / 2, -100.0 + h / 2};
  v.labels.assign(v.voxel_count(), 0);
  // Three plane normals, none axis-aligned, through a centre slightly off the middle.
  const double n[3][3] = {{0.94, 0.30, 0.16}, {-0.22, 0.91, 0.35}, {0.18, -0.33, 0.93}};
  const double c[3] = {0.03, -0.02, 0.01};
  for (int k = 0; k < size; ++k) {
    for (int j = 0; j < size; ++j) {
      for (int i = 0; i < size; ++i) {
        const double x = (i + 0.5) / size - 0.5, y = (j + 0.5) / size - 0.5, z = (k + 0.5) / size - 0.5;
        // Tapered ellipsoid: thinner in y and z towards +x.
        const double taper = 1.0 - 0.45 * (x + 0.5);
        const double a = 0.44, b = 0.30 * taper, cz = 0.24 * taper;
        const double f = (x / a) * (x / a) + (y / b) * (y / b) + ((z - 0.05 * x) / cz) * ((z - 0.05 * x) / cz);
        if (f > 1.0) continue;
        // Vessel: a tube around a curve running roughly along x through the centre.
        const double py = 0.06 * std::sin(6.0 * x), pz = -0.03 + 0.05 * std::cos(5.0 * x);
        const double r = std::hypot(y - py, z - pz);
        Label label;
        if (r < 0.035 && std::abs(x) < 0.36) {
          label = 9;
        } else {
          int bits = 0;
          for (int p = 0; p < 3; ++p) {
            const double d = n[p][0] * (x - c[0]) + n[p][1] * (y - c[1]) + n[p][2] * (z - c[2]);
            if (d > 0) bits |= 1 << p;
          }
          label = bits + 1;
        }
        v.labels[v.index(i, j, k)] = label;
      }
    }
  }
  return v;
}

}  // namespace labelmesh::core
