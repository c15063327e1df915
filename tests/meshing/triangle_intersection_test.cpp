// The exact triangle-triangle predicate (meshing/src/triangle_intersection.h), and the
// simplifier's filtered test agreeing with it: both stages decide "intersecting" the same way.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "simplify/tri_tri.h"
#include "triangle_intersection.h"

namespace {

using labelmesh::Triangle;
using labelmesh::Vec3;
using labelmesh::meshing::detail::shared_corners;
using labelmesh::meshing::detail::triangles_intersect;
using Corners = std::array<Vec3, 3>;

bool intersect(const Triangle& ia, const Corners& pa, const Triangle& ib, const Corners& pb) {
  return triangles_intersect(pa, pb, shared_corners(ia, pa, ib, pb));
}

bool simplifier_says(const Triangle& ia, const Corners& pa, const Triangle& ib, const Corners& pb) {
  labelmesh::meshing::simplify_detail::TriGeo ga, gb;
  labelmesh::meshing::simplify_detail::make_geo(pa, ga);
  labelmesh::meshing::simplify_detail::make_geo(pb, gb);
  return labelmesh::meshing::simplify_detail::improper_intersection(ia, ga, ib, gb);
}

bool collinear(const Corners& p) {
  const Vec3 u{p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
  const Vec3 v{p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
  const Vec3 n{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  return n[0] == 0 && n[1] == 0 && n[2] == 0;  // exact for the small integers used below
}

TEST(TriangleIntersection, Cases) {
  const Corners a{Vec3{0, 0, 0}, Vec3{2, 0, 0}, Vec3{0, 2, 0}};
  const Triangle ia{0, 1, 2};
  // Disjoint, parallel planes.
  EXPECT_FALSE(intersect(ia, a, {3, 4, 5}, {Vec3{0, 0, 1}, Vec3{2, 0, 1}, Vec3{0, 2, 1}}));
  // One piercing the other.
  EXPECT_TRUE(intersect(ia, a, {3, 4, 5}, {Vec3{0.5, 0.5, -1}, Vec3{0.5, 0.5, 1}, Vec3{3, 3, 0.5}}));
  // Touching at a point that is not a shared corner: an intersection.
  EXPECT_TRUE(intersect(ia, a, {3, 4, 5}, {Vec3{0.5, 0.5, 0}, Vec3{0.5, 0.5, 1}, Vec3{1, 3, 1}}));
  // Coplanar, overlapping.
  EXPECT_TRUE(intersect(ia, a, {3, 4, 5}, {Vec3{0.5, 0.5, 0}, Vec3{3, 0.5, 0}, Vec3{0.5, 3, 0}}));
  // A shared edge, the other triangle folded up: fine; folded over onto the first: intersecting.
  EXPECT_FALSE(intersect(ia, a, {1, 2, 6}, {Vec3{2, 0, 0}, Vec3{0, 2, 0}, Vec3{2, 2, 1}}));
  EXPECT_TRUE(intersect(ia, a, {1, 2, 6}, {Vec3{2, 0, 0}, Vec3{0, 2, 0}, Vec3{0.2, 0.2, 0}}));
  EXPECT_FALSE(intersect(ia, a, {1, 2, 6}, {Vec3{2, 0, 0}, Vec3{0, 2, 0}, Vec3{2, 2, 0}}));
  // One shared corner: meeting only there is fine; an opposite edge through the other is not.
  EXPECT_FALSE(intersect(ia, a, {0, 7, 8}, {Vec3{0, 0, 0}, Vec3{-1, 0, 1}, Vec3{0, -1, 1}}));
  EXPECT_TRUE(intersect(ia, a, {0, 7, 8}, {Vec3{0, 0, 0}, Vec3{0.5, 0.5, -1}, Vec3{0.5, 0.5, 1}}));
  // Coplanar fan around a shared corner: apart, and overlapping.
  EXPECT_FALSE(intersect(ia, a, {0, 7, 8}, {Vec3{0, 0, 0}, Vec3{-2, 0, 0}, Vec3{0, -2, 0}}));
  EXPECT_TRUE(intersect(ia, a, {0, 7, 8}, {Vec3{0, 0, 0}, Vec3{1, 1, 0}, Vec3{2, 1, 0}}));
  // A duplicate triangle.
  EXPECT_TRUE(intersect(ia, a, {2, 0, 1}, {a[2], a[0], a[1]}));
}

// A corner at the same position counts as shared whatever its id, in both stages: a triangle
// that meets another only at such a corner does not intersect it.
TEST(TriangleIntersection, SamePositionIsShared) {
  const Corners a{Vec3{0, 0, 0}, Vec3{2, 0, 0}, Vec3{0, 2, 0}};
  const Corners b{Vec3{0, 0, 0}, Vec3{-1, 0, 1}, Vec3{0, -1, 1}};
  const auto s = shared_corners({0, 1, 2}, a, {9, 7, 8}, b);
  ASSERT_EQ(s.count, 1);
  EXPECT_EQ(s.a[0], 0);
  EXPECT_EQ(s.b[0], 0);
  EXPECT_FALSE(intersect({0, 1, 2}, a, {9, 7, 8}, b));
  EXPECT_FALSE(simplifier_says({0, 1, 2}, a, {9, 7, 8}, b));
  // The same two triangles with a corner moved off the shared one: they now touch at a point
  // that is not a corner of the second, which both call an intersection.
  const Corners c{Vec3{0.5, 0, 0}, Vec3{-1, 0, 1}, Vec3{0, -1, 1}};
  EXPECT_TRUE(intersect({0, 1, 2}, a, {9, 7, 8}, c));
  EXPECT_TRUE(simplifier_says({0, 1, 2}, a, {9, 7, 8}, c));
}

// The simplifier's double filters only ever skip the exact predicate where it would say "no":
// on random pairs of small-lattice triangles (many coplanar, touching and shared-corner cases),
// with shared corners by id and by position only, the two answers agree.
TEST(TriangleIntersection, SimplifierAgreesWithValidation) {
  std::mt19937 rng(20261225);
  std::uniform_int_distribution<int> coord(0, 3), coin(0, 3);
  auto lattice_point = [&] { return Vec3{double(coord(rng)), double(coord(rng)), double(coord(rng))}; };
  int compared = 0, intersecting = 0, with_shared = 0;
  for (int trial = 0; trial < 200000 && compared < 40000; ++trial) {
    Corners a{lattice_point(), lattice_point(), lattice_point()};
    Corners b{lattice_point(), lattice_point(), lattice_point()};
    Triangle ia{0, 1, 2}, ib{3, 4, 5};
    // Share corners: by id (and position) or by position only, in either order.
    const int share = coin(rng) % 3;
    for (int k = 0; k < share; ++k) {
      const int i = (trial + k) % 3, j = (trial / 3 + 2 * k) % 3;
      b[j] = a[i];
      if (coin(rng) < 2) ib[j] = ia[i];
    }
    // Without shared corners, a quarter of the time, shrink one triangle a little about a corner
    // so that exact contacts become near misses or shallow crossings.
    if (share == 0 && coin(rng) == 0) {
      for (int k = 1; k < 3; ++k)
        for (int d = 0; d < 3; ++d) b[k][d] = b[0][d] + (b[k][d] - b[0][d]) * 0.999;
    }
    if (collinear(a) || collinear(b)) continue;
    const bool exact = intersect(ia, a, ib, b);
    EXPECT_EQ(simplifier_says(ia, a, ib, b), exact) << "trial " << trial;
    ++compared;
    intersecting += exact;
    with_shared += shared_corners(ia, a, ib, b).count > 0;
  }
  EXPECT_GE(compared, 40000);
  // Both answers occur often, so the agreement says something.
  EXPECT_GT(intersecting, compared / 10);
  EXPECT_LT(intersecting, compared * 9 / 10);
  EXPECT_GT(with_shared, compared / 4);
}

}  // namespace
