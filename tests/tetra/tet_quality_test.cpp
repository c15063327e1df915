// Tests of measure_tets on tets with known angles and ratios.
#include "labelmesh/tetra/tet_quality.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "labelmesh/core/parallel.h"

namespace labelmesh::tetra {
namespace {

TEST(TetQuality, RegularTet) {
  TetMesh m;
  m.points = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  m.tets = {{0, 1, 2, 3}};
  m.labels = {5};
  // Make it positively oriented for the test's assumption.
  const auto& p = m.points;
  auto s = [](const Vec3& a, const Vec3& b) { return Vec3{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; };
  const Vec3 a = s(p[1], p[0]), b = s(p[2], p[0]), c = s(p[3], p[0]);
  const double det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                     a[2] * (b[0] * c[1] - b[1] * c[0]);
  if (det < 0) std::swap(m.tets[0][2], m.tets[0][3]);
  const TetMeasures q = measure_tets(m);
  EXPECT_EQ(q.tets, 1);
  EXPECT_EQ(q.inverted, 0);
  EXPECT_EQ(q.count_per_label.at(5), 1);
  EXPECT_NEAR(q.volume_per_label.at(5), 8.0 / 3.0, 1e-12);  // edge 2*sqrt(2): a^3 / (6 sqrt 2)
  const double dihedral = std::acos(1.0 / 3.0) * 180.0 / M_PI;  // 70.53 degrees
  EXPECT_NEAR(q.min_dihedral_deg, dihedral, 1e-9);
  EXPECT_NEAR(q.max_dihedral_deg, dihedral, 1e-9);
  EXPECT_NEAR(q.max_radius_edge, std::sqrt(6.0) / 4.0, 1e-12);
}

TEST(TetQuality, CornerTetAndInverted) {
  TetMesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.tets = {{0, 1, 2, 3}, {0, 2, 1, 3}};
  m.labels = {1, 2};
  const TetMeasures q = measure_tets(m);
  EXPECT_EQ(q.inverted, 1);  // the second is negatively oriented
  EXPECT_NEAR(q.volume_per_label.at(1), 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(q.volume_per_label.at(2), -1.0 / 6.0, 1e-15);
  // Right-angle corner: three 90 degree dihedrals at the axes, the others acos(1/sqrt 3) = 54.7.
  EXPECT_NEAR(q.max_dihedral_deg, 90.0, 1e-9);
  EXPECT_NEAR(q.min_dihedral_deg, std::acos(1.0 / std::sqrt(3.0)) * 180.0 / M_PI, 1e-9);
  // Circumradius sqrt(3)/2, shortest edge 1.
  EXPECT_NEAR(q.max_radius_edge, std::sqrt(3.0) / 2.0, 1e-12);
}

// Over several of measure_tets' chunks (32,768 tets each): labels in runs and alternating, an
// inverted tet in the last chunk. The figures are those of one serial pass (tet_shape per tet),
// and exactly the same for 1, 2 and 5 threads.
TEST(TetQuality, MeasureTetsOverManyChunksIsTheSerialPassForAnyThreadCount) {
  TetMesh m;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 110000;
  for (int t = 0; t < n; ++t) {
    const auto base = static_cast<std::int32_t>(m.points.size());
    const Vec3 c{0.01 * t, 0, 0};
    m.points.push_back({c[0], c[1], c[2]});
    m.points.push_back({c[0] + 1 + 0.3 * u(rng), c[1] + 0.3 * u(rng), c[2] + 0.3 * u(rng)});
    m.points.push_back({c[0] + 0.3 * u(rng), c[1] + 1 + 0.3 * u(rng), c[2] + 0.3 * u(rng)});
    m.points.push_back({c[0] + 0.3 * u(rng), c[1] + 0.3 * u(rng), c[2] + 1 + 0.3 * u(rng)});
    m.tets.push_back(t == n - 5 ? Tet{base, base + 2, base + 1, base + 3} : Tet{base, base + 1, base + 2, base + 3});
    m.labels.push_back(t < 50000 ? 3 : (t % 2 == 0 ? 1 : 9));
  }
  std::map<Label, std::int64_t> count;
  std::map<Label, double> volume;
  double lo = 180, hi = 0, ratio = 0;
  std::int64_t inverted = 0;
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    const Tet& v = m.tets[t];
    const TetShape sh = tet_shape(m.points[v[0]], m.points[v[1]], m.points[v[2]], m.points[v[3]]);
    ++count[m.labels[t]];
    volume[m.labels[t]] += sh.volume;
    if (!(sh.volume > 0)) {
      ++inverted;
      continue;
    }
    lo = std::min(lo, sh.min_dihedral_deg);
    hi = std::max(hi, sh.max_dihedral_deg);
    ratio = std::max(ratio, sh.radius_edge);
  }
  ASSERT_EQ(inverted, 1);
  std::vector<TetMeasures> q;
  for (int threads : {1, 2, 5}) {
    q.emplace_back();
    core::with_threads(threads, [&] { q.back() = measure_tets(m); });
  }
  EXPECT_EQ(q[0].tets, n);
  EXPECT_EQ(q[0].inverted, 1);
  EXPECT_EQ(q[0].count_per_label, count);
  ASSERT_EQ(q[0].volume_per_label.size(), volume.size());
  for (const auto& [l, v] : volume) EXPECT_NEAR(q[0].volume_per_label.at(l), v, 1e-9 * std::abs(v)) << l;
  EXPECT_EQ(q[0].min_dihedral_deg, lo);
  EXPECT_EQ(q[0].max_dihedral_deg, hi);
  EXPECT_EQ(q[0].max_radius_edge, ratio);
  for (std::size_t i = 1; i < q.size(); ++i) {
    EXPECT_EQ(q[i].count_per_label, q[0].count_per_label) << i;
    EXPECT_EQ(q[i].volume_per_label, q[0].volume_per_label) << i;  // bit for bit
    EXPECT_EQ(q[i].min_dihedral_deg, q[0].min_dihedral_deg) << i;
    EXPECT_EQ(q[i].max_dihedral_deg, q[0].max_dihedral_deg) << i;
    EXPECT_EQ(q[i].max_radius_edge, q[0].max_radius_edge) << i;
    EXPECT_EQ(q[i].inverted, q[0].inverted) << i;
  }
}

// tet_range's figures are tet_shape's, bit for bit: on random tets of either orientation, on
// slivers (a fourth point near the plane of three) and on needles (two points nearly coincident).
TEST(TetQuality, RangeGivesTheShapesExtremesAndRatio) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto point = [&] { return Vec3{u(rng), u(rng), u(rng)}; };
  int positive = 0, slivers = 0;
  for (int i = 0; i < 20000; ++i) {
    Vec3 p[4] = {point(), point(), point(), point()};
    if (i % 3 == 1) {  // a sliver: the fourth point near the plane through the first three
      const double w = 0.5 + 0.25 * u(rng);
      for (int a = 0; a < 3; ++a) p[3][a] = w * p[0][a] + 0.3 * p[1][a] + (0.7 - w) * p[2][a] + 1e-4 * u(rng);
    } else if (i % 3 == 2) {  // a needle
      for (int a = 0; a < 3; ++a) p[1][a] = p[0][a] + 1e-6 * u(rng);
    }
    const TetShape s = tet_shape(p[0], p[1], p[2], p[3]);
    const TetRange r = tet_range(p[0], p[1], p[2], p[3]);
    ASSERT_EQ(r.volume, s.volume) << i;
    ASSERT_EQ(r.min_dihedral_deg, s.min_dihedral_deg) << i;
    ASSERT_EQ(r.max_dihedral_deg, s.max_dihedral_deg) << i;
    ASSERT_EQ(r.radius_edge, s.radius_edge) << i;
    positive += s.volume > 0;
    slivers += s.volume > 0 && s.min_dihedral_deg < 1;
  }
  EXPECT_GT(positive, 5000);
  EXPECT_GT(slivers, 1000);
}

TEST(TetQuality, EmptyMesh) {
  const TetMeasures q = measure_tets(TetMesh{});
  EXPECT_EQ(q.tets, 0);
  EXPECT_EQ(q.max_radius_edge, 0);
}

// A bad tet's reason names its frozen vertices (contacts the paper freezes) and the option that
// removes them; without node classes, or with none frozen, it does not.
TEST(TetQuality, BadTetReasonNamesFrozenVertices) {
  SurfaceMesh s;
  s.points = {{0, 0, 0}, {2, 0, 0}, {1, 2, 0}};
  s.triangles = {{0, 1, 2}};
  s.labels = {{1, 0}};
  TetMesh t;
  t.points = {s.points[0], s.points[1], s.points[2], {1, 0.6, -0.05}};
  t.tets = {{0, 2, 1, 3}};
  t.labels = {1};
  ASSERT_GT(tet_shape(t.points[0], t.points[2], t.points[1], t.points[3]).volume, 0);
  const auto plain = measure_quality(s, t, QualityOptions{});
  ASSERT_EQ(plain.bad_tets.size(), 1u);
  EXPECT_EQ(plain.bad_tets[0].frozen_vertices, 0);
  EXPECT_EQ(plain.bad_tets[0].reason.find("frozen"), std::string::npos);
  s.node_classes = {NodeClass::kDomain, NodeClass::kFrozen, NodeClass::kDomain};
  const auto marked = measure_quality(s, t, QualityOptions{});
  ASSERT_EQ(marked.bad_tets.size(), 1u);
  EXPECT_EQ(marked.bad_tets[0].frozen_vertices, 1);
  EXPECT_EQ(marked.bad_tets[0].surface_vertices, 3);
  EXPECT_NE(marked.bad_tets[0].reason.find("1 vertex is frozen"), std::string::npos) << marked.bad_tets[0].reason;
  EXPECT_NE(marked.bad_tets[0].reason.find("--resolve-contacts"), std::string::npos);
}

}  // namespace
}  // namespace labelmesh::tetra
