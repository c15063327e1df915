#include "labelmesh/meshing/distance.h"
#include "triangle_distance.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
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

// Brute-force distance from p to the triangle soup of m (point-triangle distance by projection
// onto the plane, else the closest edge point).
double brute_distance(const Vec3& p, const SurfaceMesh& m) {
  auto sub = [](const Vec3& a, const Vec3& b) { return Vec3{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; };
  auto dot = [](const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  auto seg = [&](const Vec3& a, const Vec3& b) {
    const Vec3 d = sub(b, a);
    const double t = std::clamp(dot(sub(p, a), d) / dot(d, d), 0.0, 1.0);
    const Vec3 c{a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]};
    return std::sqrt(dot(sub(p, c), sub(p, c)));
  };
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : m.triangles) {
    const Vec3 &a = m.points[t[0]], &b = m.points[t[1]], &c = m.points[t[2]];
    const Vec3 u = sub(b, a), v = sub(c, a);
    const Vec3 n{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double h = dot(sub(p, a), n) / dot(n, n);
    const Vec3 q{p[0] - h * n[0], p[1] - h * n[1], p[2] - h * n[2]};
    // Barycentric test of the projection.
    const Vec3 w = sub(q, a);
    const double uu = dot(u, u), uv = dot(u, v), vv = dot(v, v), wu = dot(w, u), wv = dot(w, v);
    const double den = uv * uv - uu * vv;
    const double s = (uv * wv - vv * wu) / den, r = (uv * wu - uu * wv) / den;
    if (s >= 0 && r >= 0 && s + r <= 1) {
      best = std::min(best, std::abs(h) * std::sqrt(dot(n, n)));
    } else {
      best = std::min({best, seg(a, b), seg(b, c), seg(c, a)});
    }
  }
  return best;
}

// The largest brute-force distance from the samples of `from` (vertices, and with triangles
// their centroids and edge mid-points) to `to`.
// A triangle's corners, centroid and edge mid-points.
std::array<Vec3, 7> samples_of(const SurfaceMesh& m, const Triangle& t) {
  const Vec3 &p = m.points[t[0]], &q = m.points[t[1]], &r = m.points[t[2]];
  return {p, q, r, Vec3{(p[0] + q[0] + r[0]) / 3, (p[1] + q[1] + r[1]) / 3, (p[2] + q[2] + r[2]) / 3},
          Vec3{(p[0] + q[0]) / 2, (p[1] + q[1]) / 2, (p[2] + q[2]) / 2},
          Vec3{(q[0] + r[0]) / 2, (q[1] + r[1]) / 2, (q[2] + r[2]) / 2},
          Vec3{(r[0] + p[0]) / 2, (r[1] + p[1]) / 2, (r[2] + p[2]) / 2}};
}

double brute_one_sided(const SurfaceMesh& from, const SurfaceMesh& to, bool triangles) {
  double worst = 0;
  for (const auto& t : from.triangles) {
    const auto samples = samples_of(from, t);
    for (int k = 0; k < (triangles ? 7 : 3); ++k) worst = std::max(worst, brute_distance(samples[k], to));
  }
  return worst;
}

TEST(Hausdorff, MatchesBruteForceAndIgnoresThreadCount) {
  // Two spheres of different resolution and radius, one shifted: large enough for several
  // chunks of samples (so threads and query hints are exercised).
  const SurfaceMesh a = testing::make_sphere({0, 0, 0}, 10, 4);
  const SurfaceMesh b = testing::make_sphere({0.3, -0.2, 0.1}, 9.5, 2);
  ASSERT_GT(a.triangles.size(), 3u * 1024);
  const double a_to_b = brute_one_sided(a, b, true);
  HausdorffOptions one;
  one.threads = 1;
  const auto h1 = hausdorff_distance(a, b, one);
  EXPECT_NEAR(h1.a_to_b, a_to_b, 1e-9);
  EXPECT_GT(h1.a_to_b, 0.4);
  EXPECT_NEAR(h1.b_to_a, brute_one_sided(b, a, true), 1e-9);
  for (int threads : {2, 3, 0}) {
    HausdorffOptions o;
    o.threads = threads;
    const auto h = hausdorff_distance(a, b, o);
    EXPECT_EQ(h.a_to_b, h1.a_to_b) << threads;
    EXPECT_EQ(h.b_to_a, h1.b_to_a) << threads;
  }
}

// Each triangle of `m` (corners on the sphere of radius r about the origin) split in three at
// its centroid pushed out onto the sphere: obtuse triangles whose longest edge (an edge of `m`)
// dips deepest below the sphere at its mid-point, deeper than at their centroids.
SurfaceMesh split_at_raised_centroids(const SurfaceMesh& m, double r) {
  SurfaceMesh out;
  out.points = m.points;
  for (const auto& t : m.triangles) {
    Vec3 c{0, 0, 0};
    for (const std::int32_t v : t)
      for (int i = 0; i < 3; ++i) c[i] += m.points[v][i] / 3;
    const double len = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    for (double& x : c) x *= r / len;
    const auto k = static_cast<std::int32_t>(out.points.size());
    out.points.push_back(c);
    for (int e = 0; e < 3; ++e) {
      out.triangles.push_back({t[e], t[(e + 1) % 3], k});
      out.labels.push_back({1, 0});
    }
  }
  return out;
}

TEST(Hausdorff, NearlyCoincidentSurfacesMatchBruteForce) {
  // Surfaces a chord's sagitta apart, far less than their samples' spacing, as a smoothed
  // surface and its simplification are: nearly every sample is bounded through a corner's target
  // triangle, or skipped by convexity (a triangle, or an edge's mid-point, whose corners share
  // one such triangle). The coarse surface's largest distances are at edge mid-points. Any of
  // those shortcuts that skipped a sample it should not would return less than the brute-force
  // maximum.
  const SurfaceMesh fine = testing::make_sphere({0, 0, 0}, 10, 3);
  const SurfaceMesh coarse = split_at_raised_centroids(testing::make_sphere({0, 0, 0}, 10, 1), 10);
  double centroid_depth = 0;  // the coarse surface's largest distance at a centroid
  for (const auto& t : coarse.triangles) centroid_depth = std::max(centroid_depth, brute_distance(samples_of(coarse, t)[3], fine));
  for (const bool triangles : {true, false}) {
    const double fine_to_coarse = brute_one_sided(fine, coarse, triangles);
    const double coarse_to_fine = brute_one_sided(coarse, fine, triangles);
    ASSERT_GT(fine_to_coarse, 0.0);
    ASSERT_LT(fine_to_coarse, 2.0);
    if (triangles) ASSERT_GT(coarse_to_fine, centroid_depth + 0.1);
    for (const int threads : {1, 2, 5}) {
      HausdorffOptions o;
      o.sample_triangles = triangles;
      o.threads = threads;
      const auto h = hausdorff_distance(fine, coarse, o);
      EXPECT_NEAR(h.a_to_b, fine_to_coarse, 1e-12) << triangles << " " << threads;
      EXPECT_NEAR(h.b_to_a, coarse_to_fine, 1e-12) << triangles << " " << threads;
      EXPECT_NEAR(brute_distance(h.a_to_b_at, coarse), h.a_to_b, 1e-12) << triangles << " " << threads;
      EXPECT_NEAR(brute_distance(h.b_to_a_at, fine), h.b_to_a, 1e-12) << triangles << " " << threads;
    }
  }
}

TEST(Hausdorff, TrianglesAcrossACreaseAreMeasuredWhereTwoCornersShareATriangle) {
  // A valley of two planes (z = |x| / 10, one triangle each) and a grid of triangles with every
  // corner on it, none on the crease. The triangles across the crease are chords over it: their
  // largest distance is at the mid-points of their edges across the crease (0.025), more than at
  // any centroid (0.017). Each of them has two corners on one plane (listed first, so they share
  // a target triangle) and one on the other: a triangle may be skipped only when all three of
  // its corners share one, never two.
  const SurfaceMesh valley = testing::make_mesh(
      {{0, -20, 0}, {0, 30, 0}, {-30, 5, 3}, {30, 5, 3}}, {{0, 1, 2}, {0, 3, 1}});
  SurfaceMesh grid;
  constexpr int nx = 22, ny = 21;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x = -5.25 + 0.5 * i, y = 0.5 * j;
      grid.points.push_back({x, y, std::abs(x) / 10});
    }
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const std::int32_t v00 = j * nx + i, v10 = v00 + 1, v01 = v00 + nx, v11 = v01 + 1;
      grid.triangles.push_back({v10, v11, v00});
      grid.triangles.push_back({v00, v01, v11});
      grid.labels.push_back({1, 0});
      grid.labels.push_back({1, 0});
    }
  const double brute = brute_one_sided(grid, valley, true);
  ASSERT_NEAR(brute, 0.025 * std::cos(std::atan(0.1)), 1e-9);
  for (const int threads : {1, 2}) {
    HausdorffOptions o;
    o.threads = threads;
    EXPECT_NEAR(hausdorff_distance(grid, valley, o).a_to_b, brute, 1e-12) << threads;
  }
}

TEST(Hausdorff, FindsOneOutlierAmongCoveredTriangles) {
  // A fine sphere against a coarser one; one vertex of the fine sphere pushed out by 1.5 (and,
  // separately, one pushed in). Nearly every triangle is covered by a single nearby target
  // triangle, so the maximum comes from the few samples near the outlier: it must be found
  // exactly, in both sampling modes, and the outlier must dominate.
  const SurfaceMesh b = testing::make_sphere({0, 0, 0}, 10, 2);
  for (const double push : {1.5, -1.2}) {
    SurfaceMesh a = testing::make_sphere({0, 0, 0}, 10, 4);
    Vec3& v = a.points[a.points.size() / 3];
    const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int i = 0; i < 3; ++i) v[i] *= (len + push) / len;
    for (const bool triangles : {true, false}) {
      HausdorffOptions o;
      o.sample_triangles = triangles;
      const auto h = hausdorff_distance(a, b, o);
      EXPECT_NEAR(h.a_to_b, brute_one_sided(a, b, triangles), 1e-9) << push << triangles;
      EXPECT_GT(h.a_to_b, std::abs(push) * 0.8) << push << triangles;
      EXPECT_NEAR(h.b_to_a, brute_one_sided(b, a, triangles), 1e-9) << push << triangles;
    }
  }
}

TEST(Hausdorff, SmoothBumpMaximumIsExact) {
  // A finely tessellated smooth bump over the plane z = 0 (two triangles): the distance of a
  // sample is its height, so neighbouring samples differ little and the first estimate comes
  // close to the maximum. Any bound that skipped a sample it should not (a bound a little too
  // small, a cut a little too large) would return less than the exact maximum over the samples.
  constexpr int n = 121;
  SurfaceMesh bump;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double x = 10.0 * i / (n - 1), y = 10.0 * j / (n - 1);
      bump.points.push_back({x, y, 1 + 0.5 * std::exp(-((x - 5.3) * (x - 5.3) + (y - 4.7) * (y - 4.7)) / 4)});
    }
  }
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const std::int32_t v = j * n + i;
      bump.triangles.push_back({v, v + 1, v + n + 1});
      bump.triangles.push_back({v, v + n + 1, v + n});
      bump.labels.push_back({1, 0});
      bump.labels.push_back({1, 0});
    }
  }
  const SurfaceMesh plane =
      testing::make_mesh({{-1, -1, 0}, {11, -1, 0}, {11, 11, 0}, {-1, 11, 0}}, {{0, 1, 2}, {0, 2, 3}});
  for (const bool triangles : {true, false}) {
    HausdorffOptions o;
    o.sample_triangles = triangles;
    o.threads = 2;
    const auto h = hausdorff_distance(bump, plane, o);
    EXPECT_DOUBLE_EQ(h.a_to_b, brute_one_sided(bump, plane, triangles)) << triangles;
    EXPECT_GT(h.a_to_b, 1.49) << triangles;
  }
}

// The far samples: every sample of `from` (as the Hausdorff figure takes them) whose brute-force
// distance to `to` exceeds the tolerance, and no other; farthest first; the same for any thread
// count. And the location of the Hausdorff maximum is such a sample.
TEST(Hausdorff, FarSamplesMatchBruteForceAndTheMaximumIsLocated) {
  const SurfaceMesh b = testing::make_sphere({0, 0, 0}, 10, 2);
  SurfaceMesh a = testing::make_sphere({0, 0, 0}, 10, 4);
  for (const std::size_t which : {a.points.size() / 3, a.points.size() / 2}) {
    Vec3& v = a.points[which];
    const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int i = 0; i < 3; ++i) v[i] *= (len + 1.0) / len;
  }
  const double tolerance = 0.5;
  std::vector<double> brute;
  for (const auto& t : a.triangles) {
    for (const Vec3& x : samples_of(a, t)) {
      const double d = brute_distance(x, b);
      if (d > tolerance) brute.push_back(d);
    }
  }
  std::sort(brute.begin(), brute.end(), std::greater<>());
  ASSERT_GT(brute.size(), 10u);
  HausdorffOptions one;
  one.threads = 1;
  const std::vector<FarSample> far = samples_farther_than(a, b, tolerance, one);
  ASSERT_EQ(far.size(), brute.size());
  for (std::size_t i = 0; i < far.size(); ++i) {
    EXPECT_NEAR(far[i].distance, brute[i], 1e-9) << i;
    EXPECT_NEAR(brute_distance(far[i].at, b), far[i].distance, 1e-9) << i;
    ASSERT_GE(far[i].from_triangle, 0);
    ASSERT_GE(far[i].to_triangle, 0);
    const Triangle& nt = b.triangles[far[i].to_triangle];
    EXPECT_NEAR(std::sqrt(detail::squared_distance_to_triangle(far[i].at, b.points[nt[0]], b.points[nt[1]], b.points[nt[2]])),
                far[i].distance, 1e-9);
  }
  HausdorffOptions two;
  two.threads = 2;
  const std::vector<FarSample> again = samples_farther_than(a, b, tolerance, two);
  ASSERT_EQ(again.size(), far.size());
  for (std::size_t i = 0; i < far.size(); ++i) EXPECT_EQ(again[i].at, far[i].at);
  EXPECT_TRUE(samples_farther_than(a, b, brute.front() + 1e-6).empty());
  // The maximum's location.
  const HausdorffResult h = hausdorff_distance(a, b);
  EXPECT_NEAR(h.a_to_b, far.front().distance, 1e-9);
  EXPECT_NEAR(brute_distance(h.a_to_b_at, b), h.a_to_b, 1e-9);
  EXPECT_NEAR(brute_distance(h.b_to_a_at, a), h.b_to_a, 1e-9);
}


// One index of a surface, built once, answers every query against it as the calls that build
// their own do: far samples (all, and over chosen triangles) and the Hausdorff distance, after
// the other surface changed between the queries (as the restore's rounds change theirs).
TEST(Hausdorff, AnIndexBuiltOnceAnswersAsTheCallsThatBuildTheirOwn) {
  const SurfaceMesh reference = testing::make_sphere({0, 0, 0}, 10, 4);
  SurfaceMesh moving = testing::make_sphere({0, 0, 0}, 10, 2);
  HausdorffOptions o;
  o.threads = 2;
  const DistanceIndex index(reference, 2);
  EXPECT_EQ(&index.surface(), &reference);
  auto same = [](const std::vector<FarSample>& x, const std::vector<FarSample>& y) {
    if (x.size() != y.size()) return false;
    for (std::size_t i = 0; i < x.size(); ++i)
      if (x[i].at != y[i].at || x[i].distance != y[i].distance || x[i].from_triangle != y[i].from_triangle ||
          x[i].to_triangle != y[i].to_triangle)
        return false;
    return true;
  };
  std::vector<std::int32_t> some;
  for (std::int32_t t = 0; t < static_cast<std::int32_t>(moving.triangles.size()); t += 3) some.push_back(t);
  for (const double push : {0.6, 1.4}) {
    SCOPED_TRACE(push);
    Vec3& v = moving.points[moving.points.size() / 3];
    const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int i = 0; i < 3; ++i) v[i] *= (len + push) / len;
    const std::vector<FarSample> built = samples_farther_than(moving, reference, 0.3, o);
    ASSERT_FALSE(built.empty());
    EXPECT_TRUE(same(samples_farther_than(moving, index, 0.3, o), built));
    EXPECT_TRUE(same(samples_farther_than(moving, some, index, 0.3, o), samples_farther_than(moving, some, reference, 0.3, o)));
    const HausdorffResult h = hausdorff_distance(reference, moving, o);
    Vec3 at_to_reference{-1, -1, -1}, at_to_moving{-1, -1, -1};
    EXPECT_EQ(directed_hausdorff(moving, index, o, &at_to_reference), h.b_to_a);
    EXPECT_EQ(at_to_reference, h.b_to_a_at);
    EXPECT_EQ(directed_hausdorff(reference, DistanceIndex(moving), o, &at_to_moving), h.a_to_b);
    EXPECT_EQ(at_to_moving, h.a_to_b_at);
    EXPECT_NEAR(h.b_to_a, brute_one_sided(moving, reference, true), 1e-9);
  }
  // An index of a surface without a proper triangle: everything is infinitely far from it.
  const SurfaceMesh empty;
  const DistanceIndex none(empty);
  EXPECT_TRUE(std::isinf(directed_hausdorff(reference, none)));
  EXPECT_EQ(directed_hausdorff(empty, none), 0.0);
  EXPECT_TRUE(std::isinf(samples_farther_than(reference, none, 1.0).front().distance));
}

}  // namespace
}  // namespace labelmesh::meshing
