#include "labelmesh/tetra/encroached_edges.h"

#include <gtest/gtest.h>

#include "labelmesh/tetra/tet_quality.h"

namespace labelmesh::tetra {
namespace {

// A flat tet on surface triangle (a, b, c): its fourth vertex d lies just off the plane, beside
// edge ab, and sees ab at more than 90 degrees (but bc and ca at less). A regular tet elsewhere,
// with its own surface triangle, is fine. The tet points are numbered differently from the
// surface's (they are matched by position).
TEST(EncroachedEdges, FindsTheSurfaceEdgeAFlatTetsVertexSees) {
  SurfaceMesh s;
  s.points = {{0, 0, 0}, {2, 0, 0}, {1, 2, 0}, {10, 0, 0}, {12, 0, 0}, {11, 1.7320508075688772, 0}};
  s.triangles = {{0, 1, 2}, {3, 4, 5}};
  s.labels = {{1, 0}, {1, 0}};
  const Vec3 d{1, -0.3, -0.05};
  const Vec3 apex{11, 0.5773502691896257, -1.6329931618554521};
  TetMesh t;
  t.points = {d, s.points[2], s.points[1], s.points[0], apex, s.points[5], s.points[4], s.points[3]};
  // Orient both positively.
  auto positive = [&](Tet v) {
    const Vec3 &a = t.points[v[0]], &b = t.points[v[1]], &c = t.points[v[2]], &e = t.points[v[3]];
    const Vec3 u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w{c[0] - a[0], c[1] - a[1], c[2] - a[2]},
        z{e[0] - a[0], e[1] - a[1], e[2] - a[2]};
    const double det = u[0] * (w[1] * z[2] - w[2] * z[1]) - u[1] * (w[0] * z[2] - w[2] * z[0]) +
                       u[2] * (w[0] * z[1] - w[1] * z[0]);
    if (det < 0) std::swap(v[0], v[1]);
    return v;
  };
  t.tets = {positive({3, 2, 1, 0}), positive({7, 6, 5, 4})};
  t.labels = {1, 1};
  const TetShape flat = tet_shape(t.points[t.tets[0][0]], t.points[t.tets[0][1]], t.points[t.tets[0][2]], t.points[t.tets[0][3]]);
  const TetShape good = tet_shape(t.points[t.tets[1][0]], t.points[t.tets[1][1]], t.points[t.tets[1][2]], t.points[t.tets[1][3]]);
  ASSERT_LT(flat.min_dihedral_deg, 10);
  ASSERT_GT(good.min_dihedral_deg, 60);
  const auto edges = encroached_edges_of_bad_tets(s, t, 10, 165);
  ASSERT_EQ(edges.size(), 1u);
  EXPECT_EQ(edges[0], (std::array<std::int32_t, 2>{0, 1}));
  // Bounds the flat tet meets: nothing to split.
  EXPECT_TRUE(encroached_edges_of_bad_tets(s, t, flat.min_dihedral_deg / 2, 179.9).empty());
  // The vertex moved over the triangle's middle sees all three edges at more than 90 degrees.
  t.points[0] = {1, 0.6, -0.05};
  t.tets[0] = positive({3, 2, 1, 0});
  EXPECT_EQ(encroached_edges_of_bad_tets(s, t, 10, 165).size(), 3u);
}

}  // namespace
}  // namespace labelmesh::tetra
