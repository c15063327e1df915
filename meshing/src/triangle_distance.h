// Closest point of a triangle to a point, and the squared distance (Ericson, "Real-Time
// Collision Detection", 5.1.5, in doubles). One copy for the Hausdorff figure (distance.cpp),
// the agreement distances (agreement_distance.cpp) and the projection of relaxed vertices back
// onto the surface (patch_relaxation.cpp).
#pragma once

#include "labelmesh/core/types.h"

namespace labelmesh::meshing::detail {

inline Vec3 tsub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double tdot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// The point of triangle (a, b, c) closest to p, by the Voronoi regions of its features.
inline Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = tsub(b, a), ac = tsub(c, a), ap = tsub(p, a);
  auto at = [](const Vec3& base, const Vec3& d, double t) {
    return Vec3{base[0] + t * d[0], base[1] + t * d[1], base[2] + t * d[2]};
  };
  const double d1 = tdot(ab, ap), d2 = tdot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = tsub(p, b);
  const double d3 = tdot(ab, bp), d4 = tdot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return at(a, ab, d1 / (d1 - d3));
  const Vec3 cp = tsub(p, c);
  const double d5 = tdot(ab, cp), d6 = tdot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return at(a, ac, d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return at(b, tsub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double den = 1.0 / (va + vb + vc);
  const double v = vb * den, w = vc * den;
  return {a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w, a[2] + ab[2] * v + ac[2] * w};
}

// Squared distance from p to triangle (a, b, c).
inline double squared_distance_to_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e = tsub(p, closest_point_on_triangle(p, a, b, c));
  return tdot(e, e);
}

}  // namespace labelmesh::meshing::detail
