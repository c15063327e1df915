// Tests of the sliver pass (tetra::remove_slivers) on synthetic volumes and the phantom, for both
// methods: every surface triangle remains a tet face between the same labels (matched by vertex
// positions, independently of the pass's own check), every label keeps its volume (the volume
// its surface encloses, to 1e-9 relative), tets stay positive, and the worst dihedral angles do
// not get worse while the number of bad tets goes down.
#include "labelmesh/tetra/sliver_pass.h"

#include <gtest/gtest.h>

#include "conformity.h"

#include "labelmesh/core/parallel.h"

#include <algorithm>
#include <array>
#include <map>
#include <vector>

#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/phantom.h"
#include "labelmesh/core/smooth.h"
#include "labelmesh/meshing/repair.h"
#include "labelmesh/tetra/tet_quality.h"
#include "labelmesh/tetra/tetrahedralize.h"
#include "smoothed_surface.h"
#include "synthetic_volumes.h"

namespace labelmesh::tetra {
namespace {

using testing_support::smoothed_surface;

TetMesh tetgen(const SurfaceMesh& s) {
  TetrahedralizeOptions o;
  o.preserve_surface = true;
  o.volume_tolerance = 1e-4;
  auto t = tetrahedralize(s, o);
  EXPECT_TRUE(t.ok()) << t.status().message();
  return t.ok() ? std::move(t).value() : TetMesh{};
}

using Corners = std::array<Vec3, 3>;
Corners corners(const Vec3& a, const Vec3& b, const Vec3& c) {
  Corners k{a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}

// For each surface triangle (by corner positions): the labels on its two sides in the tet mesh,
// 0 where no tet is. Each triangle must be a face with labels[0] behind and labels[1] in front.
void expect_conforms(const SurfaceMesh& s, const TetMesh& m) {
  std::map<Corners, std::vector<std::pair<Label, double>>> faces;  // label, side of the 4th vertex
  static const int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  for (std::size_t t = 0; t < m.tets.size(); ++t)
    for (int f = 0; f < 4; ++f) {
      const Tet& v = m.tets[t];
      faces[corners(m.points[v[kFace[f][0]]], m.points[v[kFace[f][1]]], m.points[v[kFace[f][2]]])].push_back(
          {m.labels[t], 0.0});
    }
  for (std::size_t i = 0; i < s.triangles.size(); ++i) {
    const auto& tri = s.triangles[i];
    const Vec3 &a = s.points[tri[0]], &b = s.points[tri[1]], &c = s.points[tri[2]];
    auto it = faces.find(corners(a, b, c));
    ASSERT_NE(it, faces.end()) << "surface triangle " << i << " is not a tet face";
    std::vector<Label> got;
    for (const auto& [l, side] : it->second) got.push_back(l);
    std::vector<Label> want{s.labels[i][0]};
    if (s.labels[i][1] != 0) want.push_back(s.labels[i][1]);
    std::sort(got.begin(), got.end());
    std::sort(want.begin(), want.end());
    ASSERT_EQ(got, want) << "labels around surface triangle " << i;
  }
}

void expect_volumes(const SurfaceMesh& s, const TetMesh& m) {
  const auto enclosed = core::enclosed_volume_per_label(s);
  const TetMeasures tm = measure_tets(m);
  EXPECT_EQ(tm.inverted, 0);
  for (const auto& [l, v] : enclosed) {
    ASSERT_TRUE(tm.volume_per_label.count(l)) << "label " << l;
    EXPECT_NEAR(tm.volume_per_label.at(l), v, 1e-9 * std::abs(v) + 1e-4 * 1e-4) << "label " << l;
  }
  for (const Tet& t : m.tets) {
    const TetShape sh = tet_shape(m.points[t[0]], m.points[t[1]], m.points[t[2]], m.points[t[3]]);
    ASSERT_GT(sh.volume, 0);
  }
}

std::int64_t count_bad(const TetMesh& m, double lo, double hi) {
  std::int64_t n = 0;
  for (const Tet& t : m.tets) {
    const TetShape sh = tet_shape(m.points[t[0]], m.points[t[1]], m.points[t[2]], m.points[t[3]]);
    if (sh.min_dihedral_deg < lo || sh.max_dihedral_deg > hi) ++n;
  }
  return n;
}

class SliverPass : public ::testing::TestWithParam<SliverMethod> {};

TEST_P(SliverPass, KeepsSurfaceLabelsAndVolumesOnSyntheticCases) {
  std::vector<LabelVolume> cases{testing::eight_labels_in_a_cell(), testing::diagonal_contacts()};
  if (GetParam() == SliverMethod::kInsertion) {  // CGAL is slow: its two smallest cases only
    cases.push_back(testing::nested_shells(12));
    cases.push_back(testing::thin_sheet(10));
  }
  for (const LabelVolume& v : cases) {
    const SurfaceMesh s = smoothed_surface(v);
    const TetMesh before = tetgen(s);
    ASSERT_FALSE(before.tets.empty());
    SliverPassOptions o;
    o.method = GetParam();
    SliverPassReport r;
    auto after = remove_slivers(s, before, o, &r);
    ASSERT_TRUE(after.ok()) << after.status().message();
    expect_conforms(s, *after);
    expect_volumes(s, *after);
    const TetMeasures mb = measure_tets(before), ma = measure_tets(*after);
    EXPECT_GE(std::min(ma.min_dihedral_deg, 180 - ma.max_dihedral_deg) + 1e-12,
              std::min(mb.min_dihedral_deg, 180 - mb.max_dihedral_deg));
    EXPECT_EQ(r.tets_after, static_cast<std::int64_t>(after->tets.size()));
    // The faces it reports are the returned tets' (what the surface moves then take as checked).
    std::vector<std::array<std::int32_t, 3>> faces;
    ASSERT_EQ(internal::check_conformity(s, *after, &faces), "");
    EXPECT_EQ(r.surface_faces, faces);
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, SliverPass,
                         ::testing::Values(SliverMethod::kInsertion, SliverMethod::kCgalRemeshing));

TEST(SliverPass, InsertionRemovesBadTetsOnThePhantom) {
  const SurfaceMesh s = smoothed_surface(core::make_liver_phantom(32));
  const TetMesh before = tetgen(s);
  SliverPassOptions o;
  SliverPassReport r;
  auto after = remove_slivers(s, before, o, &r);
  ASSERT_TRUE(after.ok()) << after.status().message();
  expect_conforms(s, *after);
  expect_volumes(s, *after);
  const std::int64_t bad_before = count_bad(before, 15, 160), bad_after = count_bad(*after, 15, 160);
  EXPECT_EQ(r.bad_before, bad_before);
  EXPECT_EQ(r.bad_after, bad_after);
  EXPECT_FALSE(r.kept_input) << r.note;
  EXPECT_LT(bad_after, bad_before * 3 / 4) << bad_before << " -> " << bad_after;
  EXPECT_GT(r.points_added, 0);
  const TetMeasures mb = measure_tets(before), ma = measure_tets(*after);
  EXPECT_GE(std::min(ma.min_dihedral_deg, 180 - ma.max_dihedral_deg),
            std::min(mb.min_dihedral_deg, 180 - mb.max_dihedral_deg));
}

// The pass's scans over all tets (shapes, volumes, the bad tets) run in parallel chunks of
// 32,768 tets: on a mesh of several chunks the result and the report are the same for 1, 2 and
// 5 threads.
TEST(SliverPass, SameResultForAnyThreadCountOverSeveralChunks) {
  const SurfaceMesh s = smoothed_surface(core::make_liver_phantom(40));
  const TetMesh before = tetgen(s);
  ASSERT_GT(before.tets.size(), 2u * 32768u) << before.tets.size();
  SliverPassOptions o;
  o.rounds = 1;
  std::vector<TetMesh> out;
  std::vector<SliverPassReport> reports;
  for (int threads : {1, 2, 5}) {
    SliverPassReport r;
    StatusOr<TetMesh> after = InternalError("not run");
    core::with_threads(threads, [&] { after = remove_slivers(s, before, o, &r); });
    ASSERT_TRUE(after.ok()) << after.status().message();
    EXPECT_FALSE(r.kept_input) << r.note;
    EXPECT_EQ(r.bad_before, count_bad(before, 15, 160));
    out.push_back(std::move(after).value());
    reports.push_back(r);
  }
  for (std::size_t i = 1; i < out.size(); ++i) {
    EXPECT_EQ(out[i].points, out[0].points) << i;
    EXPECT_EQ(out[i].tets, out[0].tets) << i;
    EXPECT_EQ(out[i].labels, out[0].labels) << i;
    EXPECT_EQ(reports[i].bad_after, reports[0].bad_after) << i;
    EXPECT_EQ(reports[i].min_dihedral_before, reports[0].min_dihedral_before) << i;
    EXPECT_EQ(reports[i].max_dihedral_after, reports[0].max_dihedral_after) << i;
  }
}

TEST(SliverPass, LeavesTetsThatDoNotConformAsTheyAre) {
  const SurfaceMesh s = smoothed_surface(testing::eight_labels_in_a_cell());
  TetMesh t = tetgen(s);
  ASSERT_FALSE(t.tets.empty());
  t.labels[0] = t.labels[0] == 1 ? 2 : 1;  // a tet with the wrong label next to the surface...
  t.tets.pop_back();                       // ... and a missing one
  t.labels.pop_back();
  SliverPassReport report;
  auto r = remove_slivers(s, t, {}, &report);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE(report.kept_input);
  EXPECT_NE(report.note.find("do not conform"), std::string::npos) << report.note;
  EXPECT_EQ(r->tets, t.tets);  // left as it was
  EXPECT_EQ(r->labels, t.labels);
  EXPECT_TRUE(report.surface_faces.empty());  // nothing checked to hand on
}

TEST(TetShape, RegularAndFlatTets) {
  const double a = 1.0;
  const TetShape reg = tet_shape({0, 0, 0}, {a, 0, 0}, {a / 2, a * std::sqrt(3.0) / 2, 0},
                                 {a / 2, a * std::sqrt(3.0) / 6, a * std::sqrt(2.0 / 3.0)});
  EXPECT_NEAR(reg.min_dihedral_deg, 70.528779, 1e-5);
  EXPECT_NEAR(reg.max_dihedral_deg, 70.528779, 1e-5);
  EXPECT_NEAR(reg.aspect_ratio, 1.0, 1e-12);
  EXPECT_NEAR(reg.scaled_jacobian, 1.0, 1e-12);
  EXPECT_NEAR(reg.radius_edge, std::sqrt(6.0) / 4, 1e-12);
  // A sliver: four nearly coplanar points of a square.
  const TetShape sl = tet_shape({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 1e-3});
  EXPECT_LT(sl.min_dihedral_deg, 1);
  EXPECT_GT(sl.max_dihedral_deg, 179);
  EXPECT_GT(sl.aspect_ratio, 100);
  EXPECT_LT(sl.scaled_jacobian, 0.01);
}

}  // namespace
}  // namespace labelmesh::tetra
