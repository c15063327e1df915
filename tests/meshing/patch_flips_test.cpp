// Tests of the edge flips inside interface patches (meshing/patch_flips.h): a hand-built case
// with a known answer, the refusals, and the smoothed and simplified cut-ball phantom (three
// oblique planes through a ball: junction curves, four labels on a line), on which every
// guarantee of the surface must survive.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "labelmesh/core/analytic_phantoms.h"
#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/smooth.h"
#include "labelmesh/meshing/patch_flips.h"
#include "labelmesh/meshing/repair.h"
#include "labelmesh/meshing/simplify.h"
#include "labelmesh/meshing/validate.h"
#include "labelmesh/meshing/wedge_order.h"

namespace labelmesh::meshing {
namespace {

double min_angle_deg(const SurfaceMesh& m, const Triangle& t) {
  double best = 180;
  for (int c = 0; c < 3; ++c) {
    const Vec3 &a = m.points[t[c]], &b = m.points[t[(c + 1) % 3]], &d = m.points[t[(c + 2) % 3]];
    const Vec3 u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v{d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    const double cosv = (u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) /
                        std::sqrt((u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
    best = std::min(best, std::acos(std::clamp(cosv, -1.0, 1.0)) * 180 / M_PI);
  }
  return best;
}

// Edge (a < b) -> number of triangles on it.
std::map<std::pair<std::int32_t, std::int32_t>, int> edge_counts(const SurfaceMesh& m) {
  std::map<std::pair<std::int32_t, std::int32_t>, int> e;
  for (const Triangle& t : m.triangles)
    for (int c = 0; c < 3; ++c) ++e[{std::min(t[c], t[(c + 1) % 3]), std::max(t[c], t[(c + 1) % 3])}];
  return e;
}

// A pyramid of label 1 over a rhombus base (diagonals 6 and 2), the base split along its long
// diagonal 0-2: two 18.4-degree triangles. Outward-wound.
SurfaceMesh rhombus_pyramid(double lift_1 = 0) {
  SurfaceMesh m;
  m.points = {{3, 0, 0}, {0, 1, lift_1}, {-3, 0, 0}, {0, -1, 0}, {0, 0, 2}};
  m.triangles = {{0, 2, 1}, {0, 3, 2}, {0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
  m.labels.assign(m.triangles.size(), LabelPair{1, 0});
  return m;
}

TEST(PatchFlips, FlipsTheLongDiagonalOfAFlatRhombus) {
  SurfaceMesh m = rhombus_pyramid();
  const SurfaceMesh before = m;
  auto r = flip_patch_edges(m, PatchFlipOptions{});
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->flips, 1);
  EXPECT_EQ(r->flips_undone, 0);
  const auto edges = edge_counts(m);
  EXPECT_EQ(edges.count({0, 2}), 0u);
  ASSERT_EQ(edges.count({1, 3}), 1u);
  EXPECT_EQ(edges.at({1, 3}), 2);
  EXPECT_EQ(m.points, before.points);  // no vertex moves
  EXPECT_NEAR(r->min_angle_deg_before, std::atan(1.0 / 3) * 180 / M_PI, 1e-9);
  double base_min = 180;
  for (int t : {0, 1}) base_min = std::min(base_min, min_angle_deg(m, m.triangles[t]));
  EXPECT_NEAR(base_min, std::atan(3.0 / 4) * 180 / M_PI, 1e-9);  // 36.87 degrees
  EXPECT_NEAR(core::enclosed_volume_per_label(m).at(1), core::enclosed_volume_per_label(before).at(1), 1e-12);
  for (const auto& [l, open] : core::open_edges_per_label(m)) EXPECT_EQ(open, 0) << l;
  EXPECT_NEAR(r->volume_moved_mm3, 0, 1e-12);
}

TEST(PatchFlips, RefusesFoldedPairsAndOtherLabelPairs) {
  {
    SurfaceMesh m = rhombus_pyramid(1.5);  // the base folds by ~56 degrees along 0-2
    const SurfaceMesh before = m;
    auto r = flip_patch_edges(m, PatchFlipOptions{});
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->flips, 0);
    EXPECT_EQ(m.triangles, before.triangles);
  }
  {
    SurfaceMesh m = rhombus_pyramid();
    m.labels[1] = LabelPair{1, 2};  // the two base triangles are in different patches
    m.labels[4] = m.labels[5] = LabelPair{1, 2};
    const SurfaceMesh before = m;
    auto r = flip_patch_edges(m, PatchFlipOptions{});
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(m.triangles, before.triangles);
  }
  {
    SurfaceMesh m = rhombus_pyramid();
    m.node_classes.assign(m.points.size(), NodeClass::kDomain);
    m.node_classes[3] = NodeClass::kFrozen;
    const SurfaceMesh before = m;
    auto r = flip_patch_edges(m, PatchFlipOptions{});
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(m.triangles, before.triangles);
  }
  {
    SurfaceMesh m = rhombus_pyramid();
    m.triangles[0][0] = 7;
    EXPECT_EQ(flip_patch_edges(m, PatchFlipOptions{}).status().code(), StatusCode::kInvalidArgument);
  }
}

// The cut ball at 48^3, smoothed and simplified as the pipeline does.
SurfaceMesh simplified_cut_ball() {
  const auto phantom = core::make_cut_ball_phantom(48);
  auto raw = core::extract_surface(phantom.volume);
  EXPECT_TRUE(raw.ok());
  const std::vector<Vec3> lattice = raw->points;
  core::SmoothOptions so;
  so.set_voxel_frame(phantom.volume);
  EXPECT_TRUE(core::smooth_surface(*raw, so).ok());
  EXPECT_TRUE(repair_self_intersections(*raw, lattice).ok());
  SimplifyOptions sim;
  sim.max_error = 0.5;
  EXPECT_TRUE(simplify_surface(*raw, sim).ok());
  return *raw;
}

TEST(PatchFlips, KeepsEveryGuaranteeOfASimplifiedPhantomSurface) {
  SurfaceMesh m = simplified_cut_ball();
  ASSERT_TRUE(find_self_intersections(m).empty());
  const SurfaceMesh before = m;
  PatchFlipOptions o;
  o.max_deviation = 0.1;
  auto r = flip_patch_edges(m, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_GT(r->flips, 50) << "the simplified surface has pairs worth flipping";
  // Nothing but the diagonals inside patches changed.
  EXPECT_EQ(m.points, before.points);
  EXPECT_EQ(m.node_classes, before.node_classes);
  EXPECT_EQ(core::triangles_per_label_pair(m), core::triangles_per_label_pair(before));
  std::set<std::pair<std::int32_t, std::int32_t>> junction_before, junction_after;
  for (const auto& [e, n] : edge_counts(before))
    if (n >= 3) junction_before.insert(e);
  for (const auto& [e, n] : edge_counts(m)) {
    if (!junction_before.count(e)) EXPECT_LE(n, 2) << "a flip made a non-manifold edge";
    if (n >= 3) junction_after.insert(e);
  }
  EXPECT_EQ(junction_after, junction_before);
  for (const auto& [l, open] : core::open_edges_per_label(m)) EXPECT_EQ(open, 0) << "label " << l;
  EXPECT_TRUE(find_self_intersections(m).empty());
  EXPECT_TRUE(find_wedge_violations(m).empty());
  EXPECT_TRUE(find_degenerate_triangles(m).empty());
  // Per-label volume: each flip sweeps a tetrahedron at most 0.1 mm high.
  const auto v0 = core::enclosed_volume_per_label(before), v1 = core::enclosed_volume_per_label(m);
  for (const auto& [l, v] : v0) EXPECT_NEAR(v1.at(l), v, 0.002 * v) << "label " << l;
  // Better triangles: fewer small angles, and the worst no worse.
  const auto small = [](const SurfaceMesh& s, double deg) {
    int n = 0;
    for (const Triangle& t : s.triangles) n += min_angle_deg(s, t) < deg;
    return n;
  };
  EXPECT_LT(small(m, 20), small(before, 20) * 85 / 100) << small(m, 20) << " vs " << small(before, 20);
  EXPECT_GE(r->min_angle_deg_after, r->min_angle_deg_before - 1e-9);
  // Flipping again finds (almost) nothing more: the rounds ran to the end.
  auto again = flip_patch_edges(m, o);
  ASSERT_TRUE(again.ok());
  EXPECT_LE(again->flips, r->flips / 50);
}

}  // namespace
}  // namespace labelmesh::meshing
