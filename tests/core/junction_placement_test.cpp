// Domain-junction start positions (core/junction_placement.h), measured against analytic
// phantoms whose true boundary is known: the raw domain-junction nodes of a ball cut by planes lie
// inside the sphere on average, the placed ones on it; at the crease of two touching balls, where
// the rule would be wrong, the nodes are left alone.
#include "labelmesh/core/junction_placement.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "labelmesh/core/analytic_phantoms.h"
#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/smooth.h"

namespace labelmesh {
namespace {

SurfaceMesh extract(const LabelVolume& v) {
  auto r = core::extract_surface(v);
  EXPECT_TRUE(r.ok()) << r.status().message();
  return std::move(r).value();
}

// Mean signed distance (in voxels of the smallest spacing; negative inside) of the
// domain-junction nodes of `m` from the cut ball's sphere (centre: the grid centre, radius
// 0.4 n voxels of the first axis, as make_cut_ball_phantom documents).
double mean_junction_offset(const SurfaceMesh& m, const core::AnalyticPhantom& ph, int n) {
  const auto& v = ph.volume;
  const Vec3 c{0.5 * (v.dims[0] - 1) * v.spacing[0], 0.5 * (v.dims[1] - 1) * v.spacing[1],
               0.5 * (v.dims[2] - 1) * v.spacing[2]};
  const double r = 0.4 * n * v.spacing[0];
  const double voxel = std::min({v.spacing[0], v.spacing[1], v.spacing[2]});
  double sum = 0;
  int count = 0;
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    if (m.node_classes[i] != NodeClass::kDomainJunction) continue;
    const Vec3& p = m.points[i];
    sum += std::sqrt((p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]) + (p[2] - c[2]) * (p[2] - c[2])) - r;
    ++count;
  }
  EXPECT_GT(count, 500);
  return sum / std::max(count, 1) / voxel;
}

SurfaceMesh with_offsets(SurfaceMesh m, const std::vector<core::StartOffset>& offsets) {
  for (const auto& o : offsets)
    for (int a = 0; a < 3; ++a) m.points[o.node][a] += o.offset[a];
  return m;
}

SurfaceMesh smoothed(const SurfaceMesh& raw, const LabelVolume& v, bool place) {
  SurfaceMesh m = raw;
  core::SmoothOptions o;
  o.set_voxel_frame(v);
  if (place) o.start_offsets = core::domain_junction_offsets(raw, v);
  const Status st = core::smooth_surface(m, o);
  EXPECT_TRUE(st.ok()) << st.message();
  return m;
}

TEST(JunctionPlacement, CutBallCurvesStartAndEndOnTheSphere) {
  for (const Vec3 spacing : {Vec3{1, 1, 1}, Vec3{0.6, 0.6, 1.3}}) {
    const int n = 80;
    const auto ph = core::make_cut_ball_phantom(n, spacing);
    const SurfaceMesh raw = extract(ph.volume);
    const auto offsets = core::domain_junction_offsets(raw, ph.volume);
    int dj = 0;
    for (const auto c : raw.node_classes) dj += c == NodeClass::kDomainJunction;
    // A T everywhere (planes ending on a smooth sphere). The nodes that get no offset are those
    // already at the half crossing (e.g. an edge mid-point between two material and two
    // background voxels): measured 971 of 1,740 and 898 of 1,426 get one (isotropic / thick).
    EXPECT_GT(static_cast<int>(offsets.size()), dj / 3) << spacing[2];
    // Measured at n = 80, mean signed offset in voxels (isotropic / thick slices): raw -0.129 /
    // -0.169, placed -0.002 / -0.029, smoothed from the lattice -0.117 / -0.184, smoothed from
    // the placed nodes -0.006 / -0.055.
    const double raw_offset = mean_junction_offset(raw, ph, n);
    EXPECT_LT(raw_offset, -0.1) << spacing[2];
    EXPECT_GT(mean_junction_offset(with_offsets(raw, offsets), ph, n), -0.06) << spacing[2];
    EXPECT_LT(mean_junction_offset(smoothed(raw, ph.volume, false), ph, n), -0.1) << spacing[2];
    EXPECT_GT(mean_junction_offset(smoothed(raw, ph.volume, true), ph, n), -0.08) << spacing[2];
    // At most half a voxel along each image axis, sorted by node, only domain-junction nodes.
    for (std::size_t k = 0; k < offsets.size(); ++k) {
      const auto& o = offsets[k];
      EXPECT_EQ(raw.node_classes[o.node], NodeClass::kDomainJunction);
      if (k > 0) EXPECT_LT(offsets[k - 1].node, o.node);
      for (int a = 0; a < 3; ++a) EXPECT_LE(std::abs(o.offset[a]), 0.5 * spacing[a] + 1e-12);
    }
  }
}

TEST(JunctionPlacement, CreaseOfTouchingBallsIsLeftOnTheLattice) {
  // Two balls that touch: the outer boundary has a 96-degree concave crease along the curve,
  // where the material indicator's half crossing lies outside the true curve.
  const auto ph = core::make_touching_balls_phantom(80);
  const SurfaceMesh raw = extract(ph.volume);
  int dj = 0;
  for (const auto c : raw.node_classes) dj += c == NodeClass::kDomainJunction;
  ASSERT_GT(dj, 200);
  const auto offsets = core::domain_junction_offsets(raw, ph.volume);
  EXPECT_LT(static_cast<int>(offsets.size()), dj / 20);  // measured: 0 of 526 at n = 128
}

TEST(JunctionPlacement, SameOffsetsForAnyThreadCount) {
  const auto ph = core::make_cut_ball_phantom(64);
  const SurfaceMesh raw = extract(ph.volume);
  const auto one = core::domain_junction_offsets(raw, ph.volume, 1);
  ASSERT_FALSE(one.empty());
  for (int threads : {2, 5}) {
    const auto other = core::domain_junction_offsets(raw, ph.volume, threads);
    ASSERT_EQ(other.size(), one.size());
    for (std::size_t k = 0; k < one.size(); ++k) {
      EXPECT_EQ(other[k].node, one[k].node);
      EXPECT_EQ(other[k].offset, one[k].offset);
    }
  }
}

TEST(JunctionPlacement, SmoothingRejectsAnOffsetOutsideTheMesh) {
  const auto ph = core::make_cut_ball_phantom(24);
  SurfaceMesh m = extract(ph.volume);
  core::SmoothOptions o;
  o.start_offsets = {{static_cast<std::int32_t>(m.points.size()), {0.1, 0, 0}}};
  EXPECT_EQ(core::smooth_surface(m, o).code(), StatusCode::kInvalidArgument);
  o.start_offsets = {{-1, {0.1, 0, 0}}};
  EXPECT_EQ(core::smooth_surface(m, o).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace labelmesh
