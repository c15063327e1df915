// The conformity predicate that checks TetGen's output and the sliver pass: two tets on either
// side of one interface triangle, and each way of breaking them.
#include "conformity.h"

#include <gtest/gtest.h>

#include <string>

namespace labelmesh::tetra {
namespace {

// A (label 1, below z = 0) and B (label 2, above) share the triangle 0-1-2 at z = 0; the surface
// holds it (normal +z, towards label 2) and the six outer triangles of the two tets.
struct TwoTets {
  TetMesh mesh;
  SurfaceMesh surface;
  TwoTets() {
    mesh.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.2, 0.2, -1}, {0.2, 0.2, 1}};
    mesh.tets = {{0, 2, 1, 3}, {0, 1, 2, 4}};  // both positive
    mesh.labels = {1, 2};
    surface.points = mesh.points;
    surface.triangles = {{0, 1, 2},                         // between 1 (behind) and 2 (in front)
                         {0, 3, 1}, {1, 3, 2}, {2, 3, 0},   // label 1's outside
                         {0, 1, 4}, {1, 2, 4}, {2, 0, 4}};  // label 2's outside
    surface.labels = {{1, 2}, {1, 0}, {1, 0}, {1, 0}, {2, 0}, {2, 0}, {2, 0}};
  }
};

double det(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double bx = b[0] - a[0], by = b[1] - a[1], bz = b[2] - a[2];
  const double cx = c[0] - a[0], cy = c[1] - a[1], cz = c[2] - a[2];
  const double dx = d[0] - a[0], dy = d[1] - a[1], dz = d[2] - a[2];
  return bx * (cy * dz - cz * dy) - by * (cx * dz - cz * dx) + bz * (cx * dy - cy * dx);
}

TEST(Conformity, TwoTetsAcrossAnInterfaceConform) {
  TwoTets t;
  // The fixture itself: positive tets, outer triangles facing away from their tet's far corner.
  for (const Tet& k : t.mesh.tets)
    EXPECT_GT(det(t.mesh.points[k[0]], t.mesh.points[k[1]], t.mesh.points[k[2]], t.mesh.points[k[3]]), 0);
  for (std::size_t s = 1; s < t.surface.triangles.size(); ++s) {
    const auto& tr = t.surface.triangles[s];
    const Tet& own = t.mesh.tets[s < 4 ? 0 : 1];
    std::int32_t apex = -1;
    for (std::int32_t v : own)
      if (v != tr[0] && v != tr[1] && v != tr[2]) apex = v;
    ASSERT_GE(apex, 0);
    EXPECT_LT(det(t.surface.points[tr[0]], t.surface.points[tr[1]], t.surface.points[tr[2]], t.mesh.points[apex]), 0) << s;
  }
  std::vector<std::array<std::int32_t, 3>> ids;
  EXPECT_EQ(internal::check_conformity(t.surface, t.mesh, &ids), "");
  ASSERT_EQ(ids.size(), t.surface.triangles.size());
  EXPECT_EQ(ids[0], (std::array<std::int32_t, 3>{0, 1, 2}));
  // Renumbered tet points are found by position.
  TwoTets r;
  r.mesh.points = {r.mesh.points[4], r.mesh.points[3], r.mesh.points[2], r.mesh.points[1], r.mesh.points[0]};
  r.mesh.tets = {{4, 2, 3, 1}, {4, 3, 2, 0}};
  EXPECT_EQ(internal::check_conformity(r.surface, r.mesh), "");
}

TEST(Conformity, EachWayOfBreakingItIsNamed) {
  {
    TwoTets t;  // one side missing: the interface triangle has one tet
    t.mesh.tets.pop_back();
    t.mesh.labels.pop_back();
    const std::string bad = internal::check_conformity(t.surface, t.mesh);
    EXPECT_NE(bad.find("has 1 tets, expected 2"), std::string::npos) << bad;
  }
  {
    TwoTets t;  // the labels swapped: label 2 behind the triangle
    t.mesh.labels = {2, 1};
    const std::string bad = internal::check_conformity(t.surface, t.mesh);
    EXPECT_NE(bad.find("has label 2, expected 1"), std::string::npos) << bad;
  }
  {
    TwoTets t;  // a 2-3 flip: the three tets around the edge 3-4 cover the same space, but the
                // interface triangle is no longer a face
    t.mesh.tets = {{3, 4, 0, 1}, {3, 4, 1, 2}, {3, 4, 2, 0}};
    for (Tet& k : t.mesh.tets)
      if (det(t.mesh.points[k[0]], t.mesh.points[k[1]], t.mesh.points[k[2]], t.mesh.points[k[3]]) < 0) std::swap(k[2], k[3]);
    t.mesh.labels = {1, 1, 1};
    const std::string bad = internal::check_conformity(t.surface, t.mesh);
    EXPECT_NE(bad.find("surface triangle 0 is not a tet face"), std::string::npos) << bad;
  }
  {
    TwoTets t;  // an inverted tet
    std::swap(t.mesh.tets[1][2], t.mesh.tets[1][3]);
    const std::string bad = internal::check_conformity(t.surface, t.mesh);
    EXPECT_NE(bad.find("tet 1 is not positively oriented"), std::string::npos) << bad;
  }
  {
    TwoTets t;  // a surface point that is no tet point
    t.surface.points[4][2] += 1e-12;
    const std::string bad = internal::check_conformity(t.surface, t.mesh);
    EXPECT_NE(bad.find("is not a tet vertex"), std::string::npos) << bad;
  }
  {
    TwoTets t;  // a tet in front of an outer triangle (background there)
    t.surface.labels[1] = {1, 2};
    const std::string bad = internal::check_conformity(t.surface, t.mesh);
    EXPECT_NE(bad.find("surface triangle 1 has 1 tets, expected 2"), std::string::npos) << bad;
  }
}

}  // namespace
}  // namespace labelmesh::tetra
