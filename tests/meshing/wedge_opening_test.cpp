#include "labelmesh/meshing/wedge_opening.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/phantom.h"
#include "labelmesh/core/smooth.h"
#include "labelmesh/meshing/validate.h"
#include "labelmesh/meshing/wedge_order.h"

namespace labelmesh::meshing {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kLength = 8;  // axis segments
constexpr int kRows = 3;    // rows of points off the axis per page

// Three pages (half-planes) around the z axis at the given angles (degrees, increasing), each a
// grid of kLength x kRows quads: region 1 fills the wedge from the first page to the second,
// region 2 from the second to the third, region 3 the rest. The axis is a junction curve.
SurfaceMesh book(const std::array<double, 3>& pages_deg) {
  SurfaceMesh m;
  for (int i = 0; i <= kLength; ++i) m.points.push_back({0, 0, static_cast<double>(i)});
  m.node_classes.assign(m.points.size(), NodeClass::kJunction);
  const std::array<LabelPair, 3> labels{LabelPair{1, 3}, LabelPair{1, 2}, LabelPair{2, 3}};
  for (int k = 0; k < 3; ++k) {
    const double a = pages_deg[k] * kPi / 180;
    const auto first = static_cast<std::int32_t>(m.points.size());
    for (int i = 0; i <= kLength; ++i)
      for (int j = 1; j <= kRows; ++j) {
        m.points.push_back({j * std::cos(a), j * std::sin(a), static_cast<double>(i)});
        m.node_classes.push_back(NodeClass::kInterface);
      }
    auto id = [&](int i, int j) { return j == 0 ? i : first + i * kRows + (j - 1); };
    for (int i = 0; i < kLength; ++i)
      for (int j = 0; j < kRows; ++j) {
        // Normal towards increasing angle; the first page faces region 3 (its labels' [1]).
        Triangle t1{id(i, j), id(i + 1, j), id(i, j + 1)}, t2{id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)};
        if (k == 0) {
          std::swap(t1[0], t1[1]);
          std::swap(t2[0], t2[1]);
        }
        m.triangles.push_back(t1);
        m.triangles.push_back(t2);
        m.labels.push_back(labels[k]);
        m.labels.push_back(labels[k]);
      }
  }
  return m;
}

std::vector<std::int32_t> all_triangles(const SurfaceMesh& m) {
  std::vector<std::int32_t> ids(m.triangles.size());
  std::iota(ids.begin(), ids.end(), 0);
  return ids;
}

double largest_move(const SurfaceMesh& a, const SurfaceMesh& b) {
  double worst = 0;
  for (std::size_t v = 0; v < a.points.size(); ++v) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 += (a.points[v][k] - b.points[v][k]) * (a.points[v][k] - b.points[v][k]);
    worst = std::max(worst, std::sqrt(d2));
  }
  return worst;
}

TEST(WedgeOpening, OpensANarrowJunctionWedgeWherePatchVerticesMayMove) {
  const SurfaceMesh before = book({0, 12, 190});
  ASSERT_TRUE(find_wedge_violations(before).empty());
  const auto narrow_before = narrow_wedges(before, 20);
  ASSERT_EQ(narrow_before.size(), static_cast<std::size_t>(kLength));  // one per axis edge
  EXPECT_NEAR(narrow_before.front().angle_deg, 12, 1e-9);

  SurfaceMesh m = before;
  WedgeOpenOptions o;
  o.target_deg = 20;
  o.max_move = 0.5;
  const auto r = open_narrow_wedges(m, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->narrow_before, kLength);
  EXPECT_NEAR(r->min_wedge_deg_before, 12, 1e-9);
  EXPECT_GT(r->moves, 0);
  // The report tells what the surface shows.
  const auto narrow_after = narrow_wedges(m, 20);
  EXPECT_EQ(r->narrow_after, static_cast<std::int64_t>(narrow_after.size()));
  // Every axis edge whose two apexes lie inside their pages (not on the pages' open ends) is
  // opened to the target; only an end edge, whose apex is a page's end point, may stay narrow.
  for (const Wedge& w : narrow_after) EXPECT_TRUE(w.a == 0 || w.b == kLength) << w.a << "-" << w.b << " " << w.angle_deg;
  EXPECT_LE(narrow_after.size(), 1u);
  // The junction curve, the triangles and their labels stay; fans stay in label order; nothing
  // intersects; no vertex moved farther than allowed.
  for (int i = 0; i <= kLength; ++i) EXPECT_EQ(m.points[i], before.points[i]);
  EXPECT_EQ(m.triangles, before.triangles);
  EXPECT_EQ(m.labels, before.labels);
  EXPECT_TRUE(find_wedge_violations(m).empty());
  EXPECT_TRUE(find_self_intersections_among(m, all_triangles(m), 1).empty());
  EXPECT_LE(largest_move(m, before), o.max_move + 1e-12);
  EXPECT_NEAR(r->max_move_mm, largest_move(m, before), 1e-12);
}

TEST(WedgeOpening, MovesAreBoundedAndFrozenPointsStay) {
  const SurfaceMesh before = book({0, 12, 190});
  SurfaceMesh m = before;
  WedgeOpenOptions o;
  o.max_move = 0.02;  // about 1 degree at the first row
  ASSERT_TRUE(open_narrow_wedges(m, o).ok());
  EXPECT_LE(largest_move(m, before), 0.02 + 1e-12);
  // The wedges away from the pages' ends opened a little, not to the target.
  int inner = 0;
  for (const Wedge& w : narrow_wedges(m, 20))
    if (w.a != 0 && w.b != kLength) {
      ++inner;
      EXPECT_GT(w.angle_deg, 12.5);
      EXPECT_LT(w.angle_deg, 15);
    }
  EXPECT_EQ(inner, kLength - 2);

  // Frozen apexes never move, so nothing opens.
  SurfaceMesh frozen = before;
  for (std::size_t v = kLength + 1; v < frozen.points.size(); ++v) frozen.node_classes[v] = NodeClass::kFrozen;
  o.max_move = 0.5;
  const auto r = open_narrow_wedges(frozen, o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->moves, 0);
  EXPECT_EQ(frozen.points, before.points);
}

TEST(WedgeOpening, LeavesWideWedgesAlone) {
  SurfaceMesh m = book({0, 120, 240});
  const SurfaceMesh before = m;
  WedgeOpenOptions o;
  o.max_move = 0.5;
  const auto r = open_narrow_wedges(m, o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->narrow_before, 0);
  EXPECT_EQ(r->moves, 0);
  EXPECT_EQ(m.points, before.points);
}

TEST(WedgeOpening, KeepsTheSmoothedPhantomValid) {
  // On a real surface: the liver phantom, smoothed. Every narrow wedge gets no narrower, the
  // narrowest one opens, and the surface stays free of intersections and in label order.
  SurfaceMesh m = core::extract_surface(core::make_liver_phantom(40)).value();
  ASSERT_TRUE(core::smooth_surface(m, core::SmoothOptions{}).ok());
  const auto crossings = find_self_intersections_among(m, all_triangles(m), 2);
  const auto folds = find_wedge_violations(m);
  const SurfaceMesh before = m;
  WedgeOpenOptions o;
  o.max_move = 0.25;
  const auto r = open_narrow_wedges(m, o);
  ASSERT_TRUE(r.ok());
  ASSERT_GT(r->narrow_before, 0);
  EXPECT_GT(r->moves, 0);
  EXPECT_LT(r->narrow_after, r->narrow_before);
  EXPECT_GE(r->min_wedge_deg_after, r->min_wedge_deg_before);
  EXPECT_LE(largest_move(m, before), 0.25 + 1e-12);
  EXPECT_LE(find_self_intersections_among(m, all_triangles(m), 2).size(), crossings.size());
  EXPECT_LE(find_wedge_violations(m).size(), folds.size());
}

TEST(WedgeOpening, RejectsBadArguments) {
  SurfaceMesh m = book({0, 12, 190});
  WedgeOpenOptions o;
  EXPECT_FALSE(open_narrow_wedges(m, o).ok());  // max_move 0
  o.max_move = 0.5;
  o.target_deg = 0;
  EXPECT_FALSE(open_narrow_wedges(m, o).ok());
  o.target_deg = 95;
  EXPECT_FALSE(open_narrow_wedges(m, o).ok());
  o.target_deg = 20;
  m.triangles[0][1] = 10000;
  EXPECT_FALSE(open_narrow_wedges(m, o).ok());
}

}  // namespace
}  // namespace labelmesh::meshing
