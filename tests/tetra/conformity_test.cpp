// The conformity predicate that checks TetGen's output and the sliver pass: two tets on either
// side of one interface triangle, and each way of breaking them.
#include "conformity.h"

#include <gtest/gtest.h>

#include <string>

#include "labelmesh/core/parallel.h"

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


// A unit cube (label 1) cut into 12 tets from its centre, an inner point: every tet has three
// surface corners, and only the face opposite the centre is a surface triangle. Copies along x,
// enough for several of the check's parallel chunks (32,768 tets each).
struct CubeRow {
  TetMesh mesh;
  SurfaceMesh surface;
  explicit CubeRow(int cubes) {
    for (int c = 0; c < cubes; ++c) {
      const auto base = static_cast<std::int32_t>(mesh.points.size());
      for (int i = 0; i < 8; ++i) mesh.points.push_back({double(c) * 2 + (i & 1), double((i >> 1) & 1), double((i >> 2) & 1)});
      mesh.points.push_back({double(c) * 2 + 0.5, 0.5, 0.5});
      // The six sides, two triangles each, facing out.
      const int sides[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
      for (const auto& q : sides)
        for (const auto& tri : {std::array<int, 3>{q[0], q[1], q[2]}, std::array<int, 3>{q[0], q[2], q[3]}}) {
          const Triangle t{base + tri[0], base + tri[1], base + tri[2]};
          surface.triangles.push_back(t);
          surface.labels.push_back({1, 0});
          Tet k{t[0], t[2], t[1], base + 8};  // the centre behind the outward triangle: positive
          mesh.tets.push_back(k);
          mesh.labels.push_back(1);
        }
    }
    surface.points = mesh.points;
  }
};

TEST(Conformity, InnerPointsAndManyChunksGiveTheSerialAnswerForAnyThreadCount) {
  CubeRow row(6000);  // 72,000 tets: three chunks
  ASSERT_EQ(row.mesh.tets.size(), 72000u);
  for (const Tet& k : row.mesh.tets)
    ASSERT_GT(det(row.mesh.points[k[0]], row.mesh.points[k[1]], row.mesh.points[k[2]], row.mesh.points[k[3]]), 0);
  for (int threads : {1, 2, 5}) {
    std::string ok = "unset";
    core::with_threads(threads, [&] { ok = internal::check_conformity(row.surface, row.mesh); });
    EXPECT_EQ(ok, "") << threads;
    // Inverted tets in the third chunk and in the second: the first of them is named.
    CubeRow bad = row;
    std::swap(bad.mesh.tets[70001][2], bad.mesh.tets[70001][3]);
    std::swap(bad.mesh.tets[40000][2], bad.mesh.tets[40000][3]);
    std::string msg;
    core::with_threads(threads, [&] { msg = internal::check_conformity(bad.surface, bad.mesh); });
    EXPECT_EQ(msg, "tet 40000 is not positively oriented") << threads;
    // A tet taken away in the last chunk: its surface triangle is named.
    CubeRow gap = row;
    gap.mesh.tets.erase(gap.mesh.tets.begin() + 71000);
    gap.mesh.labels.erase(gap.mesh.labels.begin() + 71000);
    core::with_threads(threads, [&] { msg = internal::check_conformity(gap.surface, gap.mesh); });
    EXPECT_EQ(msg, "surface triangle 71000 is not a tet face") << threads;
  }
}

}  // namespace
}  // namespace labelmesh::tetra
