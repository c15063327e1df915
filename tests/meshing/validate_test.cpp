// Tests of the surface validation: exact self-intersections on hand-made cases, closed and broken
// boxes, spheres, thread-count independence, and raw extracted surfaces.
#include "labelmesh/meshing/validate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/phantom.h"
#include "meshing/validate_fixtures.h"

namespace labelmesh::meshing {
namespace {

using testing::append;
using testing::make_box;
using testing::make_mesh;
using testing::make_sphere;
using Pair = std::array<std::int32_t, 2>;

TEST(SelfIntersections, CrossingTrianglesIntersect) {
  // A horizontal triangle and a vertical one through its middle.
  auto mesh = make_mesh({{0, 0, 0}, {4, 0, 0}, {0, 4, 0}, {1, 1, -1}, {1, 1, 1}, {3, 3, 0.5}},
                        {{0, 1, 2}, {3, 4, 5}});
  EXPECT_EQ(find_self_intersections(mesh), (std::vector<Pair>{{0, 1}}));
  // Lift the second one above the first: no intersection.
  for (int v = 3; v < 6; ++v) mesh.points[v][2] += 2.0;
  EXPECT_TRUE(find_self_intersections(mesh).empty());
}

TEST(SelfIntersections, SharedEdgeWithoutOverlapIsFine) {
  // Coplanar, on opposite sides of the shared edge 0-1.
  auto flat = make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.5, -1, 0}}, {{0, 1, 2}, {1, 0, 3}});
  EXPECT_TRUE(find_self_intersections(flat).empty());
  // A hinge: not coplanar.
  auto hinge = make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.5, 0.3, 1}}, {{0, 1, 2}, {1, 0, 3}});
  EXPECT_TRUE(find_self_intersections(hinge).empty());
}

TEST(SelfIntersections, CoplanarFoldOverIntersects) {
  // Both triangles on the same side of their shared edge 0-1, in one plane.
  auto mesh = make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.6, 0.3, 0}}, {{0, 1, 2}, {1, 0, 3}});
  EXPECT_EQ(find_self_intersections(mesh), (std::vector<Pair>{{0, 1}}));
  // Tilt the fourth point slightly out of the plane: only the shared edge is common.
  mesh.points[3][2] = 1e-9;
  EXPECT_TRUE(find_self_intersections(mesh).empty());
}

TEST(SelfIntersections, SharedVertexWithPiercingEdgeIntersects) {
  // Triangle 1 shares vertex 0; its opposite edge 3-4 passes through triangle 0 at (0.75, 0.75, 0).
  auto mesh = make_mesh({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {1, 0.5, -1}, {0.5, 1, 1}},
                        {{0, 1, 2}, {0, 3, 4}});
  EXPECT_EQ(find_self_intersections(mesh), (std::vector<Pair>{{0, 1}}));
  // Both far vertices above the plane: touching only at the shared vertex.
  mesh.points[3][2] = 1.0;
  EXPECT_TRUE(find_self_intersections(mesh).empty());
  // Coplanar wedges that overlap, sharing only vertex 0.
  auto wedges =
      make_mesh({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {2, 0.2, 0}, {1, 2, 0}}, {{0, 1, 2}, {0, 3, 4}});
  EXPECT_EQ(find_self_intersections(wedges), (std::vector<Pair>{{0, 1}}));
  // Coplanar wedges that do not overlap.
  auto apart =
      make_mesh({{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 2, 0}, {0, 2, 0}}, {{0, 1, 2}, {0, 3, 4}});
  EXPECT_TRUE(find_self_intersections(apart).empty());
}

TEST(SelfIntersections, NonManifoldFanOnOneEdgeIsFine) {
  // Four triangles around the edge 0-1 (the z axis), in four different half-planes.
  auto mesh =
      make_mesh({{0, 0, 0}, {0, 0, 1}, {1, 0, 0.5}, {0, 1, 0.5}, {-1, 0, 0.5}, {0.3, -1, 0.5}},
                {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}, {1, 0, 5}});
  EXPECT_TRUE(find_self_intersections(mesh).empty());
  // A fifth one folded onto the first (same half-plane) does intersect it.
  mesh.points.push_back({0.5, 0, 0.5});
  mesh.triangles.push_back({1, 0, 6});
  mesh.labels.push_back({2, 0});
  EXPECT_EQ(find_self_intersections(mesh), (std::vector<Pair>{{0, 4}}));
}

TEST(SelfIntersections, CoincidentPositionsCountAsShared) {
  // Same geometry as SharedEdgeWithoutOverlap and CoplanarFoldOver, but the second triangle has
  // its own copies of the shared vertices.
  auto flat = make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 0}, {0.5, -1, 0}},
                        {{0, 1, 2}, {3, 4, 5}});
  EXPECT_TRUE(find_self_intersections(flat).empty());
  auto fold = flat;
  fold.points[5] = {0.6, 0.3, 0};
  EXPECT_EQ(find_self_intersections(fold), (std::vector<Pair>{{0, 1}}));
  // Touching at one coincident corner only.
  auto corner = make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}, {-1, 0, 0.2}, {0, -1, 0.7}},
                          {{0, 1, 2}, {3, 4, 5}});
  EXPECT_TRUE(find_self_intersections(corner).empty());
  // A vertex of one triangle touching the inside of another is an intersection.
  auto touch =
      make_mesh({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0.5, 0.5, 0}, {0.5, 0.5, 1}, {1, 0.2, 1}},
                {{0, 1, 2}, {3, 4, 5}});
  EXPECT_EQ(find_self_intersections(touch), (std::vector<Pair>{{0, 1}}));
}

TEST(SelfIntersections, DuplicateTriangleIntersects) {
  auto mesh = make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 1}});
  EXPECT_EQ(find_self_intersections(mesh), (std::vector<Pair>{{0, 1}}));
}

TEST(Validate, DegenerateTrianglesAreReported) {
  auto mesh = make_box({0, 0, 0}, {1, 1, 1});
  mesh.points.push_back({0.5, 0.5, 0.5});
  mesh.points.push_back({0.25, 0.25, 0.25});
  const auto n = static_cast<std::int32_t>(mesh.points.size());
  mesh.triangles.push_back({0, n - 2, 7});          // collinear: on the diagonal (0,0,0)-(1,1,1)
  mesh.triangles.push_back({n - 1, n - 1, n - 2});  // repeated id
  mesh.triangles.push_back({0, 1, n + 5});          // id out of range
  mesh.labels.resize(mesh.triangles.size(), LabelPair{1, 0});
  const ValidationReport report = validate_surface(mesh);
  EXPECT_EQ(report.degenerate_triangles, 3);
  EXPECT_EQ(report.degenerate, (std::vector<std::int32_t>{12, 13, 14}));
  EXPECT_EQ(report.self_intersecting_pairs, 0);  // degenerate ones are not tested
  EXPECT_FALSE(report.ok());
}

TEST(Validate, ClosedBoxIsOk) {
  const auto mesh = make_box({0, 0, 0}, {1, 2, 3});
  const ValidationReport report = validate_surface(mesh);
  EXPECT_EQ(report.self_intersecting_pairs, 0);
  EXPECT_EQ(report.degenerate_triangles, 0);
  ASSERT_EQ(report.open_edges_per_label.size(), 1u);
  EXPECT_EQ(report.open_edges_per_label.at(1), 0);
  EXPECT_TRUE(report.ok());

  auto open = mesh;  // remove one triangle: three open edges
  open.triangles.pop_back();
  open.labels.pop_back();
  const ValidationReport broken = validate_surface(open);
  EXPECT_EQ(broken.open_edges_per_label.at(1), 3);
  EXPECT_FALSE(broken.ok());
}

TEST(Validate, BoxWithVertexPushedThroughIsNotOk) {
  auto mesh = make_box({0, 0, 0}, {1, 1, 1});
  mesh.points[7] = {0.3, 0.4, -0.5};  // the (1,1,1) corner, pushed through the bottom face z = 0
  const ValidationReport report = validate_surface(mesh);
  EXPECT_GT(report.self_intersecting_pairs, 0);
  EXPECT_FALSE(report.ok());
  // The bottom face (triangles 0 and 1) is among the pierced ones.
  const auto& tris = report.intersecting_triangles;
  EXPECT_TRUE(std::binary_search(tris.begin(), tris.end(), 0) ||
              std::binary_search(tris.begin(), tris.end(), 1));
  EXPECT_TRUE(std::is_sorted(report.intersecting_pairs.begin(), report.intersecting_pairs.end()));
  for (const auto& p : report.intersecting_pairs) EXPECT_LT(p[0], p[1]);
  // Open edges are unaffected by moving a vertex.
  EXPECT_EQ(report.open_edges_per_label.at(1), 0);
}

TEST(Validate, MaxReportedPairsTruncatesListButNotCount) {
  auto mesh = make_sphere({0, 0, 0}, 1.0, 2);
  append(mesh, make_sphere({0.5, 0, 0}, 1.0, 2));
  ValidateOptions options;
  options.max_reported_pairs = 5;
  const ValidationReport report = validate_surface(mesh, options);
  EXPECT_GT(report.self_intersecting_pairs, 5);
  EXPECT_EQ(report.intersecting_pairs.size(), 5u);
  const auto all = find_self_intersections(mesh);
  EXPECT_EQ(static_cast<std::int64_t>(all.size()), report.self_intersecting_pairs);
  EXPECT_TRUE(
      std::equal(report.intersecting_pairs.begin(), report.intersecting_pairs.end(), all.begin()));
}

// Two overlapping fine spheres: enough boxes for several slabs.
SurfaceMesh overlapping_spheres() {
  auto mesh = make_sphere({0, 0, 0}, 10.0, 6);
  append(mesh, make_sphere({7, 3, 1}, 10.0, 6));
  return mesh;
}

TEST(SelfIntersections, SphereIsCleanAndOverlapIsFoundForAnyThreadCount) {
  const auto single = make_sphere({1, 2, 3}, 5.0, 6);
  EXPECT_TRUE(find_self_intersections(single, 2).empty());

  const auto mesh = overlapping_spheres();
  const auto one = find_self_intersections(mesh, 1);
  ASSERT_FALSE(one.empty());
  EXPECT_EQ(find_self_intersections(mesh, 2), one);
  EXPECT_EQ(find_self_intersections(mesh, 3), one);
  // Every pair has one triangle from each sphere.
  const auto n0 = static_cast<std::int32_t>(single.triangles.size());
  for (const auto& p : one) {
    EXPECT_LT(p[0], n0);
    EXPECT_GE(p[1], n0);
  }
}

TEST(SelfIntersections, AmongMatchesTheFullSearch) {
  const auto mesh = overlapping_spheres();
  const auto all = find_self_intersections(mesh, 2);
  ASSERT_FALSE(all.empty());
  // A subset: some triangles of intersecting pairs, some random ones.
  std::mt19937 rng(7);
  std::vector<std::int32_t> subset;
  for (std::size_t k = 0; k < all.size(); k += 7) subset.push_back(all[k][k % 2]);
  std::uniform_int_distribution<std::int32_t> any(
      0, static_cast<std::int32_t>(mesh.triangles.size()) - 1);
  for (int k = 0; k < 200; ++k) subset.push_back(any(rng));
  const std::set<std::int32_t> in(subset.begin(), subset.end());
  std::vector<Pair> expected;
  for (const auto& p : all) {
    if (in.count(p[0]) || in.count(p[1])) expected.push_back(p);
  }
  EXPECT_EQ(find_self_intersections_among(mesh, subset, 1), expected);
  EXPECT_EQ(find_self_intersections_among(mesh, subset, 2), expected);
  // One triangle at a time (a different broad-phase path) finds the same partners.
  for (std::size_t k = 0; k < all.size(); k += std::max<std::size_t>(1, all.size() / 20)) {
    const std::int32_t t = all[k][0];
    std::vector<Pair> partners;
    for (const auto& p : all) {
      if (p[0] == t || p[1] == t) partners.push_back(p);
    }
    const std::int32_t one[1] = {t};
    EXPECT_EQ(find_self_intersections_among(mesh, one), partners) << "triangle " << t;
  }
}

TEST(SelfIntersections, RandomSoupAgreesWithPerTriangleQueries) {
  // Small random triangles with no shared vertices; compare the all-pairs search against
  // querying each triangle on its own.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(0.0, 10.0), off(-1.0, 1.0);
  SurfaceMesh mesh;
  for (int t = 0; t < 400; ++t) {
    const Vec3 c{pos(rng), pos(rng), pos(rng)};
    for (int k = 0; k < 3; ++k)
      mesh.points.push_back({c[0] + off(rng), c[1] + off(rng), c[2] + off(rng)});
    mesh.triangles.push_back({3 * t, 3 * t + 1, 3 * t + 2});
    mesh.labels.push_back({1, 0});
  }
  const auto all = find_self_intersections(mesh, 2);
  EXPECT_FALSE(all.empty());
  std::set<Pair> from_queries;
  for (std::int32_t t = 0; t < 400; ++t) {
    const std::int32_t one[1] = {t};
    for (const auto& p : find_self_intersections_among(mesh, one)) from_queries.insert(p);
  }
  EXPECT_EQ(std::vector<Pair>(from_queries.begin(), from_queries.end()), all);
}

// A small multi-label volume with touching labels, a pinch through an edge and one through a
// corner (non-manifold vertices and edges on the surface).
LabelVolume synthetic_volume() {
  LabelVolume v;
  v.dims = {14, 12, 10};
  v.spacing = {0.8, 1.0, 1.3};
  v.origin = {-20, 5, 100};
  v.direction = {0, 1, 0, -1, 0, 0, 0, 0, 1};  // rotated axes
  v.labels.assign(v.voxel_count(), 0);
  for (std::int64_t k = 0; k < v.dims[2]; ++k)
    for (std::int64_t j = 0; j < v.dims[1]; ++j)
      for (std::int64_t i = 0; i < v.dims[0]; ++i) {
        const double dx = i - 5.0, dy = j - 5.5, dz = k - 4.5;
        Label l = 0;
        if (dx * dx + dy * dy + dz * dz < 16.0) l = 1;               // a ball
        if (l == 1 && i > 6) l = 2;                                  // cut by a second label
        if (i >= 11 && j >= 2 && j <= 4 && k >= 2 && k <= 6) l = 3;  // a separate bar
        v.labels[v.index(i, j, k)] = l;
      }
  // Pinches: label 4 voxels touching only along an edge, and label 5 only at a corner.
  v.labels[v.index(12, 8, 2)] = 4;
  v.labels[v.index(13, 9, 2)] = 4;
  v.labels[v.index(11, 8, 7)] = 5;
  v.labels[v.index(12, 9, 8)] = 5;
  return v;
}

TEST(ValidateExtracted, RawSyntheticSurfaceIsClean) {
  auto surface = core::extract_surface(synthetic_volume());
  ASSERT_TRUE(surface.ok()) << surface.status().message();
  const ValidationReport report = validate_surface(*surface);
  EXPECT_EQ(report.self_intersecting_pairs, 0);
  EXPECT_EQ(report.degenerate_triangles, 0);
  EXPECT_EQ(report.open_edges_per_label.size(), 5u);
  for (const auto& [label, open] : report.open_edges_per_label) EXPECT_EQ(open, 0) << label;
  EXPECT_TRUE(report.ok());
}

TEST(ValidateExtracted, RawPhantomSurfaceIsCleanAndFoldIsCaught) {
  auto surface = core::extract_surface(core::make_liver_phantom(40));
  ASSERT_TRUE(surface.ok()) << surface.status().message();
  ValidateOptions options;
  options.threads = 2;
  const ValidationReport report = validate_surface(*surface, options);
  EXPECT_EQ(report.self_intersecting_pairs, 0);
  EXPECT_EQ(report.degenerate_triangles, 0);
  EXPECT_EQ(report.open_edges_per_label.size(), 9u);
  EXPECT_TRUE(report.ok());

  // Move one vertex v just off the centre of a far-away triangle T, to the side opposite one of
  // its neighbours u: the edge v-u then crosses T right next to its centre.
  auto folded = *surface;
  const Triangle first = folded.triangles[0];
  const std::int32_t v = first[0];
  bool moved = false;
  for (std::size_t k = folded.triangles.size() / 2; k < folded.triangles.size() && !moved; ++k) {
    const Triangle t = folded.triangles[k];
    if (t[0] == v || t[1] == v || t[2] == v) continue;
    const Vec3& a = folded.points[t[0]];
    const Vec3& b = folded.points[t[1]];
    const Vec3& c = folded.points[t[2]];
    const Vec3 e1{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    Vec3 n{e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
           e1[0] * e2[1] - e1[1] * e2[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (double& x : n) x /= len;
    const Vec3 centre{(a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3, (a[2] + b[2] + c[2]) / 3};
    const Vec3& u = folded.points[first[1]];
    const double du =
        (u[0] - centre[0]) * n[0] + (u[1] - centre[1]) * n[1] + (u[2] - centre[2]) * n[2];
    if (std::abs(du) < 1.0) continue;            // u (nearly) in T's plane: try another T
    const double delta = du > 0 ? -0.01 : 0.01;  // mm, opposite side from u
    for (int d = 0; d < 3; ++d) folded.points[v][d] = centre[d] + delta * n[d];
    moved = true;
  }
  ASSERT_TRUE(moved);
  EXPECT_GT(find_self_intersections(folded, 2).size(), 0u);
}

}  // namespace
}  // namespace labelmesh::meshing
