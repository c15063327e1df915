#include "labelmesh/meshing/distance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "validate_fixtures.h"

namespace labelmesh::meshing {
namespace {

using testing::make_box;

TEST(Hausdorff, IdenticalSurfacesAreAtZero) {
  const SurfaceMesh a = make_box({0, 0, 0}, {1, 2, 3});
  const auto h = hausdorff_distance(a, a);
  EXPECT_NEAR(h.symmetric, 0.0, 1e-12);
}

TEST(Hausdorff, TranslatedBox) {
  const SurfaceMesh a = make_box({0, 0, 0}, {2, 2, 2});
  const SurfaceMesh b = make_box({0.5, 0, 0}, {2.5, 2, 2});
  const auto h = hausdorff_distance(a, b);
  EXPECT_NEAR(h.a_to_b, 0.5, 1e-9);
  EXPECT_NEAR(h.b_to_a, 0.5, 1e-9);
  EXPECT_NEAR(h.symmetric, 0.5, 1e-9);
}

TEST(Hausdorff, IsAsymmetricForNestedBoxes) {
  // The small box lies inside the big one: from a small-box point the big surface is at least 1
  // away (centre faces) and at most ... ; from the big box's corners the small box is far.
  const SurfaceMesh big = make_box({0, 0, 0}, {4, 4, 4});
  const SurfaceMesh small = make_box({1, 1, 1}, {3, 3, 3});
  const auto h = hausdorff_distance(small, big);
  EXPECT_NEAR(h.a_to_b, 1.0, 1e-9);               // every small-box sample is 1 from a big face
  EXPECT_NEAR(h.b_to_a, std::sqrt(3.0), 1e-9);    // big corner to small corner
  EXPECT_NEAR(h.symmetric, std::sqrt(3.0), 1e-9);
}

TEST(Hausdorff, TriangleSamplesCatchInteriorDeviation) {
  // a: one big triangle; b: the same triangle plus a far-away small one. Vertex-only sampling of
  // a misses nothing here, but b's extra triangle is far from a.
  SurfaceMesh a = testing::make_mesh({{0, 0, 0}, {10, 0, 0}, {0, 10, 0}}, {{0, 1, 2}});
  SurfaceMesh b = testing::make_mesh({{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {0, 0, 5}, {1, 0, 5},
                                      {0, 1, 5}},
                                     {{0, 1, 2}, {3, 4, 5}});
  const auto h = hausdorff_distance(a, b);
  EXPECT_NEAR(h.a_to_b, 0.0, 1e-12);
  EXPECT_NEAR(h.b_to_a, 5.0, 1e-9);
  // With only vertices, a's centroid (far from b's vertices but on b's surface) is the same.
  HausdorffOptions vo;
  vo.sample_triangles = false;
  EXPECT_NEAR(hausdorff_distance(a, b, vo).b_to_a, 5.0, 1e-9);
}

TEST(Hausdorff, EmptySurface) {
  const SurfaceMesh a = make_box({0, 0, 0}, {1, 1, 1});
  const SurfaceMesh empty;
  EXPECT_TRUE(std::isinf(hausdorff_distance(a, empty).a_to_b));
  EXPECT_EQ(hausdorff_distance(empty, empty).symmetric, 0.0);
}

}  // namespace
}  // namespace labelmesh::meshing
