#include "labelmesh/meshing/wedge_order.h"

#include <gtest/gtest.h>

#include <cmath>

#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/phantom.h"
#include "labelmesh/core/smooth.h"
#include "labelmesh/meshing/repair.h"
#include "labelmesh/meshing/validate.h"
#include "synthetic_volumes.h"

namespace labelmesh::meshing {
namespace {

Vec3 at_angle(double deg) {
  const double r = deg * 3.14159265358979323846 / 180;
  return {std::cos(r), std::sin(r), 0.5};
}

// Three half-planes around the z axis bounding wedges A (0-120 deg), B (120-240), C (240-360).
std::vector<EdgeFanEntry> three_wedges(double angle_of_second) {
  return {{at_angle(0), true, {3, 1}}, {at_angle(angle_of_second), true, {1, 2}}, {at_angle(240), true, {2, 3}}};
}

TEST(WedgeOrder, ConsistentFanPasses) {
  EXPECT_TRUE(wedges_consistent({0, 0, 0}, {0, 0, 1}, three_wedges(120)));
  EXPECT_TRUE(wedges_consistent({0, 0, 0}, {0, 0, 1}, three_wedges(200)));  // moved within its range
}

TEST(WedgeOrder, TriangleFoldedPastItsNeighbourFails) {
  EXPECT_FALSE(wedges_consistent({0, 0, 0}, {0, 0, 1}, three_wedges(300)));
  // Reversing the edge direction (and so every triangle's direction) changes nothing.
  auto fan = three_wedges(300);
  for (auto& e : fan) e.forward = !e.forward;
  EXPECT_FALSE(wedges_consistent({0, 0, 1}, {0, 0, 0}, fan));
  fan = three_wedges(120);
  for (auto& e : fan) e.forward = !e.forward;
  EXPECT_TRUE(wedges_consistent({0, 0, 1}, {0, 0, 0}, fan));
}

// Two triangles on an edge (one interface patch, so they run the edge in opposite directions):
// the narrower wedge is the unsigned angle between them, whichever way round, and the labels
// must agree on both sides.
TEST(WedgeOrder, TwoTriangleFanHasTheAngleBetweenThemAsItsNarrowestWedge) {
  const double min_rad = 2.0 * 3.14159265358979323846 / 180;
  auto fan = [](double second_deg, LabelPair second_labels = {1, 2}) {
    return std::vector<EdgeFanEntry>{{at_angle(0), true, {1, 2}}, {at_angle(second_deg), false, second_labels}};
  };
  for (double deg : {3.0, 90.0, 180.0, 270.0, 357.0}) {
    EXPECT_TRUE(wedges_consistent({0, 0, 0}, {0, 0, 1}, fan(deg), min_rad)) << deg;
    EXPECT_TRUE(wedges_consistent({0, 0, 1}, {0, 0, 0}, fan(deg), min_rad)) << deg;  // reversed axis
  }
  for (double deg : {0.5, 1.9, 358.1, 359.5}) {
    EXPECT_FALSE(wedges_consistent({0, 0, 0}, {0, 0, 1}, fan(deg), min_rad)) << deg;
    EXPECT_TRUE(wedges_consistent({0, 0, 0}, {0, 0, 1}, fan(deg), 0)) << deg;  // no angle bound
  }
  // Labels that do not match across the wedges, and a triangle on the axis.
  EXPECT_FALSE(wedges_consistent({0, 0, 0}, {0, 0, 1}, fan(90, {1, 3}), min_rad));
  EXPECT_FALSE(wedges_consistent({0, 0, 0}, {0, 0, 1}, fan(90, {2, 1}), min_rad));
  auto on_axis = fan(90);
  on_axis[1].third = {0, 0, 0.5};
  EXPECT_FALSE(wedges_consistent({0, 0, 0}, {0, 0, 1}, on_axis, min_rad));
}

TEST(WedgeOrder, FanOrderStateIsOrderThenWidthInOneSort) {
  const double deg = 3.14159265358979323846 / 180;
  EXPECT_EQ(fan_order_state({0, 0, 0}, {0, 0, 1}, three_wedges(120), 2 * deg), 2);
  EXPECT_EQ(fan_order_state({0, 0, 0}, {0, 0, 1}, three_wedges(120), 0), 1);
  EXPECT_EQ(fan_order_state({0, 0, 0}, {0, 0, 1}, three_wedges(200), 50 * deg), 1);  // 40 deg wedge
  EXPECT_EQ(fan_order_state({0, 0, 0}, {0, 0, 1}, three_wedges(200), 30 * deg), 2);
  EXPECT_EQ(fan_order_state({0, 0, 0}, {0, 0, 1}, three_wedges(300), 2 * deg), -1);
  EXPECT_EQ(fan_order_state({0, 0, 0}, {0, 0, 0}, three_wedges(120), 2 * deg), -1);  // no axis
}

TEST(WedgeOrder, ExtractedAndSmoothedSurfacesHaveNone) {
  for (const auto& v : {testing::eight_labels_in_a_cell(), testing::checkerboard(4), testing::diagonal_contacts(),
                        core::make_liver_phantom(32)}) {
    auto m = core::extract_surface(v).value();
    EXPECT_TRUE(find_wedge_violations(m).empty());
    // The paper's Taubin filter folds none of these.
    SurfaceMesh taubin = m;
    core::SmoothOptions to;
    to.method = core::SmoothMethod::kTaubin;
    ASSERT_TRUE(core::smooth_surface(taubin, to).ok());
    EXPECT_TRUE(find_wedge_violations(taubin).empty());
    // The default windowed sinc may fold a junction fan on the coarse liver phantom (1 edge at
    // 32^3, where the vessel's junction loops are a few voxels round); the repair, as the
    // pipeline runs it, unfolds every one.
    const std::vector<Vec3> raw = m.points;
    ASSERT_TRUE(core::smooth_surface(m, core::SmoothOptions{}).ok());
    auto repaired = repair_self_intersections(m, raw);
    ASSERT_TRUE(repaired.ok()) << repaired.status().message();
    EXPECT_TRUE(find_wedge_violations(m).empty());
    EXPECT_TRUE(find_self_intersections(m).empty());
  }
}

TEST(WedgeOrder, RepairUnfoldsAFoldedFan) {
  // 8 labels in one cell: an interface vertex is pushed until a junction fan around one of its
  // edges folds (found by search), then repaired.
  auto m = core::extract_surface(testing::eight_labels_in_a_cell()).value();
  const std::vector<Vec3> raw = m.points;
  ASSERT_TRUE(find_wedge_violations(m).empty());
  // Fold: move one interface vertex next to a junction edge across the neighbouring patch.
  const auto folds_before = find_wedge_violations(m).size();
  EXPECT_EQ(folds_before, 0u);
  bool folded = false;
  for (std::size_t v = 0; v < m.points.size() && !folded; ++v) {
    if (m.node_classes[v] != NodeClass::kInterface) continue;
    const Vec3 keep = m.points[v];
    for (int a = 0; a < 3 && !folded; ++a)
      for (double d : {-0.9, 0.9}) {
        m.points[v] = keep;
        m.points[v][a] += d;
        if (!find_wedge_violations(m).empty()) {
          folded = true;
          break;
        }
      }
    if (!folded) m.points[v] = keep;
  }
  ASSERT_TRUE(folded);
  auto repaired = repair_self_intersections(m, raw);

  ASSERT_TRUE(repaired.ok()) << repaired.status().message();
  EXPECT_GT(repaired->initial_folded_edges, 0);
  EXPECT_TRUE(find_wedge_violations(m).empty());
}

// Three triangles on the edge (0,0,0)-(0,0,1) with their third vertices at 0, 10 and 180
// degrees about it: label 2 fills the 10-degree wedge, label 1 the 170-degree one, background
// the rest. Only label 2's wedge is narrower than 30 degrees.
TEST(WedgeOrder, NarrowWedgesListsTheThinRegionWithItsAngle) {
  SurfaceMesh m;
  const double r = 10 * M_PI / 180;
  m.points = {{0, 0, 0}, {0, 0, 1}, {1, 0, 0.5}, {std::cos(r), std::sin(r), 0.5}, {-1, 0, 0.5}};
  // Each runs 0 -> 1: labels[1] faces the wedge of increasing angle.
  m.triangles = {{0, 1, 2}, {0, 1, 3}, {0, 1, 4}};
  m.labels = {{0, 2}, {2, 1}, {1, 0}};
  ASSERT_TRUE(find_wedge_violations(m).empty());
  const auto w = narrow_wedges(m, 30);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].a, 0);
  EXPECT_EQ(w[0].b, 1);
  EXPECT_EQ(w[0].label, 2);
  EXPECT_NEAR(w[0].angle_deg, 10, 1e-9);
  const auto all = narrow_wedges(m, 360);  // label 1's 170 degrees too, never the background's
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[1].label, 1);
  EXPECT_NEAR(all[1].angle_deg, 170, 1e-9);
  // A two-triangle edge: the inner dihedral angle of the region (a 60-degree crease here).
  SurfaceMesh crease;
  const double c = 60 * M_PI / 180;
  crease.points = {{0, 0, 0}, {0, 0, 1}, {1, 0, 0.5}, {std::cos(c), std::sin(c), 0.5}};
  crease.triangles = {{0, 1, 2}, {1, 0, 3}};
  crease.labels = {{0, 3}, {0, 3}};  // label 3 in front of both: between them, on the 60-degree side
  const auto cw = narrow_wedges(crease, 90);
  ASSERT_EQ(cw.size(), 1u);
  EXPECT_EQ(cw[0].label, 3);
  EXPECT_NEAR(cw[0].angle_deg, 60, 1e-9);
}

TEST(WedgeOrder, ValidationReportsAFold) {
  // 8 labels in a cell: push the cell centre far along a diagonal so that the junction fans
  // around the centre's edges fold over.
  auto v = testing::eight_labels_in_a_cell();
  auto m = core::extract_surface(v).value();
  const Vec3 centre = v.index_to_physical(1.5, 1.5, 1.5);
  bool moved = false;
  for (auto& p : m.points) {
    if (p == centre) {
      p = {centre[0] + 0.9, centre[1] + 0.2, centre[2] + 0.05};
      moved = true;
    }
  }
  ASSERT_TRUE(moved);
  const auto report = validate_surface(m);
  EXPECT_FALSE(report.wedge_violations.empty());
  EXPECT_FALSE(report.ok());
}

// The local update after moves gives exactly what a full recount gives: on the smoothed liver
// phantom (many narrow wedges at its junctions), rounds of random small moves of a few
// hundred vertices each.
TEST(WedgeOrder, NarrowWedgesAfterMovesMatchesAFullRecount) {
  SurfaceMesh m = core::extract_surface(core::make_liver_phantom(40)).value();
  ASSERT_TRUE(core::smooth_surface(m, core::SmoothOptions{}).ok());
  const core::Csr vt = core::vertex_triangles(m);
  std::vector<Wedge> narrow = narrow_wedges(m, 45);
  ASSERT_GT(narrow.size(), 100u);
  std::uint32_t state = 12345;
  auto next = [&] {
    state = state * 1664525u + 1013904223u;
    return state;
  };
  std::size_t changed_total = 0;
  for (int round = 0; round < 5; ++round) {
    std::vector<std::int32_t> moved;
    // Half of them at vertices of narrow wedges, where the list must change.
    for (int k = 0; k < 300; ++k) {
      const std::int32_t v = k % 2 == 0 ? narrow[next() % narrow.size()].a
                                        : static_cast<std::int32_t>(next() % m.points.size());
      for (double& x : m.points[v]) x += (static_cast<double>(next() % 2001) / 1000.0 - 1.0) * 0.3;
      moved.push_back(v);
    }
    const std::vector<Wedge> updated = narrow_wedges_after_moves(m, 45, narrow, moved, vt);
    const std::vector<Wedge> full = narrow_wedges(m, 45);
    ASSERT_EQ(updated.size(), full.size()) << "round " << round;
    for (std::size_t i = 0; i < full.size(); ++i) {
      EXPECT_EQ(updated[i].a, full[i].a);
      EXPECT_EQ(updated[i].b, full[i].b);
      EXPECT_EQ(updated[i].label, full[i].label);
      EXPECT_EQ(updated[i].angle_deg, full[i].angle_deg);
    }
    std::size_t same = 0;
    for (std::size_t i = 0; i < std::min(full.size(), narrow.size()); ++i)
      same += full[i].a == narrow[i].a && full[i].b == narrow[i].b && full[i].angle_deg == narrow[i].angle_deg;
    changed_total += full.size() - same;
    narrow = full;
  }
  EXPECT_GT(changed_total, 50u);  // the moves did change the list
}

}  // namespace
}  // namespace labelmesh::meshing
