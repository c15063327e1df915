// The simplifier's triangle-triangle test: cheap double-precision separation filters in front of
// the exact predicate that validation uses too (../triangle_intersection.h), with its meaning of
// "shared": the same vertex id or the same position.
#pragma once

#include <array>

#include "geometry.h"

namespace labelmesh::meshing::simplify_detail {

// A triangle's positions with what the separation filters need, computed once per query: the
// (unnormalised) normal, and per edge e = (p[e], p[e+1]) the normal m[e] of the plane through the
// edge perpendicular to the triangle, oriented away from the opposite vertex (ow[e] = m[e].(p[e+2]
// - p[e]) <= 0; near 0 for a degenerate triangle). Lengths are L1 norms, which bound the
// Euclidean ones from above: the filters' margins only grow (no square roots needed).
struct TriGeo {
  std::array<Vec3, 3> p;
  Box box;
  Vec3 n;
  double nlen;
  Vec3 m[3];
  double mlen[3], ow[3];
};

// Fills g for the triangle with positions p.
void make_geo(const std::array<Vec3, 3>& p, TriGeo& g);

// True when triangles a and b (vertex ids and geometry) intersect other than in the corners or
// the edge they share (same id or same position). Both must be non-degenerate.
bool improper_intersection(const Triangle& ia, const TriGeo& ga, const Triangle& ib, const TriGeo& gb);

// Exactly collinear points (CGAL::collinear).
bool exactly_collinear(const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace labelmesh::meshing::simplify_detail
