// Small vector and box helpers shared by the simplifier's parts (meshing/src/simplify/).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "labelmesh/core/types.h"
#include "labelmesh/core/vec3.h"

namespace labelmesh::meshing::simplify_detail {

constexpr double kPi = 3.14159265358979323846;

enum Kind : std::uint8_t { kFree = 0, kCurve = 1, kFixed = 2 };

using core::cross;
using core::dot;
using core::norm;
using core::sub;
inline double norm1(const Vec3& a) { return std::abs(a[0]) + std::abs(a[1]) + std::abs(a[2]); }

// Cosine of the smallest angle of triangle (a, b, c) (1 for a degenerate one).
inline double min_angle_cos(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double la = dot(sub(b, c), sub(b, c)), lb = dot(sub(c, a), sub(c, a)),
               lc = dot(sub(a, b), sub(a, b));
  double opp = la, s1 = lb, s2 = lc;  // smallest angle is opposite the shortest edge
  if (lb < opp) { opp = lb; s1 = la; s2 = lc; }
  if (lc < opp) { opp = lc; s1 = la; s2 = lb; }
  const double den = 2 * std::sqrt(s1 * s2);
  if (den <= 0) return 1;
  return std::clamp((s1 + s2 - opp) / den, -1.0, 1.0);
}


struct Box {
  Vec3 lo, hi;
};
inline Box tri_box(const Vec3& a, const Vec3& b, const Vec3& c) {
  Box r;
  for (int i = 0; i < 3; ++i) {
    r.lo[i] = std::min({a[i], b[i], c[i]});
    r.hi[i] = std::max({a[i], b[i], c[i]});
  }
  return r;
}
inline bool overlap(const Box& a, const Box& b) {
  return a.lo[0] <= b.hi[0] && b.lo[0] <= a.hi[0] && a.lo[1] <= b.hi[1] && b.lo[1] <= a.hi[1] &&
         a.lo[2] <= b.hi[2] && b.lo[2] <= a.hi[2];
}
inline void merge(Box& a, const Box& b) {
  for (int i = 0; i < 3; ++i) {
    a.lo[i] = std::min(a.lo[i], b.lo[i]);
    a.hi[i] = std::max(a.hi[i], b.hi[i]);
  }
}

}  // namespace labelmesh::meshing::simplify_detail
