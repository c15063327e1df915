// Internal to meshing: the one exact triangle-triangle predicate. The global self-intersection
// check and its local re-checks (self_intersections.cpp) and the simplifier's per-collapse check
// (simplify/tri_tri.cpp, which puts cheap double filters in front) both decide with it, so a
// surface the simplifier accepts is one validation accepts.
//
// "Shared" has one meaning for both: a corner of one triangle is shared with a corner of the
// other when their vertex ids are equal or their positions are (an exact comparison).
#pragma once

#include <array>

#include "labelmesh/core/types.h"

namespace labelmesh::meshing::detail {

// The corners two triangles share: corner a[k] of the first is corner b[k] of the second, for
// k < count.
struct SharedCorners {
  int count = 0;
  int a[3] = {0, 0, 0};
  int b[3] = {0, 0, 0};
};

// The shared corners of triangles (ids ia, positions pa) and (ib, pb). The second must not be
// degenerate (its corners are then at distinct positions, so a corner of the first matches at
// most one of them).
SharedCorners shared_corners(const Triangle& ia, const std::array<Vec3, 3>& pa, const Triangle& ib,
                             const std::array<Vec3, 3>& pb);

// Exact (CGAL Epick predicates): whether the closed, non-degenerate triangles pa and pb meet
// other than in the corners they share (`shared`, as shared_corners gives it):
//  - three shared corners (a duplicate triangle): intersecting;
//  - a shared edge pq with opposite corners r and s: intersecting only if p, q, r, s are coplanar
//    and r, s lie on the same side of pq (a fold-over); otherwise the two planes meet only along
//    pq, which both triangles contain entirely;
//  - one shared corner v: intersecting if the edge opposite v in either triangle meets the other
//    triangle (the intersection of two triangles sharing v is convex and contains v, so if it is
//    more than v its far boundary lies on an opposite edge);
//  - nothing shared: the triangles meet at all.
// Coplanar pairs take the same cases in 2D (projected on a coordinate plane where they keep their
// area), exact too and much faster than CGAL's 3D coplanar branches; pairs with one triangle
// strictly on one side of the other's plane (exact orientations) are told apart before CGAL's
// do_intersect.
bool triangles_intersect(const std::array<Vec3, 3>& pa, const std::array<Vec3, 3>& pb, const SharedCorners& shared);

}  // namespace labelmesh::meshing::detail
