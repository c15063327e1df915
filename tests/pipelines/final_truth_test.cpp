// The final surface of a surface-only run (smoothed, repaired, simplified, flipped, relaxed)
// against the analytic truth of the cut-ball phantom (core/analytic_phantoms.h): with the
// paper's lattice start and fixed contacts, with the pipeline's defaults (domain junctions
// placed), and with the contacts following their curves too (--contacts-follow-curves on).
#include <gtest/gtest.h>

#include "labelmesh/core/analytic_phantoms.h"
#include "labelmesh/core/truth_error.h"
#include "labelmesh/pipelines/pipeline.h"

namespace labelmesh {
namespace {

using Refinement = pipelines::PipelineOptions::Refinement;

core::TruthError final_error(const core::AnalyticPhantom& ph, Refinement place, Refinement follow,
                             double* volume_error) {
  pipelines::PipelineOptions po;
  po.tets = false;
  po.threads = 2;
  po.place_domain_junctions = place;
  po.contacts_follow_curves = follow;
  auto res = pipelines::run_pipeline(ph.volume, {}, po);
  EXPECT_TRUE(res.ok()) << res.status().message();
  if (!res.ok()) return {};
  *volume_error = core::worst_label_volume_error_percent(res->surface, ph.volume);
  return core::measure_truth_error(res->surface, ph);
}

TEST(FinalTruth, SurfaceOnlyCutBallAgainstThePapersStartAndContacts) {
  const auto ph = core::make_cut_ball_phantom(80);
  double vol_paper = 0, vol_default = 0, vol_follow = 0;
  const auto paper = final_error(ph, Refinement::kOff, Refinement::kOff, &vol_paper);
  const auto now = final_error(ph, Refinement::kAuto, Refinement::kOff, &vol_default);
  const auto follow = final_error(ph, Refinement::kAuto, Refinement::kOn, &vol_follow);
  // Measured at n = 80 (mean / p95 deg, centroid RMS voxel): paper 5.09 / 23.3 / 0.134, defaults
  // 5.96 / 31.9 / 0.124, contacts following 3.97 / 15.1 / 0.078. The placement's gain is in the
  // distance, at every size tried (the final RMS 8-10% lower at n = 80, 96, 112, 128); the final
  // normal errors near the junctions swing with the simplifier's choices there (at n = 96 4.49 /
  // 19.1 against 4.57 / 19.2, at 112 3.90 / 16.3 against 3.88 / 16.1).
  EXPECT_LT(now.rms_distance_voxels, 0.95 * paper.rms_distance_voxels);
  EXPECT_LT(follow.mean_normal_deg, 0.9 * paper.mean_normal_deg);
  EXPECT_LT(follow.p95_normal_deg, 0.8 * paper.p95_normal_deg);
  EXPECT_LT(follow.rms_distance_voxels, 0.7 * paper.rms_distance_voxels);
  EXPECT_GT(now.measured, 10000);
  for (double v : {vol_paper, vol_default, vol_follow}) EXPECT_LT(v, 0.5);
}

}  // namespace
}  // namespace labelmesh
