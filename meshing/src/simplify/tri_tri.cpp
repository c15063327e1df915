// The simplifier's triangle-triangle test (declared in tri_tri.h): double filters in front of
// the exact predicate every stage uses (triangle_intersection.h).
#include "tri_tri.h"

#include "../triangle_intersection.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>

namespace labelmesh::meshing::simplify_detail {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = K::Point_3;
}  // namespace

static Point3 pt(const Vec3& p) { return Point3(p[0], p[1], p[2]); }

void make_geo(const std::array<Vec3, 3>& p, TriGeo& g) {
  g.p = p;
  g.box = tri_box(p[0], p[1], p[2]);
  g.n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
  g.nlen = norm1(g.n);
  for (int e = 0; e < 3; ++e) {
    const Vec3 d = sub(p[(e + 1) % 3], p[e]), w = sub(p[(e + 2) % 3], p[e]);
    Vec3 m = cross(d, g.n);
    double ow = dot(m, w);
    if (ow > 0) {
      m = {-m[0], -m[1], -m[2]};
      ow = -ow;
    }
    g.m[e] = m;
    g.mlen[e] = norm1(m);
    g.ow[e] = ow;
  }
}

// True when the points q (n of them) lie strictly on one side of the plane of triangle g, with a
// margin far above round-off (scale bounds every distance between the points involved): then
// nothing of them can touch that triangle.
static inline bool strictly_one_side(const TriGeo& g, const Vec3* q, int n, double scale) {
  if (!(g.nlen > 0)) return false;
  const double margin = 1e-9 * g.nlen * scale;
  int pos = 0, neg = 0;
  for (int i = 0; i < n; ++i) {
    const double d = dot(g.n, sub(q[i], g.p[0]));
    pos += d > margin;
    neg += d < -margin;
  }
  return pos == n || neg == n;
}

// For edge e of triangle g: true when every point q lies strictly on the side of the plane
// through the edge (perpendicular to g) away from g's opposite vertex. s is a point of the edge.
static inline bool edge_plane_separates(const TriGeo& g, int e, const Vec3& s, const Vec3* q, int n,
                                 double scale) {
  const double margin = 1e-9 * g.mlen[e] * scale;
  if (!(g.ow[e] < -margin)) return false;  // degenerate triangle
  for (int i = 0; i < n; ++i) {
    if (!(dot(g.m[e], sub(q[i], s)) > margin)) return false;
  }
  return true;
}

bool improper_intersection(const Triangle& ia, const TriGeo& ga, const Triangle& ib,
                           const TriGeo& gb) {
  const std::array<Vec3, 3>& pa = ga.p;
  const std::array<Vec3, 3>& pb = gb.p;
  const detail::SharedCorners shared_corners = detail::shared_corners(ia, pa, ib, pb);
  const int shared = shared_corners.count;
  const int* sa = shared_corners.a;
  const int* sb = shared_corners.b;
  if (shared >= 3) return true;  // duplicate triangle
  // Cheap conservative separations in doubles with a margin far above round-off; the exact
  // predicates below only run when none applies. The scale, the L1 diagonal of both boxes,
  // bounds every distance between their points.
  double scale = 0;
  for (int i = 0; i < 3; ++i) {
    scale += std::max(ga.box.hi[i], gb.box.hi[i]) - std::min(ga.box.lo[i], gb.box.lo[i]);
  }
  if (shared == 0) {
    if (strictly_one_side(ga, pb.data(), 3, scale) || strictly_one_side(gb, pa.data(), 3, scale)) {
      return false;
    }
    for (int i = 0; i < 3; ++i) {  // in-plane separation of (nearly) coplanar triangles
      if (edge_plane_separates(ga, i, pa[i], pb.data(), 3, scale) ||
          edge_plane_separates(gb, i, pb[i], pa.data(), 3, scale)) {
        return false;
      }
    }
  }
  if (shared == 1) {
    // A plane through the shared vertex with one triangle on one side and the other triangle's
    // other vertices strictly on the other: the plane of either triangle, or a plane through an
    // edge at the shared vertex, perpendicular to its triangle (separates coplanar fans).
    const int i = sa[0], j = sb[0];
    const Vec3 qa[2] = {pa[(i + 1) % 3], pa[(i + 2) % 3]};
    const Vec3 qb[2] = {pb[(j + 1) % 3], pb[(j + 2) % 3]};
    if (strictly_one_side(gb, qa, 2, scale) || strictly_one_side(ga, qb, 2, scale)) return false;
    if (edge_plane_separates(ga, i, pa[i], qb, 2, scale) ||
        edge_plane_separates(ga, (i + 2) % 3, pa[i], qb, 2, scale) ||
        edge_plane_separates(gb, j, pb[j], qa, 2, scale) ||
        edge_plane_separates(gb, (j + 2) % 3, pb[j], qa, 2, scale)) {
      return false;
    }
  }
  if (shared == 2) {
    const Vec3 qb[1] = {pb[3 - sb[0] - sb[1]]};
    if (strictly_one_side(ga, qb, 1, scale)) return false;
    const int e = (sa[0] + 1) % 3 == sa[1] ? sa[0] : sa[1];
    if (edge_plane_separates(ga, e, pa[sa[0]], qb, 1, scale)) return false;
  }
  return detail::triangles_intersect(pa, pb, shared_corners);
}

bool exactly_collinear(const Vec3& a, const Vec3& b, const Vec3& c) { return CGAL::collinear(pt(a), pt(b), pt(c)); }

}  // namespace labelmesh::meshing::simplify_detail
