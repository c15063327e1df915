// Tests of the self-intersection checks' parts: the home-cell grid of boxes against a brute-force
// pair search, the star certificate on hand-made stars, and the global and local checks against
// the reference (box_intersection_d and the exact test on every box pair) on surfaces with many
// intersections.
#include "box_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>
#include <utility>

#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/phantom.h"
#include "labelmesh/core/smooth.h"
#include "labelmesh/meshing/validate.h"
#include "meshing/validate_fixtures.h"
#include "self_intersections_reference.h"
#include "star_certificate.h"

namespace labelmesh::meshing {
namespace {

using detail::BoxGrid;
using detail::FloatBox;
using Pair = std::pair<std::int32_t, std::int32_t>;

std::vector<Pair> brute_force(const std::vector<FloatBox>& boxes) {
  std::vector<Pair> out;
  for (std::size_t a = 0; a < boxes.size(); ++a)
    for (std::size_t b = a + 1; b < boxes.size(); ++b)
      if (detail::boxes_overlap(boxes[a], boxes[b])) out.push_back({std::int32_t(a), std::int32_t(b)});
  return out;
}

// Every chunk's pairs, as (min, max) box indices, in visiting order (duplicates kept).
std::vector<Pair> grid_pairs(const BoxGrid& grid) {
  std::vector<Pair> out;
  for (std::int64_t c = 0; c < grid.chunks(); ++c) {
    grid.visit(c, [&](std::int64_t s, std::int64_t t) {
      const std::int32_t a = grid.box_of(s), b = grid.box_of(t);
      out.push_back({std::min(a, b), std::max(a, b)});
    });
  }
  return out;
}

FloatBox box_at(float x, float y, float z, float ex, float ey, float ez) {
  return {{x, y, z}, {x + ex, y + ey, z + ez}};
}

TEST(BoxGrid, VisitsEveryOverlappingPairExactlyOnce) {
  // Extents spread over two orders of magnitude, some flat boxes, and a few huge ones (big).
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> pos(0.0f, 20.0f), unit(0.0f, 1.0f);
  std::vector<FloatBox> boxes;
  for (int k = 0; k < 4000; ++k) {
    const float e = 0.01f * std::pow(100.0f, unit(rng));
    FloatBox b = box_at(pos(rng), pos(rng), pos(rng), e * unit(rng), e * unit(rng), e);
    if (k % 97 == 0) b.hi[k % 3] = b.lo[k % 3];  // flat
    boxes.push_back(b);
  }
  for (int k = 0; k < 25; ++k) boxes.push_back(box_at(pos(rng), pos(rng), pos(rng), 6.0f, 0.5f, 9.0f));
  // Boxes that touch exactly (closed boxes overlap when they share a face).
  boxes.push_back(box_at(3.0f, 3.0f, 3.0f, 0.5f, 0.5f, 0.5f));
  boxes.push_back(box_at(3.5f, 3.0f, 3.0f, 0.5f, 0.5f, 0.5f));
  const auto expected = brute_force(boxes);

  const BoxGrid grid(boxes, 2);
  ASSERT_TRUE(grid.usable());
  EXPECT_GT(grid.big_boxes(), 25);  // the huge ones and the largest percent of the rest
  EXPECT_GT(grid.chunks(), 2);
  auto found = grid_pairs(grid);
  const std::size_t visited = found.size();
  std::sort(found.begin(), found.end());
  EXPECT_EQ(std::unique(found.begin(), found.end()), found.end()) << "a pair visited twice";
  EXPECT_EQ(visited, expected.size());
  EXPECT_EQ(found, expected);
  EXPECT_TRUE(std::binary_search(found.begin(), found.end(),
                                 Pair{std::int32_t(boxes.size() - 2), std::int32_t(boxes.size() - 1)}));
}

TEST(BoxGrid, ManyBoxesInOneCellAndAThinLayer) {
  std::vector<FloatBox> boxes;
  for (int k = 0; k < 150; ++k) boxes.push_back(box_at(1.0f, 1.0f, 1.0f, 0.2f, 0.2f, 0.2f));  // identical
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j)  // a flat layer z = 5 of unit squares, each touching 8 others
      boxes.push_back(box_at(float(i), float(j), 5.0f, 1.0f, 1.0f, 0.0f));
  const BoxGrid grid(boxes, 1);
  ASSERT_TRUE(grid.usable());
  auto found = grid_pairs(grid);
  std::sort(found.begin(), found.end());
  EXPECT_EQ(std::unique(found.begin(), found.end()), found.end());
  EXPECT_EQ(found, brute_force(boxes));
}

TEST(BoxGrid, RefusesWhatNoBoundedGridFits) {
  EXPECT_FALSE(BoxGrid({}, 1).usable());
  // Half the boxes are points-sized, half span everything: the big queries would walk the grid.
  std::vector<FloatBox> boxes;
  for (int k = 0; k < 2000; ++k) {
    const float x = float(k % 100) * 1e-3f, y = float(k / 100) * 1e-3f;
    boxes.push_back(k % 2 ? box_at(x, y, 0.0f, 1e-4f, 1e-4f, 1e-4f) : box_at(0.0f, 0.0f, 0.0f, 1.0f, 1.0f, 1.0f));
  }
  const BoxGrid grid(boxes, 1);
  if (grid.usable()) {  // if it does take them, it must still find every pair once
    auto found = grid_pairs(grid);
    std::sort(found.begin(), found.end());
    EXPECT_EQ(found, brute_force(boxes));
  }
}

// Star of vertex 0 at the origin with the given ring (closed fan 0, ring[i], ring[i + 1]).
SurfaceMesh fan(const std::vector<Vec3>& ring, bool flip_one = false) {
  SurfaceMesh mesh;
  mesh.points.push_back({0, 0, 0});
  for (const Vec3& p : ring) mesh.points.push_back(p);
  const auto m = static_cast<std::int32_t>(ring.size());
  for (std::int32_t i = 0; i < m; ++i) {
    Triangle t{0, 1 + i, 1 + (i + 1) % m};
    if (flip_one && i == 2) std::swap(t[1], t[2]);
    mesh.triangles.push_back(t);
    mesh.labels.push_back({1, 0});
  }
  return mesh;
}

std::vector<Vec3> ring_at(const std::vector<double>& degrees, double z_wave = 0.0) {
  std::vector<Vec3> ring;
  for (std::size_t i = 0; i < degrees.size(); ++i) {
    const double a = degrees[i] * M_PI / 180.0, r = 1.0 + 0.3 * double(i % 2);
    ring.push_back({r * std::cos(a), r * std::sin(a), z_wave * std::sin(3 * a)});
  }
  return ring;
}

TEST(StarCertificate, VouchesForFansThatProjectOneToOneOnly) {
  // A wavy fan around the vertex: certified (its spokes are not).
  auto ok = detail::separated_stars(fan(ring_at({0, 60, 120, 180, 240, 300}, 0.4)), 1);
  EXPECT_EQ(ok[0], 1);
  EXPECT_EQ(ok[1], 0);  // a spoke end sees an open star
  // The same fan standing on its side: projected along x instead of z.
  auto side = fan(ring_at({0, 60, 120, 180, 240, 300}, 0.4));
  for (Vec3& p : side.points) p = {p[2], p[0], p[1]};
  EXPECT_EQ(detail::separated_stars(side, 1)[0], 1);
  // A fan that winds twice around the vertex: every triangle turns the same way, but it
  // overlaps itself.
  EXPECT_EQ(detail::separated_stars(fan(ring_at({0, 120, 240, 360, 480, 600})), 1)[0], 0);
  // A stored orientation does not matter, only the geometry: one triangle listed the other way.
  EXPECT_EQ(detail::separated_stars(fan(ring_at({0, 60, 120, 180, 240, 300}), true), 1)[0], 1);
  // A fold in 3D: one ring point pulled through, back over its neighbour's triangle.
  auto folded = ring_at({0, 60, 120, 180, 240, 300}, 0.2);
  folded[2] = {0.9 * std::cos(30 * M_PI / 180), 0.9 * std::sin(30 * M_PI / 180), 0.5};
  EXPECT_EQ(detail::separated_stars(fan(folded), 1)[0], 0);
  // A fan whose ring folds back (angles not increasing): projected triangles overlap.
  EXPECT_EQ(detail::separated_stars(fan(ring_at({0, 90, 60, 180, 270})), 1)[0], 0);
  // A third triangle on spoke (0, 1): non-manifold, not vouched for.
  auto three = fan(ring_at({0, 60, 120, 180, 240, 300}));
  three.points.push_back({0.5, 0.0, 1.0});
  three.triangles.push_back({0, 1, 7});
  three.labels.push_back({2, 0});
  EXPECT_EQ(detail::separated_stars(three, 1)[0], 0);
  // A triangle with a repeated corner in the star: not vouched for.
  auto repeated = fan(ring_at({0, 60, 120, 180, 240, 300}));
  repeated.triangles.push_back({0, 0, 3});
  repeated.labels.push_back({1, 0});
  EXPECT_EQ(detail::separated_stars(repeated, 1)[0], 0);
  // An id out of range anywhere: no certificates at all (every pair gets the exact test).
  auto out_of_range = fan(ring_at({0, 60, 120, 180, 240, 300}));
  out_of_range.triangles.push_back({1, 2, 99});
  out_of_range.labels.push_back({1, 0});
  const auto none = detail::separated_stars(out_of_range, 1);
  EXPECT_EQ(std::accumulate(none.begin(), none.end(), 0), 0);
  // The closed sphere: every star qualifies.
  const auto sphere = testing::make_sphere({1, 2, 3}, 4.0, 3);
  const auto all = detail::separated_stars(sphere, 2);
  EXPECT_EQ(std::accumulate(all.begin(), all.end(), 0), static_cast<int>(sphere.points.size()));
}

TEST(StarCertificate, MarkedPointsOnlyGiveTheSameAnswers) {
  // A jittered sphere: some stars fold. Few marked points take the sparse path, many the table.
  auto sphere = testing::make_sphere({0, 0, 0}, 3.0, 4);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> off(-0.12, 0.12);
  for (Vec3& p : sphere.points)
    for (double& x : p) x += off(rng);
  const auto all = detail::separated_stars(sphere, 1);
  const int n = static_cast<int>(sphere.points.size());
  EXPECT_GT(std::accumulate(all.begin(), all.end(), 0), n / 2);
  EXPECT_LT(std::accumulate(all.begin(), all.end(), 0), n);
  for (const int every : {97, 3}) {
    std::vector<std::uint8_t> only(sphere.points.size(), 0);
    for (int v = 0; v < n; v += every) only[v] = 1;
    const auto some = detail::separated_stars(sphere, 2, &only);
    for (int v = 0; v < n; ++v) EXPECT_EQ(some[v], only[v] ? all[v] : 0) << "point " << v << ", every " << every;
  }
}

std::vector<std::array<std::int32_t, 2>> with_other_broad_phase(const SurfaceMesh& mesh) {
  return detail::self_intersections_by_box_intersection(mesh, 2);
}

// The local re-check on `subset` against the reference's pairs that touch it; and the whole
// surface as the subset.
void expect_local_checks_agree(const SurfaceMesh& mesh, const std::vector<std::array<std::int32_t, 2>>& all,
                               const std::vector<std::int32_t>& subset) {
  const std::set<std::int32_t> in(subset.begin(), subset.end());
  std::vector<std::array<std::int32_t, 2>> expected;
  for (const auto& p : all)
    if (in.count(p[0]) || in.count(p[1])) expected.push_back(p);
  EXPECT_EQ(find_self_intersections_among(mesh, subset, 1), expected);
  EXPECT_EQ(find_self_intersections_among(mesh, subset, 2), expected);
  std::vector<std::int32_t> every(mesh.triangles.size());
  std::iota(every.begin(), every.end(), 0);
  EXPECT_EQ(find_self_intersections_among(mesh, every, 2), all);
}

TEST(SelfIntersectionsGrid, AgreesWithBoxIntersectionOnJitteredAndSmoothedPhantoms) {
  // Raw phantom surface with every vertex jittered by up to 0.6 of the shortest edge (the
  // half-voxel of the split cells): folds everywhere, many stars that do not project one-to-one,
  // and pairs that share a vertex and cross.
  auto raw = core::extract_surface(core::make_liver_phantom(40));
  ASSERT_TRUE(raw.ok());
  double edge = HUGE_VAL;
  for (const Triangle& t : raw->triangles) {
    for (int c = 0; c < 3; ++c) {
      const Vec3 &p = raw->points[t[c]], &q = raw->points[t[(c + 1) % 3]];
      edge = std::min(edge, std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]));
    }
  }
  SurfaceMesh jittered = *raw;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> off(-0.6 * edge, 0.6 * edge);
  for (Vec3& p : jittered.points)
    for (double& x : p) x += off(rng);
  const auto expected = with_other_broad_phase(jittered);
  ASSERT_GT(expected.size(), 100u);
  const auto one = find_self_intersections(jittered, 1);
  EXPECT_EQ(one, expected);
  EXPECT_EQ(find_self_intersections(jittered, 2), expected);
  EXPECT_EQ(find_self_intersections(jittered, 5), expected);
  // Some crossing pairs share a vertex: the certificate must not have skipped those.
  int sharing = 0;
  for (const auto& p : expected) {
    const Triangle& a = jittered.triangles[p[0]];
    const Triangle& b = jittered.triangles[p[1]];
    for (std::int32_t v : a) sharing += (b[0] == v || b[1] == v || b[2] == v);
  }
  EXPECT_GT(sharing, 0);
  // Local re-checks: triangles of crossing pairs and a spread of others (the query grid path),
  // and only a few (too few for the query cells).
  std::vector<std::int32_t> subset;
  for (std::size_t k = 0; k < expected.size(); k += 5) subset.push_back(expected[k][k % 2]);
  for (std::size_t t = 0; t < jittered.triangles.size(); t += 53) subset.push_back(static_cast<std::int32_t>(t));
  expect_local_checks_agree(jittered, expected, subset);
  expect_local_checks_agree(jittered, expected, {expected[0][0], expected[1][1], 17});

  // Strongly smoothed (no voxel frame, so no feature guard): a few real intersections.
  SurfaceMesh smoothed = *raw;
  core::SmoothOptions so;
  ASSERT_TRUE(core::smooth_surface(smoothed, so).ok());
  EXPECT_EQ(find_self_intersections(smoothed, 2), with_other_broad_phase(smoothed));
}

}  // namespace
}  // namespace labelmesh::meshing
