// The default smoothing measured against analytic phantoms (core/analytic_phantoms.h), and on the
// small and thin structures a low pass would flatten. Thresholds are the goals of the smoothing
// work (mean normal error <= 2 deg, p95 <= 8 deg, centroid RMS <= 0.08 voxel on a finely resolved
// phantom), relaxed where a phantom here is coarser than the 256^3 one of those goals (the figures
// scale with resolution: the terraces' share of triangles near junctions falls as 1/n); every
// threshold sits next to the figure measured when it was set.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "labelmesh/core/analytic_phantoms.h"
#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/junction_placement.h"
#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/side_components.h"
#include "labelmesh/core/smooth.h"
#include "labelmesh/core/truth_error.h"
#include "synthetic_volumes.h"

namespace labelmesh {
namespace {

// How the pipeline smooths: the library's defaults and the volume's voxel frame (a job with
// tets: the paper's lattice start and fixed contacts); for a surface-only job the domain-junction
// nodes placed (core/junction_placement.h); and, on request, the frozen nodes following their
// curves too.
enum class Job { kWithTets, kSurfaceOnly, kContactsFollow };

SurfaceMesh smoothed(const LabelVolume& v, Job job = Job::kWithTets) {
  auto raw = core::extract_surface(v);
  EXPECT_TRUE(raw.ok()) << raw.status().message();
  SurfaceMesh m = *raw;
  core::SmoothOptions o;
  o.set_voxel_frame(v);
  if (job != Job::kWithTets) o.start_offsets = core::domain_junction_offsets(m, v);
  o.contacts_follow_curves = job == Job::kContactsFollow;
  const Status st = core::smooth_surface(m, o);
  EXPECT_TRUE(st.ok()) << st.message();
  return m;
}

// The triangles of m with a corner within `radius` voxels of a frozen node (same points).
SurfaceMesh near_frozen(const SurfaceMesh& raw, const SurfaceMesh& m, double radius) {
  std::vector<Vec3> frozen;
  for (std::size_t i = 0; i < raw.points.size(); ++i)
    if (raw.node_classes[i] == NodeClass::kFrozen) frozen.push_back(raw.points[i]);
  SurfaceMesh out;
  out.points = m.points;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    bool close = false;
    for (std::int32_t v : m.triangles[t])
      for (const Vec3& f : frozen) {
        const Vec3& p = raw.points[v];  // the raw neighbourhood, the same in both runs
        close = close || (p[0] - f[0]) * (p[0] - f[0]) + (p[1] - f[1]) * (p[1] - f[1]) + (p[2] - f[2]) * (p[2] - f[2]) <
                             radius * radius;
      }
    if (!close) continue;
    out.triangles.push_back(m.triangles[t]);
    out.labels.push_back(m.labels[t]);
  }
  return out;
}


TEST(SmoothTruth, CutBallMeetsTheTruthGoals) {
  const auto ph = core::make_cut_ball_phantom(96);
  const SurfaceMesh m = smoothed(ph.volume);
  const auto e = core::measure_truth_error(m, ph);
  // Measured at n = 96: mean 1.77, p95 4.89, RMS 0.089 (raw: 42.5, 79, 0.28); at n = 128:
  // 1.28, 3.85, 0.071 (bench/truth_table.cpp).
  EXPECT_LT(e.mean_normal_deg, 2.0);
  EXPECT_LT(e.p95_normal_deg, 8.0);
  EXPECT_LT(e.rms_distance_voxels, 0.095);
  EXPECT_GT(e.measured, 100000);
  EXPECT_LT(core::worst_label_volume_error_percent(m, ph.volume), 0.01);
}

TEST(SmoothTruth, PlacedJunctionsAndContactsThatFollowTheirCurvesComeCloser) {
  const auto ph = core::make_cut_ball_phantom(96);
  auto raw = core::extract_surface(ph.volume);
  ASSERT_TRUE(raw.ok());
  const SurfaceMesh paper = smoothed(ph.volume, Job::kWithTets);
  const SurfaceMesh placed = smoothed(ph.volume, Job::kSurfaceOnly);
  const SurfaceMesh follow = smoothed(ph.volume, Job::kContactsFollow);
  const auto e_paper = core::measure_truth_error(paper, ph);
  const auto e_placed = core::measure_truth_error(placed, ph);
  const auto e_follow = core::measure_truth_error(follow, ph);
  // Measured at n = 96, mean / p95 deg, RMS voxel: the paper's lattice start 1.77 / 4.89 / 0.089;
  // placed junctions (a surface-only job) 1.68 / 5.13 / 0.072; and contacts following too
  // 1.17 / 2.65 / 0.048. Within two voxels of a contact (placed junctions, contacts fixed /
  // following): 11.5 -> 5.3 deg.
  EXPECT_LT(e_placed.rms_distance_voxels, 0.9 * e_paper.rms_distance_voxels);
  EXPECT_LT(e_follow.rms_distance_voxels, 0.7 * e_paper.rms_distance_voxels);
  EXPECT_LT(e_follow.mean_normal_deg, 0.8 * e_paper.mean_normal_deg);
  EXPECT_LT(e_follow.p95_normal_deg, 0.8 * e_paper.p95_normal_deg);
  // The dimples at the contacts: within two voxels of a frozen node.
  const double at_fixed = core::measure_truth_error(near_frozen(*raw, placed, 2), ph).mean_normal_deg;
  const double at_follow = core::measure_truth_error(near_frozen(*raw, follow, 2), ph).mean_normal_deg;
  EXPECT_LT(at_follow, 0.6 * at_fixed) << at_fixed << " -> " << at_follow;
  for (const SurfaceMesh* m : {&placed, &follow}) EXPECT_LT(core::worst_label_volume_error_percent(*m, ph.volume), 0.01);
}

TEST(SmoothTruth, AnisotropicCutBall) {
  // Thick slices, as cgal_liver: 0.6 x 0.6 x 1.3 mm.
  const auto ph = core::make_cut_ball_phantom(96, {0.6, 0.6, 1.3});
  const SurfaceMesh m = smoothed(ph.volume);
  const auto e = core::measure_truth_error(m, ph);
  // Measured at n = 96: mean 2.80, p95 8.60, RMS 0.166 (raw: 42.4, 79.7, 0.44); at n = 128:
  // 2.04, 6.02, 0.131.
  EXPECT_LT(e.mean_normal_deg, 3.0);
  EXPECT_LT(e.p95_normal_deg, 9.5);
  EXPECT_LT(e.rms_distance_voxels, 0.2);  // in voxels of the smallest spacing (0.6 mm)
  EXPECT_LT(core::worst_label_volume_error_percent(m, ph.volume), 0.01);
}

TEST(SmoothTruth, NestedSpheresAndTorus) {
  for (const auto& ph : {core::make_nested_spheres_phantom(64), core::make_torus_phantom(64)}) {
    const SurfaceMesh m = smoothed(ph.volume);
    const auto e = core::measure_truth_error(m, ph);
    SCOPED_TRACE(ph.name);
    EXPECT_LT(e.mean_normal_deg, 2.0);
    EXPECT_LT(e.p95_normal_deg, 5.0);
    EXPECT_LT(e.rms_distance_voxels, 0.08);
    // No junctions here: smoothing creates no poor triangle (the raw ones have 45 degrees).
    EXPECT_GT(e.min_triangle_angle_deg, 15.0);
    EXPECT_LT(core::worst_label_volume_error_percent(m, ph.volume), 0.01);
  }
}

TEST(SmoothTruth, ThinTubeStaysARoundConnectedTube) {
  const auto ph = core::make_tube_phantom(64, 1.5);
  const SurfaceMesh m = smoothed(ph.volume);
  const auto e = core::measure_truth_error(m, ph);
  // Without the feature guard the low pass shrinks it to its axis (41% of the volume lost, mean
  // normal error 37 deg). With it: mean 9.7, RMS 0.10 voxel.
  EXPECT_LT(e.rms_distance_voxels, 0.15);
  EXPECT_LT(e.mean_normal_deg, 20.0);
  EXPECT_LT(core::worst_label_volume_error_percent(m, ph.volume), 1.0);
  // One piece of label 1 (plus the background's side of it).
  const auto pieces = core::side_components(m);
  int label1 = 0;
  for (Label l : pieces.piece_label) label1 += l == 1;
  EXPECT_EQ(label1, 1);
}

TEST(SmoothTruth, FeatureGuardIsWhatKeepsTheTube) {
  const auto ph = core::make_tube_phantom(64, 1.5);
  auto raw = core::extract_surface(ph.volume);
  ASSERT_TRUE(raw.ok());
  SurfaceMesh m = *raw;
  core::SmoothOptions o;
  o.voxel_spacing = ph.volume.spacing;
  o.feature_guard = false;
  ASSERT_TRUE(core::smooth_surface(m, o).ok());
  EXPECT_GT(core::measure_truth_error(m, ph).rms_distance_voxels, 0.3);
}

TEST(SmoothTruth, SmallStructuresKeepTheirVolume) {
  using testing::make_volume;
  // A lone voxel in the background, and one inside another label.
  const LabelVolume lone = make_volume(5, 5, 5, [](auto i, auto j, auto k) -> Label {
    return i == 2 && j == 2 && k == 2 ? 1 : 0;
  });
  EXPECT_LT(core::worst_label_volume_error_percent(smoothed(lone), lone), 1.0);
  const LabelVolume embedded = make_volume(7, 7, 7, [](auto i, auto j, auto k) -> Label {
    if (i == 3 && j == 3 && k == 3) return 2;
    return i > 0 && j > 0 && k > 0 && i < 6 && j < 6 && k < 6 ? 1 : 0;
  });
  EXPECT_LT(core::worst_label_volume_error_percent(smoothed(embedded), embedded), 1.0);
  // A lattice whose labels touch only along edges and corners (a 3D checkerboard of 2x2x2 blocks
  // of 8 labels, each block's neighbours diagonal): every label within 1%.
  const LabelVolume lattice = make_volume(24, 24, 24, [](auto i, auto j, auto k) -> Label {
    const auto bi = i / 3, bj = j / 3, bk = k / 3;
    if ((bi + bj + bk) % 2) return 0;
    return static_cast<Label>(1 + (bi % 2) + 2 * (bj % 2) + 4 * (bk % 2) + 8 * ((bi / 2 + bj / 2 + bk / 2) % 2));
  });
  EXPECT_LT(core::worst_label_volume_error_percent(smoothed(lattice), lattice, 27), 1.0);
  // As a surface-only run smooths, and with the contacts following their curves.
  EXPECT_LT(core::worst_label_volume_error_percent(smoothed(lattice, Job::kSurfaceOnly), lattice, 27), 1.0);
  EXPECT_LT(core::worst_label_volume_error_percent(smoothed(lattice, Job::kContactsFollow), lattice, 27), 1.0);
  // Nested one-voxel shells (labels 1..4 from the outside in) and a one-voxel sheet: within 2%.
  const LabelVolume shells = make_volume(16, 16, 16, [](auto i, auto j, auto k) -> Label {
    const auto d = std::max({std::abs(i - 7.5), std::abs(j - 7.5), std::abs(k - 7.5)});
    return d > 6.6 ? 0 : static_cast<Label>(std::min<double>(4, 1 + std::floor(6.6 - d)));
  });
  EXPECT_LT(core::worst_label_volume_error_percent(smoothed(shells), shells), 2.0);
  const LabelVolume sheet = make_volume(20, 20, 9, [](auto i, auto j, auto k) -> Label {
    if (i < 2 || j < 2 || i > 17 || j > 17 || k < 2 || k > 6) return 0;
    return k == 4 ? 2 : 1;
  });
  EXPECT_LT(core::worst_label_volume_error_percent(smoothed(sheet), sheet), 2.0);
}

}  // namespace
}  // namespace labelmesh
