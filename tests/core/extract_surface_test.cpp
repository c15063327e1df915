#include "labelmesh/core/extract_surface.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/phantom.h"
#include "synthetic_volumes.h"

namespace labelmesh {
namespace {

using core::extract_surface;

std::map<Label, std::int64_t> voxel_counts(const LabelVolume& v) {
  std::map<Label, std::int64_t> c;
  for (Label l : v.labels)
    if (l != 0) ++c[l];
  return c;
}

SurfaceMesh extract(const LabelVolume& v, int threads = 0) {
  auto r = extract_surface(v, core::ExtractOptions{threads});
  EXPECT_TRUE(r.ok()) << r.status().message();
  return std::move(r).value();
}

// The invariants every extracted surface must satisfy.
void expect_invariants(const LabelVolume& v, const SurfaceMesh& m) {
  ASSERT_EQ(m.triangles.size(), m.labels.size());
  ASSERT_EQ(m.points.size(), m.node_classes.size());
  // Label pair convention.
  for (const auto& lp : m.labels) {
    EXPECT_NE(lp[0], lp[1]);
    EXPECT_NE(lp[0], 0);
    if (lp[1] != 0) EXPECT_LT(lp[0], lp[1]);
  }
  // Every vertex unique.
  std::vector<Vec3> pts = m.points;
  std::sort(pts.begin(), pts.end());
  EXPECT_EQ(std::adjacent_find(pts.begin(), pts.end()), pts.end()) << "duplicate vertex positions";
  // Every vertex used.
  std::vector<bool> used(m.points.size(), false);
  for (const auto& t : m.triangles)
    for (auto id : t) used[id] = true;
  EXPECT_EQ(std::count(used.begin(), used.end(), false), 0);
  // Closed regions and exact volumes.
  const auto counts = voxel_counts(v);
  const auto open = core::open_edges_per_label(m);
  const auto vol = core::enclosed_volume_per_label(m);
  EXPECT_EQ(open.size(), counts.size());
  for (const auto& [label, n] : counts) {
    ASSERT_TRUE(open.count(label)) << "label " << label << " has no surface";
    EXPECT_EQ(open.at(label), 0) << "label " << label << " is not closed";
    EXPECT_NEAR(vol.at(label), n * v.voxel_volume(), 1e-9 * n * v.voxel_volume() + 1e-9)
        << "label " << label;
  }
}

TEST(ExtractSurface, SingleVoxelIsAClosedCube) {
  auto v = testing::make_volume(1, 1, 1, [](auto, auto, auto) { return 7; });
  auto m = extract(v);
  EXPECT_EQ(m.triangles.size(), 48u);  // 6 faces x 8
  EXPECT_EQ(m.points.size(), 26u);     // 8 corners, 12 edge mid-points, 6 face centres
  expect_invariants(v, m);
  for (auto c : m.node_classes) EXPECT_EQ(c, NodeClass::kDomain);
  // Outward normals: the normal of every triangle points away from the voxel centre.
  for (const auto& t : m.triangles) {
    const Vec3 &a = m.points[t[0]], &b = m.points[t[1]], &c = m.points[t[2]];
    const Vec3 u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const Vec3 n{u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    const Vec3 centroid{(a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3, (a[2] + b[2] + c[2]) / 3};
    EXPECT_GT(n[0] * centroid[0] + n[1] * centroid[1] + n[2] * centroid[2], 0);
  }
}

TEST(ExtractSurface, EightLabelsInOneCell) {
  auto v = testing::eight_labels_in_a_cell();
  auto m = extract(v);
  expect_invariants(v, m);
  EXPECT_EQ(core::surface_labels(m).size(), 8u);
  // The cell mid-point (voxel corner at index 1.5, 1.5, 1.5) is a junction of 8 labels.
  const Vec3 centre = v.index_to_physical(1.5, 1.5, 1.5);
  auto it = std::find(m.points.begin(), m.points.end(), centre);
  ASSERT_NE(it, m.points.end());
  EXPECT_EQ(m.node_classes[it - m.points.begin()], NodeClass::kJunction);
  // 12 interior interface pairs + 8 labels' outer faces: every pair of face-adjacent labels meets.
  auto pairs = core::triangles_per_label_pair(m);
  EXPECT_EQ(pairs.size(), 12u + 8u);
  const auto counts = core::node_class_counts(m);
  EXPECT_GT(counts[static_cast<int>(NodeClass::kDomainJunction)], 0);
  EXPECT_GT(counts[static_cast<int>(NodeClass::kInterface)], 0);
}

TEST(ExtractSurface, CheckerboardOnTheBorderFreezesDiagonalContacts) {
  auto v = testing::checkerboard(4);
  auto m = extract(v);
  expect_invariants(v, m);
  const auto counts = core::node_class_counts(m);
  EXPECT_GT(counts[static_cast<int>(NodeClass::kFrozen)], 0);
}

TEST(ExtractSurface, DiagonalOnlyContactsAreFrozen) {
  auto v = testing::diagonal_contacts();
  auto m = extract(v);
  expect_invariants(v, m);
  auto cls = [&](double i, double j, double k) {
    auto it = std::find(m.points.begin(), m.points.end(), v.index_to_physical(i, j, k));
    EXPECT_NE(it, m.points.end()) << i << " " << j << " " << k;
    return it == m.points.end() ? NodeClass::kDomain : m.node_classes[it - m.points.begin()];
  };
  // Edge shared by voxels (1,1,1) and (2,2,1): x = y = 1.5, z in [0.5, 1.5].
  EXPECT_EQ(cls(1.5, 1.5, 1.0), NodeClass::kFrozen);
  EXPECT_EQ(cls(1.5, 1.5, 0.5), NodeClass::kFrozen);
  // Corner shared by (1,1,1) and (2,0,2).
  EXPECT_EQ(cls(1.5, 0.5, 1.5), NodeClass::kFrozen);
  // A face centre of an isolated face is a plain domain node.
  EXPECT_EQ(cls(0.5, 1.0, 1.0), NodeClass::kDomain);
}

TEST(ExtractSurface, ThinSheetShellsAndCavities) {
  for (const auto& v : {testing::thin_sheet(), testing::nested_shells()}) {
    auto m = extract(v);
    expect_invariants(v, m);
  }
}

TEST(ExtractSurface, LabelsOnTheBorderAndNoBackground) {
  // Every voxel labelled, two labels, touching all six image faces.
  auto v = testing::make_volume(6, 5, 4, [](auto i, auto, auto) -> Label { return i < 3 ? 3 : 1605; });
  auto m = extract(v);
  expect_invariants(v, m);
  EXPECT_EQ(core::surface_labels(m), (std::vector<Label>{3, 1605}));
}

TEST(ExtractSurface, LargeLabelValues) {
  auto v = testing::make_volume(3, 3, 3, [](auto i, auto j, auto k) -> Label {
    return (i == 1 && j == 1 && k == 1) ? 2147483647 : 1;
  });
  auto m = extract(v);
  expect_invariants(v, m);
}

TEST(ExtractSurface, AnisotropicObliqueImageInPhysicalSpace) {
  auto v = testing::split_ball(12, 4.5);
  v.spacing = {0.7, 1.1, 2.5};
  v.origin = {-30.0, 12.5, 100.0};
  // A rotation about z by 30 degrees, then about x by 20 degrees.
  const double c1 = std::cos(0.5235987755982988), s1 = std::sin(0.5235987755982988);
  const double c2 = std::cos(0.3490658503988659), s2 = std::sin(0.3490658503988659);
  // R = Rx * Rz
  v.direction = {c1, -s1, 0, c2 * s1, c2 * c1, -s2, s2 * s1, s2 * c1, c2};
  auto m = extract(v);
  expect_invariants(v, m);
  // Every vertex is an image of a half-integer index point: map back and check.
  const auto& d = v.direction;
  for (const auto& p : m.points) {
    const Vec3 q{p[0] - v.origin[0], p[1] - v.origin[1], p[2] - v.origin[2]};
    for (int a = 0; a < 3; ++a) {
      // inverse of a rotation = transpose
      const double idx = (d[a] * q[0] + d[3 + a] * q[1] + d[6 + a] * q[2]) / v.spacing[a];
      EXPECT_NEAR(idx * 2, std::round(idx * 2), 1e-9);
      EXPECT_GE(idx, -0.5 - 1e-9);
      EXPECT_LE(idx, v.dims[a] - 0.5 + 1e-9);
    }
  }
}

TEST(ExtractSurface, LeftHandedDirectionKeepsOrientation) {
  auto v = testing::split_ball(10, 3.5);
  v.direction = {-1, 0, 0, 0, 1, 0, 0, 0, 1};
  auto m = extract(v);
  expect_invariants(v, m);
}

TEST(ExtractSurface, IdenticalForAnyThreadCount) {
  auto v = core::make_liver_phantom(40);
  auto a = extract(v, 1), b = extract(v, 2), c = extract(v, 5);
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.labels, c.labels);
  EXPECT_EQ(a.triangles, c.triangles);
}

TEST(ExtractSurface, PhantomHasManyMultiLabelJunctions) {
  auto v = core::make_liver_phantom(48);
  auto m = extract(v);
  expect_invariants(v, m);
  EXPECT_EQ(core::surface_labels(m).size(), 9u);
  const auto counts = core::node_class_counts(m);
  EXPECT_GT(counts[static_cast<int>(NodeClass::kJunction)], 50);
  EXPECT_GT(counts[static_cast<int>(NodeClass::kDomainJunction)], 50);
}

TEST(ExtractSurface, RejectsBadVolumes) {
  LabelVolume empty;
  EXPECT_FALSE(extract_surface(empty).ok());
  auto v = testing::checkerboard(3);
  v.labels.pop_back();
  EXPECT_FALSE(extract_surface(v).ok());
}

}  // namespace
}  // namespace labelmesh
