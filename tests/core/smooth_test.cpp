#include "labelmesh/core/smooth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/phantom.h"
#include "synthetic_volumes.h"

namespace labelmesh {
namespace {

SurfaceMesh extract(const LabelVolume& v) {
  auto r = core::extract_surface(v);
  EXPECT_TRUE(r.ok());
  return std::move(r).value();
}

double norm(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

TEST(Smooth, DefaultsKeepEveryLabelsVolumeOnThePhantom) {
  const auto v = core::make_liver_phantom(64);
  auto m = extract(v);
  const auto before = core::enclosed_volume_per_label(m);
  ASSERT_TRUE(core::smooth_surface(m, core::SmoothOptions{}).ok());
  const auto after = core::enclosed_volume_per_label(m);
  for (const auto& [label, vol] : before) {
    EXPECT_NEAR(after.at(label) / vol, 1.0, 0.03) << "label " << label;
  }
  // Still closed: smoothing never changes connectivity.
  for (const auto& [label, open] : core::open_edges_per_label(m)) EXPECT_EQ(open, 0);
}

TEST(Smooth, RemovesTheStaircaseOfABall) {
  const int n = 24;
  const double r = 9.0, c = (n - 1) / 2.0;
  auto v = testing::make_volume(n, n, n, [&](auto i, auto j, auto k) -> Label {
    return std::hypot(std::hypot(i - c, j - c), k - c) <= r ? 1 : 0;
  });
  auto m = extract(v);
  auto spread = [&](const SurfaceMesh& s) {
    double sum = 0, sum2 = 0;
    for (const auto& p : s.points) {
      const double d = norm(p, {c, c, c});
      sum += d;
      sum2 += d * d;
    }
    const double mean = sum / s.points.size();
    return std::sqrt(sum2 / s.points.size() - mean * mean);
  };
  const double raw = spread(m);
  ASSERT_TRUE(core::smooth_surface(m, core::SmoothOptions{}).ok());
  EXPECT_LT(spread(m), 0.5 * raw) << "raw " << raw;
}

TEST(Smooth, DomainJunctionsStayOnTheOuterSurface) {
  // A ball split in two: the equator (domain-junction nodes) must stay on the sphere, not be
  // pulled inwards by the interface disc (the ridge of Figure 7 in the paper).
  const int n = 26;
  const double c = (n - 1) / 2.0, r = 10.0;
  auto v = testing::split_ball(n, r);
  auto m = extract(v);
  ASSERT_TRUE(core::smooth_surface(m, core::SmoothOptions{}).ok());
  double dj = 0, d = 0;
  int ndj = 0, nd = 0;
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    const double dist = norm(m.points[i], {c, c, c});
    if (m.node_classes[i] == NodeClass::kDomainJunction) {
      dj += dist;
      ++ndj;
    } else if (m.node_classes[i] == NodeClass::kDomain && std::abs(m.points[i][2] - c) < 3) {
      d += dist;
      ++nd;
    }
  }
  ASSERT_GT(ndj, 20);
  ASSERT_GT(nd, 20);
  EXPECT_NEAR(dj / ndj, d / nd, 0.25) << "domain-junction ring pulled off the surface";
}

TEST(Smooth, FrozenVerticesNeverMove) {
  auto v = testing::checkerboard(5);
  auto m = extract(v);
  const auto raw = m.points;
  ASSERT_TRUE(core::smooth_surface(m, core::SmoothOptions{}).ok());
  int frozen = 0, moved = 0;
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    if (m.node_classes[i] == NodeClass::kFrozen) {
      ++frozen;
      EXPECT_EQ(m.points[i], raw[i]);
    } else if (m.points[i] != raw[i]) {
      ++moved;
    }
  }
  EXPECT_GT(frozen, 0);
  EXPECT_GT(moved, 0);
}

TEST(Smooth, JunctionNodesOnlyFollowJunctionCurves) {
  // Three slabs meeting along a straight line: the junction line is straight already, so its
  // (interior) junction nodes must not leave it.
  auto v = testing::make_volume(12, 12, 12, [](auto i, auto j, auto k) -> Label {
    if (i < 1 || j < 1 || k < 1 || i > 10 || j > 10 || k > 10) return 0;
    if (j < 6) return 1;
    return i < 6 ? 2 : 3;
  });
  auto m = extract(v);
  const auto raw = m.points;
  ASSERT_TRUE(core::smooth_surface(m, core::SmoothOptions{core::SmoothMethod::kLaplacian, 10, 0.7}).ok());
  int checked = 0;
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    if (m.node_classes[i] != NodeClass::kJunction) continue;
    EXPECT_NEAR(m.points[i][0], raw[i][0], 1e-12);
    EXPECT_NEAR(m.points[i][1], raw[i][1], 1e-12);
    ++checked;
  }
  EXPECT_GT(checked, 5);
}

TEST(Smooth, VolumeCorrectionRestoresThinLabels) {
  // A one-voxel sheet and a thin tube shrink or swell under Taubin alone; the correction brings
  // every label back to its voxel volume, and without it the sheet is off by more.
  auto v = testing::thin_sheet(16);
  const auto raw = extract(v);
  const auto before = core::enclosed_volume_per_label(raw);
  auto corrected = raw, plain = raw;
  ASSERT_TRUE(core::smooth_surface(corrected, core::SmoothOptions{}).ok());
  core::SmoothOptions off;
  off.preserve_volume = false;
  ASSERT_TRUE(core::smooth_surface(plain, off).ok());
  const auto vc = core::enclosed_volume_per_label(corrected);
  const auto vp = core::enclosed_volume_per_label(plain);
  double worst_plain = 0;
  for (const auto& [label, vol] : before) {
    EXPECT_NEAR(vc.at(label) / vol, 1.0, 1e-3) << "label " << label;
    worst_plain = std::max(worst_plain, std::abs(vp.at(label) / vol - 1.0));
  }
  EXPECT_GT(worst_plain, 1e-3);
  // Junction, domain-junction and frozen nodes are not moved by the correction.
  for (std::size_t i = 0; i < raw.points.size(); ++i) {
    const auto c = raw.node_classes[i];
    if (c == NodeClass::kJunction || c == NodeClass::kDomainJunction || c == NodeClass::kFrozen) {
      EXPECT_EQ(corrected.points[i], plain.points[i]);
    }
  }
}

TEST(Smooth, IdenticalForAnyThreadCount) {
  const auto v = core::make_liver_phantom(32);
  auto a = extract(v), b = a;
  core::SmoothOptions o;
  o.threads = 1;
  ASSERT_TRUE(core::smooth_surface(a, o).ok());
  o.threads = 3;
  ASSERT_TRUE(core::smooth_surface(b, o).ok());
  EXPECT_EQ(a.points, b.points);
}

TEST(Smooth, RejectsBadParameters) {
  auto m = extract(testing::checkerboard(3));
  EXPECT_FALSE(core::smooth_surface(m, core::SmoothOptions{core::SmoothMethod::kTaubin, 5, 1.5, -0.5}).ok());
  EXPECT_FALSE(core::smooth_surface(m, core::SmoothOptions{core::SmoothMethod::kTaubin, 5, 0.5, -0.4}).ok());
  SurfaceMesh unclassified = m;
  unclassified.node_classes.clear();
  EXPECT_FALSE(core::smooth_surface(unclassified, core::SmoothOptions{}).ok());
}

}  // namespace
}  // namespace labelmesh
