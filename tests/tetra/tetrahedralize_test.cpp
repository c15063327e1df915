// Tests of the TetGen adapter on hand-made surfaces and on surfaces extracted from small label
// volumes: every label present, per-label tet volume == enclosed volume == voxel volume, no
// inverted tets, cavities not meshed, -Y keeps the surface, regional volume limits, failures
// become a Status.
#include "labelmesh/tetra/tetrahedralize.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include "quad_surface.h"
#include "synthetic_volumes.h"

#include <algorithm>
#include <map>
#include <random>
#include <set>

#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/phantom.h"
#include "labelmesh/core/smooth.h"
#include "labelmesh/meshing/repair.h"
#include "labelmesh/tetra/tet_quality.h"

namespace labelmesh::tetra {
namespace {
using testing::QuadSurface;

// Test volumes have an origin off zero, so physical placement is exercised.
template <class F>
LabelVolume make_volume(std::int64_t nx, std::int64_t ny, std::int64_t nz, F f,
                        Vec3 spacing = {1, 1, 1}) {
  return testing::make_volume(nx, ny, nz, f, spacing, {10.5, -20.25, 3.0});
}

using Face = std::array<Vec3, 3>;  // sorted corner positions

Face face_of(const Vec3& a, const Vec3& b, const Vec3& c) {
  Face f{a, b, c};
  std::sort(f.begin(), f.end());
  return f;
}

// Faces of the tet mesh between different labels or on its boundary.
std::multiset<Face> boundary_faces(const TetMesh& mesh) {
  std::map<std::array<std::int32_t, 3>, std::vector<Label>> faces;
  static const int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  for (std::size_t t = 0; t < mesh.tets.size(); ++t)
    for (const auto& f : kFace) {
      std::array<std::int32_t, 3> key{mesh.tets[t][f[0]], mesh.tets[t][f[1]], mesh.tets[t][f[2]]};
      std::sort(key.begin(), key.end());
      faces[key].push_back(mesh.labels[t]);
    }
  std::multiset<Face> out;
  for (const auto& [key, labels] : faces)
    if (labels.size() == 1 || labels[0] != labels[1])
      out.insert(face_of(mesh.points[key[0]], mesh.points[key[1]], mesh.points[key[2]]));
  return out;
}

std::multiset<Face> surface_faces(const SurfaceMesh& s) {
  std::multiset<Face> out;
  for (const auto& t : s.triangles) out.insert(face_of(s.points[t[0]], s.points[t[1]], s.points[t[2]]));
  return out;
}

// The common checks; returns the mesh.
TetMesh check_tetrahedralize(const SurfaceMesh& surface, const TetrahedralizeOptions& options,
                             const std::map<Label, double>& expected_volume = {}) {
  TetrahedralizeReport report;
  ::testing::internal::CaptureStdout();
  auto result = tetrahedralize(surface, options, &report);
  const std::string printed = ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(printed, "") << "TetGen printed something";
  EXPECT_TRUE(result.ok()) << result.status().message();
  if (!result.ok()) return {};
  const TetMesh& mesh = *result;
  EXPECT_EQ(mesh.tets.size(), mesh.labels.size());
  EXPECT_EQ(report.input_triangles, static_cast<std::int64_t>(surface.triangles.size()));
  EXPECT_NE(report.switches.find('p'), std::string::npos);

  const TetMeasures m = measure_tets(mesh);
  EXPECT_EQ(m.inverted, 0);
  EXPECT_GT(m.min_dihedral_deg, 0);
  const auto enclosed = core::enclosed_volume_per_label(surface);
  EXPECT_EQ(m.volume_per_label.size(), enclosed.size());
  for (const auto& [label, v] : enclosed) {
    EXPECT_TRUE(m.volume_per_label.count(label)) << "label " << label << " missing";
    if (!m.volume_per_label.count(label)) continue;
    EXPECT_NEAR(m.volume_per_label.at(label), v, 1e-9 * v) << "label " << label;
    EXPECT_GT(m.count_per_label.at(label), 0);
  }
  for (const auto& [label, v] : expected_volume) {
    EXPECT_TRUE(m.volume_per_label.count(label)) << "label " << label << " missing";
    if (!m.volume_per_label.count(label)) continue;
    EXPECT_NEAR(m.volume_per_label.at(label), v, 1e-9 * v) << "label " << label;
  }
  // Every point is used.
  std::vector<char> used(mesh.points.size(), 0);
  for (const auto& t : mesh.tets)
    for (auto v : t) used[v] = 1;
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0);
  if (options.preserve_surface) EXPECT_EQ(boundary_faces(mesh), surface_faces(surface));
  return mesh;
}

TEST(Tetrahedralize, CubeSplitIntoTwoLabels) {
  QuadSurface s;
  s.add_box({0, 0, 0}, {1, 1, 1}, 1, 0, false, 1);
  s.add_box({1, 0, 0}, {2, 1, 1}, 2, 0, false, 0);
  s.add_quad({1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}, 1, 2);
  TetrahedralizeOptions options;
  check_tetrahedralize(s.mesh(), options, {{1, 1.0}, {2, 1.0}});
  options.preserve_surface = true;
  check_tetrahedralize(s.mesh(), options, {{1, 1.0}, {2, 1.0}});
}

// TetGen's failed asserts abort the process it runs in; it runs in a child, so a run reports
// the failure (kTetgenFailed, exit 5 in the CLI) and this process carries on.
TEST(Tetrahedralize, TetgenAbortingIsAnErrorNotACrash) {
  QuadSurface s;
  s.add_box({0, 0, 0}, {1, 1, 1}, 1, 0);
  TetrahedralizeOptions options;
  ::setenv("LABELMESH_TEST_TETGEN_ABORTS", "1", 1);
  auto aborted = tetrahedralize(s.mesh(), options);
  ::unsetenv("LABELMESH_TEST_TETGEN_ABORTS");
  ASSERT_FALSE(aborted.ok());
  EXPECT_EQ(aborted.status().code(), StatusCode::kTetgenFailed);
  EXPECT_NE(aborted.status().message().find("aborted"), std::string::npos) << aborted.status().message();
  auto again = tetrahedralize(s.mesh(), options);  // and TetGen works again afterwards
  ASSERT_TRUE(again.ok()) << again.status().message();
  EXPECT_GT(again->tets.size(), 0u);
}

// With the surface kept (-Y), a TetGen abort is retried once with -Y/2 (the other rule for
// placing the Steiner points that recover segments); without -Y there is nothing to change.
TEST(Tetrahedralize, AbortWithTheSurfaceKeptIsRetriedWithTheSecondSteinerRule) {
  QuadSurface s;
  s.add_box({0, 0, 0}, {1, 1, 1}, 1, 0);
  TetrahedralizeOptions options;
  options.preserve_surface = true;
  TetrahedralizeReport report;
  ::setenv("LABELMESH_TEST_TETGEN_ABORTS", "once", 1);
  auto retried = tetrahedralize(s.mesh(), options, &report);
  ::unsetenv("LABELMESH_TEST_TETGEN_ABORTS");
  ASSERT_TRUE(retried.ok()) << retried.status().message();
  const TetMeasures m = measure_tets(*retried);
  EXPECT_EQ(m.inverted, 0);
  ASSERT_EQ(m.volume_per_label.count(1), 1u);
  EXPECT_NEAR(m.volume_per_label.at(1), 1.0, 1e-12);
  EXPECT_NE(report.switches.find("Y/2"), std::string::npos) << report.switches;
  EXPECT_EQ(report.steiner_rule_retries, 1);
  // Twice in a row: the retry fails too, and so does the call.
  ::setenv("LABELMESH_TEST_TETGEN_ABORTS", "twice", 1);
  auto failed = tetrahedralize(s.mesh(), options);
  ::unsetenv("LABELMESH_TEST_TETGEN_ABORTS");
  ASSERT_FALSE(failed.ok());
  EXPECT_NE(failed.status().message().find("aborted"), std::string::npos) << failed.status().message();
  // Without -Y: no retry.
  options.preserve_surface = false;
  ::setenv("LABELMESH_TEST_TETGEN_ABORTS", "once", 1);
  auto plain = tetrahedralize(s.mesh(), options);
  ::unsetenv("LABELMESH_TEST_TETGEN_ABORTS");
  EXPECT_FALSE(plain.ok());
  // A run that needs no retry says so in its switches.
  options.preserve_surface = true;
  TetrahedralizeReport clean;
  ASSERT_TRUE(tetrahedralize(s.mesh(), options, &clean).ok());
  EXPECT_EQ(clean.switches.find("Y/2"), std::string::npos) << clean.switches;
  EXPECT_EQ(clean.steiner_rule_retries, 0);
}

// TetGen 1.5 with -Y does not always keep every surface triangle as a face, and says nothing
// (seen once on a 2.3 M-tet run). Each run's output is checked: one that does not conform is run
// once more with -Y/2, and one that does not conform then either is an error, not a mesh with a
// gap at an interface. The hook drops the tet behind surface triangle 0 from a run's output.
TEST(Tetrahedralize, OutputThatDoesNotKeepTheSurfaceIsRetriedThenRefused) {
  QuadSurface s;
  s.add_box({0, 0, 0}, {1, 1, 1}, 1, 0, false, 1);
  s.add_box({1, 0, 0}, {2, 1, 1}, 2, 0, false, 0);
  s.add_quad({1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}, 1, 2);
  TetrahedralizeOptions options;
  options.preserve_surface = true;
  TetrahedralizeReport report;
  ::setenv("LABELMESH_TEST_TETGEN_DROPS_FACE", "once", 1);
  auto retried = tetrahedralize(s.mesh(), options, &report);
  ::unsetenv("LABELMESH_TEST_TETGEN_DROPS_FACE");
  ASSERT_TRUE(retried.ok()) << retried.status().message();
  EXPECT_EQ(report.nonconforming_retries, 1);
  EXPECT_EQ(report.steiner_rule_retries, 1);
  EXPECT_NE(report.switches.find("Y/2"), std::string::npos) << report.switches;
  EXPECT_EQ(boundary_faces(*retried), surface_faces(s.mesh()));
  const TetMeasures m = measure_tets(*retried);
  EXPECT_NEAR(m.volume_per_label.at(1), 1.0, 1e-12);
  EXPECT_NEAR(m.volume_per_label.at(2), 1.0, 1e-12);

  ::setenv("LABELMESH_TEST_TETGEN_DROPS_FACE", "twice", 1);
  auto refused = tetrahedralize(s.mesh(), options, &report);
  ::unsetenv("LABELMESH_TEST_TETGEN_DROPS_FACE");
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kTetgenFailed);
  EXPECT_NE(refused.status().message().find("did not keep the surface"), std::string::npos) << refused.status().message();
  EXPECT_NE(refused.status().message().find("surface triangle 0"), std::string::npos) << refused.status().message();

  // In parts (one per label here), each part is checked on its own.
  options.part_triangles = 10;
  TetrahedralizeReport parts;
  ::setenv("LABELMESH_TEST_TETGEN_DROPS_FACE", "once", 1);
  auto in_parts = tetrahedralize(s.mesh(), options, &parts);
  ::unsetenv("LABELMESH_TEST_TETGEN_DROPS_FACE");
  ASSERT_TRUE(in_parts.ok()) << in_parts.status().message();
  EXPECT_EQ(parts.parts, 2);
  EXPECT_EQ(parts.nonconforming_retries, 1);
  EXPECT_EQ(boundary_faces(*in_parts), surface_faces(s.mesh()));

  // A clean run retries nothing.
  TetrahedralizeReport clean;
  ASSERT_TRUE(tetrahedralize(s.mesh(), options, &clean).ok());
  EXPECT_EQ(clean.nonconforming_retries, 0);
  EXPECT_EQ(clean.steiner_rule_retries, 0);
}

TEST(Tetrahedralize, CavityIsNotMeshed) {
  QuadSurface s;
  s.add_box({0, 0, 0}, {3, 3, 3}, 1, 0);
  s.add_box({1, 1, 1}, {2, 2, 2}, 1, 0, true);
  TetrahedralizeOptions options;
  options.max_volume = 0.5;
  TetrahedralizeReport report;
  const TetMesh mesh = check_tetrahedralize(s.mesh(), options, {{1, 26.0}});
  // No tet centroid inside the cavity.
  for (const auto& t : mesh.tets) {
    Vec3 c{0, 0, 0};
    for (auto v : t)
      for (int a = 0; a < 3; ++a) c[a] += mesh.points[v][a] / 4;
    const bool in_cavity = c[0] > 1 && c[0] < 2 && c[1] > 1 && c[1] < 2 && c[2] > 1 && c[2] < 2;
    EXPECT_FALSE(in_cavity);
  }
  ASSERT_TRUE(tetrahedralize(s.mesh(), options, &report).ok());
  EXPECT_EQ(report.holes, 1);
  EXPECT_EQ(report.regions, 1);
}

TEST(Tetrahedralize, CubesTouchingAlongAnEdge) {
  QuadSurface s;
  s.add_box({0, 0, 0}, {1, 1, 1}, 1, 0);
  s.add_box({1, 1, 0}, {2, 2, 1}, 2, 0);
  TetrahedralizeOptions options;
  options.preserve_surface = true;
  check_tetrahedralize(s.mesh(), options, {{1, 1.0}, {2, 1.0}});
  // Same label on both: two components, both filled.
  QuadSurface same;
  same.add_box({0, 0, 0}, {1, 1, 1}, 1, 0);
  same.add_box({1, 1, 0}, {2, 2, 1}, 1, 0);
  TetrahedralizeReport report;
  ASSERT_TRUE(tetrahedralize(same.mesh(), options, &report).ok());
  EXPECT_EQ(report.regions, 2);
  check_tetrahedralize(same.mesh(), options, {{1, 2.0}});
}

TEST(Tetrahedralize, SwitchesFollowOptions) {
  QuadSurface s;
  s.add_box({0, 0, 0}, {1, 1, 1}, 1, 0);
  TetrahedralizeOptions options;
  options.max_volume = 0.01;
  options.max_volume_per_label = {{1, 0.001}};
  options.preserve_surface = true;
  TetrahedralizeReport report;
  ASSERT_TRUE(tetrahedralize(s.mesh(), options, &report).ok());
  EXPECT_EQ(report.switches, "pzQAq1.6/10a0.01aYO2/7");
  options.quality = false;
  options.max_volume = 0;
  options.max_volume_per_label.clear();
  options.preserve_surface = false;
  ASSERT_TRUE(tetrahedralize(s.mesh(), options, &report).ok());
  EXPECT_EQ(report.switches, "pzQAO2/7");
}

TEST(Tetrahedralize, ProgressRunsFromZeroToOne) {
  QuadSurface s;
  s.add_box({0, 0, 0}, {1, 1, 1}, 1, 0);
  std::vector<double> seen;
  ASSERT_TRUE(tetrahedralize(s.mesh(), {}, nullptr, [&](double f) { seen.push_back(f); }).ok());
  ASSERT_GE(seen.size(), 2u);
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
}

TEST(Tetrahedralize, BadInputAndOptionsAreErrors) {
  TetrahedralizeOptions options;
  EXPECT_EQ(tetrahedralize(SurfaceMesh{}, options).status().code(), StatusCode::kInvalidInput);
  QuadSurface s;
  s.add_box({0, 0, 0}, {1, 1, 1}, 1, 0);
  options.max_radius_edge = 0.5;
  EXPECT_EQ(tetrahedralize(s.mesh(), options).status().code(), StatusCode::kInvalidArgument);
  options = {};
  options.max_volume = -1;
  EXPECT_EQ(tetrahedralize(s.mesh(), options).status().code(), StatusCode::kInvalidArgument);
}

TEST(Tetrahedralize, SelfIntersectionIsAStatusNotACrash) {
  // Label 1 box with a label-2 box poking through its face: crossing triangles.
  QuadSurface s;
  s.add_box({0, 0, 0}, {2, 2, 2}, 1, 0);
  s.add_box({1.5, 0.5, 0.5}, {3, 1.5, 1.5}, 2, 0);
  ::testing::internal::CaptureStdout();
  auto result = tetrahedralize(s.mesh(), {});
  const std::string printed = ::testing::internal::GetCapturedStdout();
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kTetgenFailed) << result.status().message();
  EXPECT_NE(result.status().message().find("self-intersection"), std::string::npos)
      << result.status().message();
  EXPECT_EQ(printed, "");
  // The adapter stays usable after a failure.
  QuadSurface ok;
  ok.add_box({0, 0, 0}, {1, 1, 1}, 1, 0);
  EXPECT_TRUE(tetrahedralize(ok.mesh(), {}).ok());
}

TEST(Tetrahedralize, SelfIntersectionReachingTetgen) {
  // Two label-1 boxes whose seeds are unambiguous (each seed ray escapes), overlapping in a
  // corner: TetGen must report the crossing facets.
  QuadSurface s;
  s.add_box({0, 0, 0}, {2, 2, 2}, 1, 0);
  s.add_box({1.7, 1.7, 1.7}, {3.7, 3.7, 3.7}, 2, 0);
  TetrahedralizeOptions options;
  options.preserve_surface = true;
  auto result = tetrahedralize(s.mesh(), options);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kTetgenFailed) << result.status().message();
}

// --- On extracted (raw, unsmoothed) voxel surfaces ---------------------------------------------

template <class F>
void check_volume_case(const LabelVolume& v, F&& extra) {
  auto surface = core::extract_surface(v);
  ASSERT_TRUE(surface.ok()) << surface.status().message();
  std::map<Label, double> voxels;
  for (Label l : v.labels)
    if (l != 0) voxels[l] += v.voxel_volume();
  for (bool preserve : {false, true}) {
    SCOPED_TRACE(preserve ? "-Y" : "default");
    TetrahedralizeOptions options;
    options.preserve_surface = preserve;
    const TetMesh mesh = check_tetrahedralize(*surface, options, voxels);
    std::set<Label> labels(mesh.labels.begin(), mesh.labels.end());
    EXPECT_EQ(labels.size(), voxels.size());
    extra(*surface, mesh);
  }
}

void check_volume_case(const LabelVolume& v) {
  check_volume_case(v, [](const SurfaceMesh&, const TetMesh&) {});
}

TEST(TetrahedralizeVoxels, EightLabelsInABlock) {
  check_volume_case(make_volume(2, 2, 2, [](auto i, auto j, auto k) { return Label(1 + i + 2 * j + 4 * k); }));
}

TEST(TetrahedralizeVoxels, Checkerboard) {
  check_volume_case(make_volume(4, 4, 4, [](auto i, auto j, auto k) { return Label(1 + (i + j + k) % 2); }));
}

TEST(TetrahedralizeVoxels, DiagonalOnlyContacts) {
  // Label 1 on every other voxel, background between: every piece touches others only along
  // edges or at corners, and background pockets are enclosed only diagonally.
  check_volume_case(make_volume(4, 4, 3, [](auto i, auto j, auto k) { return Label((i + j + k) % 2 ? 1 : 0); }));
  // Two labels touching only at one corner.
  check_volume_case(make_volume(2, 2, 2, [](auto i, auto j, auto k) {
    return Label(i == 0 && j == 0 && k == 0 ? 1 : i == 1 && j == 1 && k == 1 ? 2 : 0);
  }));
}

TEST(TetrahedralizeVoxels, OneVoxelSheetAnisotropic) {
  LabelVolume v = make_volume(6, 5, 1, [](auto, auto, auto) { return Label(4); }, {0.8, 0.6, 1.5});
  check_volume_case(v);
}

TEST(TetrahedralizeVoxels, HollowShellCavityNotMeshed) {
  const LabelVolume v = make_volume(5, 5, 5, [](auto i, auto j, auto k) {
    const auto d = std::max({std::abs(i - 2), std::abs(j - 2), std::abs(k - 2)});
    return Label(d == 2 ? 1 : 0);
  });
  check_volume_case(v, [](const SurfaceMesh&, const TetMesh& mesh) {
    // 98 shell voxels of volume 1 (the cavity of 27 voxels is not meshed).
    const TetMeasures m = measure_tets(mesh);
    EXPECT_NEAR(m.volume_per_label.at(1), 98.0, 1e-9);
  });
}

TEST(TetrahedralizeVoxels, NestedShells) {
  check_volume_case(make_volume(9, 9, 9, [](auto i, auto j, auto k) {
    const auto d = std::max({std::abs(i - 4), std::abs(j - 4), std::abs(k - 4)});
    return Label(d == 4 ? 1 : d == 2 ? 2 : d == 0 ? 3 : 0);
  }));
}

TEST(TetrahedralizeVoxels, LabelsOnTheImageBorder) {
  // Labels fill the whole image, up to every border face.
  check_volume_case(make_volume(4, 3, 3, [](auto i, auto j, auto k) { return Label(1 + (i >= 2) + 2 * (k == 0)); }));
}

TEST(TetrahedralizeVoxels, RandomLabels) {
  // Random labels 0..3: faces, edges and corners in every combination, enclosed pockets.
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> dist(0, 3);
  for (int trial = 0; trial < 3; ++trial) {
    SCOPED_TRACE(trial);
    check_volume_case(make_volume(5, 4, 4, [&](auto, auto, auto) { return Label(dist(rng)); }));
  }
}

TEST(TetrahedralizeVoxels, RegionalMaxVolumeRefinesOnlyThatLabel) {
  const LabelVolume v = make_volume(8, 4, 4, [](auto i, auto, auto) { return Label(i < 4 ? 1 : 2); });
  auto surface = core::extract_surface(v);
  ASSERT_TRUE(surface.ok());
  TetrahedralizeOptions options;
  const TetMesh coarse = check_tetrahedralize(*surface, options);
  options.max_volume_per_label = {{2, 0.02}};
  const TetMesh fine = check_tetrahedralize(*surface, options);
  const TetMeasures mc = measure_tets(coarse), mf = measure_tets(fine);
  EXPECT_GT(mf.count_per_label.at(2), 2 * mc.count_per_label.at(2));
  double max_volume_2 = 0, max_volume_1 = 0;
  for (std::size_t t = 0; t < fine.tets.size(); ++t) {
    const auto& p = fine.points;
    const auto& q = fine.tets[t];
    TetMesh one{{p[q[0]], p[q[1]], p[q[2]], p[q[3]]}, {{0, 1, 2, 3}}, {1}};
    const double vol = measure_tets(one).volume_per_label[1];
    (fine.labels[t] == 2 ? max_volume_2 : max_volume_1) =
        std::max(fine.labels[t] == 2 ? max_volume_2 : max_volume_1, vol);
  }
  EXPECT_LE(max_volume_2, 0.02 * (1 + 1e-9));
  EXPECT_GT(max_volume_1, 0.02);  // label 1 is not constrained
}

TEST(TetrahedralizeVoxels, LiverPhantomRawAndSmoothed) {
  const LabelVolume v = core::make_liver_phantom(24);
  auto surface = core::extract_surface(v);
  ASSERT_TRUE(surface.ok());
  std::map<Label, double> voxels;
  for (Label l : v.labels)
    if (l != 0) voxels[l] += v.voxel_volume();
  ASSERT_EQ(voxels.size(), 9u);
  TetrahedralizeOptions options;
  check_tetrahedralize(*surface, options, voxels);
  // Smoothed and repaired, as the pipeline does (the default low pass can fold a junction fan on
  // so coarse a phantom; the repair unfolds it).
  const std::vector<Vec3> raw = surface->points;
  ASSERT_TRUE(core::smooth_surface(*surface, core::SmoothOptions{}).ok());
  ASSERT_TRUE(meshing::repair_self_intersections(*surface, raw).ok());
  options.preserve_surface = true;
  check_tetrahedralize(*surface, options);
}

// --- In parts (TetrahedralizeOptions::part_triangles) ---------------------------------------------

// Meshes `surface` in parts of about `part` triangles: the common checks (boundary faces are
// exactly the surface triangles, so the parts conform; volumes per label; every point used),
// more than one part, and the same label volumes as one run.
TetMesh check_parts(const SurfaceMesh& surface, std::int64_t part, int threads = 0) {
  TetrahedralizeOptions options;
  options.preserve_surface = true;
  options.part_triangles = part;
  options.threads = threads;
  TetrahedralizeReport report;
  const bool ran = tetrahedralize(surface, options, &report).ok();
  EXPECT_TRUE(ran);
  EXPECT_GT(report.parts, 1);
  const TetMesh mesh = check_tetrahedralize(surface, options);
  options.part_triangles = 0;
  const TetMesh whole = check_tetrahedralize(surface, options);
  const auto a = measure_tets(mesh).volume_per_label, b = measure_tets(whole).volume_per_label;
  EXPECT_EQ(a.size(), b.size());
  for (const auto& [l, v] : b) EXPECT_NEAR(a.at(l), v, 1e-9 * v) << "label " << l;
  return mesh;
}

TEST(TetrahedralizeParts, VoxelCasesConformAcrossParts) {
  // Eight labels in one block (every part boundary meets the others at one point), random labels
  // with enclosed pockets, nested shells (a part's labels enclosed by another's), diagonal-only
  // contacts between labels of different parts.
  std::vector<LabelVolume> cases;
  cases.push_back(make_volume(2, 2, 2, [](auto i, auto j, auto k) { return Label(1 + i + 2 * j + 4 * k); }));
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> dist(0, 5);
  cases.push_back(make_volume(6, 5, 5, [&](auto, auto, auto) { return Label(dist(rng)); }));
  cases.push_back(make_volume(9, 9, 9, [](auto i, auto j, auto k) {
    const auto d = std::max({std::abs(i - 4), std::abs(j - 4), std::abs(k - 4)});
    return Label(d == 4 ? 1 : d == 2 ? 2 : d == 0 ? 3 : 0);
  }));
  cases.push_back(make_volume(4, 4, 3, [](auto i, auto j, auto k) { return Label((i + j + k) % 2 ? 1 + i % 3 : 0); }));
  for (std::size_t c = 0; c < cases.size(); ++c) {
    SCOPED_TRACE(c);
    auto surface = core::extract_surface(cases[c]);
    ASSERT_TRUE(surface.ok());
    check_parts(*surface, static_cast<std::int64_t>(surface->triangles.size()) / 3);
  }
}

TEST(TetrahedralizeParts, SmoothedPhantomSameResultForAnyThreadCount) {
  const LabelVolume v = core::make_liver_phantom(24);
  auto surface = core::extract_surface(v);
  ASSERT_TRUE(surface.ok());
  const std::vector<Vec3> raw = surface->points;
  ASSERT_TRUE(core::smooth_surface(*surface, core::SmoothOptions{}).ok());
  ASSERT_TRUE(meshing::repair_self_intersections(*surface, raw).ok());
  const auto part = static_cast<std::int64_t>(surface->triangles.size()) / 4;
  const TetMesh one = check_parts(*surface, part, 1);
  for (int threads : {2, 5}) {
    const TetMesh other = check_parts(*surface, part, threads);
    EXPECT_EQ(other.points, one.points) << threads << " threads";
    EXPECT_EQ(other.tets, one.tets) << threads << " threads";
    EXPECT_EQ(other.labels, one.labels) << threads << " threads";
  }
}

TEST(TetrahedralizeVoxels, SmoothedSurface) {
  // A ball of label 1 with a label-2 core, smoothed: volumes match the smoothed surface.
  const LabelVolume v = make_volume(9, 9, 9, [](auto i, auto j, auto k) {
    const double r2 = double((i - 4) * (i - 4) + (j - 4) * (j - 4) + (k - 4) * (k - 4));
    return Label(r2 <= 4 ? 2 : r2 <= 14 ? 1 : 0);
  });
  auto surface = core::extract_surface(v);
  ASSERT_TRUE(surface.ok());
  core::SmoothOptions smooth;
  const std::vector<Vec3> raw = surface->points;
  ASSERT_TRUE(core::smooth_surface(*surface, smooth).ok());
  ASSERT_TRUE(meshing::repair_self_intersections(*surface, raw).ok());
  TetrahedralizeOptions options;
  check_tetrahedralize(*surface, options);
  options.preserve_surface = true;
  check_tetrahedralize(*surface, options);
}

}  // namespace
}  // namespace labelmesh::tetra
