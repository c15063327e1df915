// Garland-Heckbert quadric error metric (SIGGRAPH 1997): a symmetric 3x3 form plus linear and
// constant terms, its minimiser and its minimiser on a segment.
#pragma once

#include <algorithm>
#include <cmath>

#include "geometry.h"

namespace labelmesh::meshing::simplify_detail {

// Symmetric quadric Q(p) = p^T A p + 2 b.p + c.
struct Quadric {
  double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0, b0 = 0, b1 = 0, b2 = 0, c = 0;
  void add_plane(const Vec3& n, double d, double w) {  // plane n.p + d = 0, |n| = 1
    a00 += w * n[0] * n[0]; a01 += w * n[0] * n[1]; a02 += w * n[0] * n[2];
    a11 += w * n[1] * n[1]; a12 += w * n[1] * n[2]; a22 += w * n[2] * n[2];
    b0 += w * d * n[0]; b1 += w * d * n[1]; b2 += w * d * n[2];
    c += w * d * d;
  }
  Quadric& operator+=(const Quadric& q) {
    a00 += q.a00; a01 += q.a01; a02 += q.a02; a11 += q.a11; a12 += q.a12; a22 += q.a22;
    b0 += q.b0; b1 += q.b1; b2 += q.b2; c += q.c;
    return *this;
  }
  Vec3 apply_a(const Vec3& p) const {
    return {a00 * p[0] + a01 * p[1] + a02 * p[2], a01 * p[0] + a11 * p[1] + a12 * p[2],
            a02 * p[0] + a12 * p[1] + a22 * p[2]};
  }
  double eval(const Vec3& p) const {
    const Vec3 ap = apply_a(p);
    return dot(p, ap) + 2 * (b0 * p[0] + b1 * p[1] + b2 * p[2]) + c;
  }
  // Minimiser of Q; false when A is (nearly) singular.
  bool optimum(Vec3& p) const {
    const double c00 = a11 * a22 - a12 * a12, c01 = a02 * a12 - a01 * a22,
                 c02 = a01 * a12 - a02 * a11;
    const double det = a00 * c00 + a01 * c01 + a02 * c02;
    const double tr = a00 + a11 + a22;
    if (!(tr > 0) || std::abs(det) <= 1e-7 * tr * tr * tr) return false;
    const double c11 = a00 * a22 - a02 * a02, c12 = a01 * a02 - a00 * a12,
                 c22 = a00 * a11 - a01 * a01;
    const double inv = -1.0 / det;
    p = {inv * (c00 * b0 + c01 * b1 + c02 * b2), inv * (c01 * b0 + c11 * b1 + c12 * b2),
         inv * (c02 * b0 + c12 * b1 + c22 * b2)};
    return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
  }
  // Minimiser of Q on the segment [a, b].
  Vec3 segment_minimum(const Vec3& a, const Vec3& b) const {
    const Vec3 d = sub(b, a);
    const Vec3 g = apply_a(a);
    const double slope = dot(g, d) + b0 * d[0] + b1 * d[1] + b2 * d[2];
    const double curv = dot(d, apply_a(d));
    double t;
    if (curv > 1e-300) {
      t = std::clamp(-slope / curv, 0.0, 1.0);
    } else {
      t = slope > 0 ? 0.0 : (slope < 0 ? 1.0 : 0.5);
    }
    return {a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]};
  }
};

}  // namespace labelmesh::meshing::simplify_detail
