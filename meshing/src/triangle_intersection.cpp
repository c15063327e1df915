// The exact triangle-triangle predicate (declared in triangle_intersection.h).
#include "triangle_intersection.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <utility>

namespace labelmesh::meshing::detail {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Point2 = Kernel::Point_2;
using Segment = Kernel::Segment_3;
using CgalTriangle = Kernel::Triangle_3;

Point to_point(const Vec3& p) { return Point(p[0], p[1], p[2]); }

// Whether r and s lie strictly on the same side of the line pq, for coplanar p, q, r, s with
// p, q, r not collinear: the 2D orientations in a coordinate plane where pqr does not collapse.
// (CGAL::coplanar_orientation does the same but without static filters, which made it the
// bottleneck on raw voxel surfaces.)
bool same_side_coplanar(const Point& p, const Point& q, const Point& r, const Point& s) {
  for (const auto& [a, b] : {std::pair{0, 1}, std::pair{1, 2}, std::pair{0, 2}}) {
    const Point2 p2(p[a], p[b]), q2(q[a], q[b]);
    const CGAL::Orientation o_r = CGAL::orientation(p2, q2, Point2(r[a], r[b]));
    if (o_r == CGAL::COLLINEAR) continue;
    return CGAL::orientation(p2, q2, Point2(s[a], s[b])) == o_r;
  }
  return false;  // p, q, r collinear: excluded by the caller
}

// Exact 2D tests on closed sets with orientation predicates only (CGAL's 2D do_intersect builds
// lines with interval arithmetic, which is slower).
// q on the closed segment [p, r], given p, q, r collinear.
bool on_segment_2(const Point2& p, const Point2& q, const Point2& r) {
  return std::min(p.x(), r.x()) <= q.x() && q.x() <= std::max(p.x(), r.x()) &&
         std::min(p.y(), r.y()) <= q.y() && q.y() <= std::max(p.y(), r.y());
}

bool segments_intersect_2(const Point2& p1, const Point2& p2, const Point2& q1, const Point2& q2) {
  const CGAL::Orientation o1 = CGAL::orientation(p1, p2, q1);
  const CGAL::Orientation o2 = CGAL::orientation(p1, p2, q2);
  const CGAL::Orientation o3 = CGAL::orientation(q1, q2, p1);
  const CGAL::Orientation o4 = CGAL::orientation(q1, q2, p2);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == CGAL::COLLINEAR && on_segment_2(p1, q1, p2)) ||
         (o2 == CGAL::COLLINEAR && on_segment_2(p1, q2, p2)) ||
         (o3 == CGAL::COLLINEAR && on_segment_2(q1, p1, q2)) ||
         (o4 == CGAL::COLLINEAR && on_segment_2(q1, p2, q2));
}

// p in the closed triangle t (not degenerate).
bool in_triangle_2(const std::array<Point2, 3>& t, const Point2& p) {
  const CGAL::Orientation o = CGAL::orientation(t[0], t[1], t[2]);
  for (int e = 0; e < 3; ++e) {
    if (CGAL::orientation(t[e], t[(e + 1) % 3], p) == -o) return false;
  }
  return true;
}

bool segment_triangle_2(const Point2& s0, const Point2& s1, const std::array<Point2, 3>& t) {
  if (in_triangle_2(t, s0) || in_triangle_2(t, s1)) return true;
  for (int e = 0; e < 3; ++e) {
    if (segments_intersect_2(s0, s1, t[e], t[(e + 1) % 3])) return true;
  }
  return false;
}

bool triangles_intersect_2(const std::array<Point2, 3>& a, const std::array<Point2, 3>& b) {
  for (int k = 0; k < 3; ++k) {
    if (in_triangle_2(a, b[k]) || in_triangle_2(b, a[k])) return true;
  }
  for (int e = 0; e < 3; ++e) {
    for (int f = 0; f < 3; ++f) {
      if (segments_intersect_2(a[e], a[(e + 1) % 3], b[f], b[(f + 1) % 3])) return true;
    }
  }
  return false;
}


}  // namespace

SharedCorners shared_corners(const Triangle& ia, const std::array<Vec3, 3>& pa, const Triangle& ib,
                             const std::array<Vec3, 3>& pb) {
  SharedCorners s;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (ia[i] == ib[j] || pa[i] == pb[j]) {
        s.a[s.count] = i;
        s.b[s.count] = j;
        ++s.count;
        break;  // a corner of a matches at most one of b (b is not degenerate)
      }
    }
  }
  return s;
}

bool triangles_intersect(const std::array<Vec3, 3>& pa_in, const std::array<Vec3, 3>& pb_in,
                         const SharedCorners& sc) {
  const int shared = sc.count;
  const int* ia = sc.a;
  const int* ib = sc.b;
  const auto pa = [&](int i) { return to_point(pa_in[i]); };
  const auto pb = [&](int j) { return to_point(pb_in[j]); };
  if (shared >= 3) return true;
  if (shared == 2) {
    const Point p = pa(ia[0]), q = pa(ia[1]);
    const Point r = pa(3 - ia[0] - ia[1]);
    const Point s = pb(3 - ib[0] - ib[1]);
    return CGAL::coplanar(p, q, r, s) && same_side_coplanar(p, q, r, s);
  }
  // Coplanar triangles (common on raw voxel surfaces) are tested in 2D, in a coordinate plane
  // where they do not collapse: CGAL's 3D coplanar branches are not statically filtered.
  const Point a0 = pa(0), a1 = pa(1), a2 = pa(2);
  const Point b0 = pb(0), b1 = pb(1), b2 = pb(2);
  // Orientations of b's vertices to a's plane. A shared vertex is on it exactly (same position):
  // not computed, since an exact zero defeats CGAL's static filter and costs an exact evaluation.
  const int skip_b = shared == 1 ? ib[0] : -1, skip_a = shared == 1 ? ia[0] : -1;
  const auto orient = [](const Point& p, const Point& q, const Point& r, const Point& t, bool known_zero) {
    return known_zero ? CGAL::COPLANAR : CGAL::orientation(p, q, r, t);
  };
  const std::array<CGAL::Orientation, 3> ob{orient(a0, a1, a2, b0, skip_b == 0), orient(a0, a1, a2, b1, skip_b == 1),
                                            orient(a0, a1, a2, b2, skip_b == 2)};
  if (ob[0] == CGAL::COPLANAR && ob[1] == CGAL::COPLANAR && ob[2] == CGAL::COPLANAR) {
    int x = 0, y = 1;
    for (const auto& [c, d] : {std::pair{0, 1}, std::pair{1, 2}, std::pair{0, 2}}) {
      if (CGAL::orientation(Point2(a0[c], a0[d]), Point2(a1[c], a1[d]), Point2(a2[c], a2[d])) !=
          CGAL::COLLINEAR) {
        x = c;
        y = d;
        break;
      }
    }
    const auto flat = [&](const Point& p) { return Point2(p[x], p[y]); };
    const std::array<Point2, 3> ta2{flat(a0), flat(a1), flat(a2)};
    const std::array<Point2, 3> tb2{flat(b0), flat(b1), flat(b2)};
    if (shared == 1) {
      const int i = ia[0], j = ib[0];
      return segment_triangle_2(tb2[(j + 1) % 3], tb2[(j + 2) % 3], ta2) ||
             segment_triangle_2(ta2[(i + 1) % 3], ta2[(i + 2) % 3], tb2);
    }
    return triangles_intersect_2(ta2, tb2);
  }
  // Separation by a supporting plane (exact orientations, statically filtered, so much cheaper
  // than CGAL's do_intersect): when every vertex of one triangle that is not the shared one lies
  // strictly on one side of the other's plane, the triangles meet at most in the shared vertex (a
  // shared vertex has orientation 0 exactly: same position).
  const auto one_side = [&](const std::array<CGAL::Orientation, 3>& o, int skip) {
    CGAL::Orientation side = CGAL::COPLANAR;
    for (int k = 0; k < 3; ++k) {
      if (k == skip) continue;
      if (o[k] == CGAL::COPLANAR || (side != CGAL::COPLANAR && o[k] != side)) return false;
      side = o[k];
    }
    return true;
  };
  if (one_side(ob, skip_b)) return false;
  const std::array<CGAL::Orientation, 3> oa{orient(b0, b1, b2, a0, skip_a == 0), orient(b0, b1, b2, a1, skip_a == 1),
                                            orient(b0, b1, b2, a2, skip_a == 2)};
  if (one_side(oa, skip_a)) return false;
  const CgalTriangle tri_a(a0, a1, a2);
  const CgalTriangle tri_b(b0, b1, b2);
  if (shared == 1) {
    const int i = ia[0], j = ib[0];
    const Segment opp_a(pa((i + 1) % 3), pa((i + 2) % 3));
    const Segment opp_b(pb((j + 1) % 3), pb((j + 2) % 3));
    return CGAL::do_intersect(tri_a, opp_b) || CGAL::do_intersect(tri_b, opp_a);
  }
  return CGAL::do_intersect(tri_a, tri_b);
}

}  // namespace labelmesh::meshing::detail
