// Tests of the self-intersection repair by local undo: two thin slabs pushed into each other,
// frozen vertices, bad arguments, and a real smoothed surface.
#include "labelmesh/meshing/repair.h"

#include <gtest/gtest.h>

#include <cmath>

#include "labelmesh/core/analytic_phantoms.h"
#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/truth_error.h"
#include "labelmesh/core/smooth.h"
#include "labelmesh/meshing/validate.h"

namespace labelmesh::meshing {
namespace {

// Two one-voxel-thick slabs (labels 1 and 2) one voxel apart: slab 1 is the voxel layer k = 1,
// slab 2 the layer k = 3, so slab 1's top face is at z = 1.5 and slab 2's bottom at z = 2.5.
SurfaceMesh two_slabs() {
  LabelVolume v;
  v.dims = {12, 12, 5};
  v.labels.assign(v.voxel_count(), 0);
  for (std::int64_t j = 1; j < 11; ++j)
    for (std::int64_t i = 1; i < 11; ++i) {
      v.labels[v.index(i, j, 1)] = 1;
      v.labels[v.index(i, j, 3)] = 2;
    }
  auto surface = core::extract_surface(v);
  EXPECT_TRUE(surface.ok()) << surface.status().message();
  return *surface;
}

constexpr double kPatchX = 5.5, kPatchY = 5.5, kPatchRadius = 1.3;

double patch_distance(const Vec3& p) { return std::hypot(p[0] - kPatchX, p[1] - kPatchY); }

// Lifts the vertices of slab 1's top face near the patch centre by 1.2 voxels, through the
// bottom face of slab 2. Returns the number of lifted vertices.
int push_patch(SurfaceMesh& mesh) {
  int lifted = 0;
  for (auto& p : mesh.points) {
    if (p[2] == 1.5 && patch_distance(p) < kPatchRadius) {
      p[2] += 1.2;
      ++lifted;
    }
  }
  return lifted;
}

TEST(Repair, UndoesACrossingLocally) {
  const SurfaceMesh raw = two_slabs();
  ASSERT_TRUE(find_self_intersections(raw).empty());
  SurfaceMesh mesh = raw;
  const int lifted = push_patch(mesh);
  ASSERT_GT(lifted, 4);
  const SurfaceMesh pushed = mesh;
  const auto before = find_self_intersections(mesh);
  ASSERT_FALSE(before.empty());

  auto result = repair_self_intersections(mesh, raw.points);
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_EQ(result->initial_pairs, static_cast<std::int64_t>(before.size()));
  EXPECT_EQ(result->remaining_pairs, 0);
  EXPECT_GE(result->rounds, 1);
  EXPECT_GT(result->vertices_moved, 0);
  EXPECT_TRUE(result->remaining_locations.empty());
  // A full, not local, re-check agrees.
  EXPECT_TRUE(find_self_intersections(mesh).empty());

  // Only vertices near the crossing moved (the patch plus a few rings of one voxel each), and
  // every vertex away from it is exactly where it was.
  std::int64_t moved_by_repair = 0;
  for (std::size_t v = 0; v < mesh.points.size(); ++v) {
    if (mesh.points[v] != pushed.points[v]) {
      ++moved_by_repair;
      EXPECT_LT(patch_distance(pushed.points[v]), kPatchRadius + 3.0) << "vertex " << v;
    }
    if (mesh.points[v] != raw.points[v]) {
      EXPECT_LT(patch_distance(raw.points[v]), kPatchRadius) << "vertex " << v;
    }
  }
  EXPECT_EQ(moved_by_repair, result->vertices_moved);
  EXPECT_LE(result->vertices_moved, 200);  // out of ~1000 surface vertices
  EXPECT_LT(result->vertices_moved, static_cast<std::int64_t>(mesh.points.size()) / 4);
}

TEST(Repair, MovesNothingWithoutIntersections) {
  SurfaceMesh mesh = two_slabs();
  const SurfaceMesh raw = mesh;
  for (auto& p : mesh.points) p[0] += 0.01;  // a harmless shift away from the reference
  auto result = repair_self_intersections(mesh, raw.points);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->initial_pairs, 0);
  EXPECT_EQ(result->vertices_moved, 0);
  EXPECT_EQ(result->rounds, 0);
  EXPECT_EQ(mesh.points[0][0], raw.points[0][0] + 0.01);
}

TEST(Repair, FrozenVerticesNeverMoveAndFailureSaysWhere) {
  const SurfaceMesh raw = two_slabs();
  SurfaceMesh mesh = raw;
  push_patch(mesh);
  // Freeze everything: nothing may move, so the crossing stays and the repair must fail.
  mesh.node_classes.assign(mesh.points.size(), NodeClass::kFrozen);
  const SurfaceMesh pushed = mesh;
  RepairOptions options;
  options.max_rounds = 5;
  auto result = repair_self_intersections(mesh, raw.points, options);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kValidationFailed);
  EXPECT_NE(result.status().message().find("remain"), std::string::npos);
  EXPECT_NE(result.status().message().find("mm"), std::string::npos);
  EXPECT_EQ(mesh.points, pushed.points);
}

TEST(Repair, MoveFrozenUndoesFrozenVerticesToo) {
  // As after a smoothing whose contacts followed their curves: the same crossing, every vertex
  // frozen, but move_frozen lets them go back.
  const SurfaceMesh raw = two_slabs();
  SurfaceMesh mesh = raw;
  push_patch(mesh);
  mesh.node_classes.assign(mesh.points.size(), NodeClass::kFrozen);
  ASSERT_FALSE(find_self_intersections(mesh).empty());
  RepairOptions options;
  options.max_rounds = 5;
  options.move_frozen = true;
  auto result = repair_self_intersections(mesh, raw.points, options);
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_GT(result->vertices_moved, 0);
  EXPECT_TRUE(find_self_intersections(mesh).empty());
}

TEST(Repair, RejectsBadArguments) {
  SurfaceMesh mesh = two_slabs();
  std::vector<Vec3> short_reference(mesh.points.begin(), mesh.points.end() - 1);
  EXPECT_EQ(repair_self_intersections(mesh, short_reference).status().code(),
            StatusCode::kInvalidArgument);
  RepairOptions options;
  options.ring = -1;
  EXPECT_EQ(repair_self_intersections(mesh, mesh.points, options).status().code(),
            StatusCode::kInvalidArgument);
  for (double step : {0.0, -0.5, 1.5}) {
    RepairOptions bad_step;
    bad_step.first_step = step;
    EXPECT_EQ(repair_self_intersections(mesh, mesh.points, bad_step).status().code(),
              StatusCode::kInvalidArgument) << step;
  }
}

TEST(Repair, ResultDoesNotDependOnThreads) {
  const SurfaceMesh raw = two_slabs();
  SurfaceMesh a = raw, b = raw;
  push_patch(a);
  push_patch(b);
  RepairOptions one, two;
  one.threads = 1;
  two.threads = 2;
  ASSERT_TRUE(repair_self_intersections(a, raw.points, one).ok());
  ASSERT_TRUE(repair_self_intersections(b, raw.points, two).ok());
  EXPECT_EQ(a.points, b.points);
}

// Heavy random noise on a non-manifold surface (thin plates, junctions, frozen pinch vertices)
// folds many triangles; the repair must remove every intersection while keeping frozen vertices
// in place and leaving part of the noise alone.
TEST(Repair, RemovesFoldsFromNoiseOnANonManifoldSurface) {
  LabelVolume v;
  v.dims = {16, 16, 8};
  v.labels.assign(v.voxel_count(), 0);
  for (std::int64_t k = 1; k < 7; ++k)
    for (std::int64_t j = 1; j < 15; ++j)
      for (std::int64_t i = 1; i < 15; ++i) {
        if ((i + j + k) % 3 == 0) v.labels[v.index(i, j, k)] = 1 + static_cast<Label>(i % 2);
      }
  auto surface = core::extract_surface(v);
  ASSERT_TRUE(surface.ok()) << surface.status().message();
  const SurfaceMesh& raw = *surface;
  ASSERT_EQ(raw.node_classes.size(), raw.points.size());
  ASSERT_TRUE(find_self_intersections(raw).empty());

  SurfaceMesh mesh = raw;
  std::uint64_t state = 12345;  // a small LCG: deterministic on every platform
  const auto next = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) / 9007199254740992.0;  // [0, 1)
  };
  std::int64_t frozen = 0;
  for (std::size_t p = 0; p < mesh.points.size(); ++p) {
    if (mesh.node_classes[p] == NodeClass::kFrozen) {
      ++frozen;
      continue;  // smoothing never moves frozen vertices either
    }
    for (double& x : mesh.points[p]) x += 0.6 * (next() - 0.5);
  }
  ASSERT_GT(frozen, 0);
  const SurfaceMesh noisy = mesh;
  const auto before = find_self_intersections(mesh);
  ASSERT_GT(before.size(), 10u);

  auto result = repair_self_intersections(mesh, raw.points);
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_EQ(result->initial_pairs, static_cast<std::int64_t>(before.size()));
  EXPECT_EQ(result->remaining_pairs, 0);
  EXPECT_TRUE(find_self_intersections(mesh).empty());
  EXPECT_LT(result->vertices_moved, static_cast<std::int64_t>(mesh.points.size()));
  for (std::size_t p = 0; p < mesh.points.size(); ++p) {
    if (mesh.node_classes[p] == NodeClass::kFrozen) {
      EXPECT_EQ(mesh.points[p], raw.points[p]);
    }
  }
  std::int64_t kept_noise = 0;
  for (std::size_t p = 0; p < mesh.points.size(); ++p) {
    kept_noise += mesh.points[p] == noisy.points[p] && noisy.points[p] != raw.points[p];
  }
  EXPECT_GT(kept_noise, 0);
}


TEST(Repair, SmallStepsKeepTheSmoothedJunctionsNearTheTruth) {
  // Ball cut by three oblique planes: where two planes cross, four labels meet along a line and
  // smoothing folds the thin strips of the diagonal pairs there. Undoing the smoothing halfway
  // and then fully put the junction curves back near the voxel staircase; smaller first steps
  // clear every fold while giving back less of the smoothing.
  const core::AnalyticPhantom ph = core::make_cut_ball_phantom(96);
  auto raw = core::extract_surface(ph.volume);
  ASSERT_TRUE(raw.ok());
  SurfaceMesh smoothed = std::move(raw).value();
  const std::vector<Vec3> reference = smoothed.points;
  core::SmoothOptions so;
  so.set_voxel_frame(ph.volume);
  ASSERT_TRUE(core::smooth_surface(smoothed, so).ok());
  const ValidationReport before = validate_surface(smoothed);
  ASSERT_GT(before.self_intersecting_pairs + static_cast<std::int64_t>(before.wedge_violations.size()), 0)
      << "the case no longer folds: it tests nothing";
  const double at_smoothed = core::measure_truth_error(smoothed, ph).mean_normal_deg;
  auto repaired_with = [&](double first_step) {
    SurfaceMesh m = smoothed;
    RepairOptions o;
    o.first_step = first_step;
    auto rep = repair_self_intersections(m, reference, o);
    EXPECT_TRUE(rep.ok()) << rep.status().message();
    const ValidationReport after = validate_surface(m);
    EXPECT_EQ(after.self_intersecting_pairs, 0) << first_step;
    EXPECT_TRUE(after.wedge_violations.empty()) << first_step;
    return core::measure_truth_error(m, ph).mean_normal_deg;
  };
  const double fine = repaired_with(1.0 / 16), quarter = repaired_with(0.25),
               halfway = repaired_with(0.5);
  // Measured at 96^3 (mean normal error, deg): smoothed 1.77; first step 1/16: 1.80, 1/4: 2.11,
  // 1/2 (the default, see RepairOptions for why): 2.33.
  EXPECT_LT(fine, at_smoothed + 0.1);
  EXPECT_LT(fine, quarter - 0.15);
  EXPECT_LT(quarter, halfway - 0.1);
}

}  // namespace
}  // namespace labelmesh::meshing
