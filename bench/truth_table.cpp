// Prints, for analytic phantoms, how far the raw, the smoothed and the final (smoothed, repaired,
// simplified) surfaces are from the true interfaces, the per-label volume error of the final
// surface against the voxel volume, and the smoothing time.
//   labelmesh_truth_table [n=128] [pass_band] [degree] [feature_guard] [repair_first_step]
// The phantoms: a ball cut into 8 labels by 3 oblique planes (isotropic, and 0.6 x 0.6 x 1.3 mm),
// nested spheres, a torus and a thin tube (radius 1.5 voxels).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "labelmesh/core/analytic_phantoms.h"
#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/junction_placement.h"
#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/smooth.h"
#include "labelmesh/core/truth_error.h"
#include "labelmesh/pipelines/pipeline.h"

using namespace labelmesh;

namespace {

void row(const char* phantom, const char* stage, const core::TruthError& e, double extra = -1) {
  std::printf("| %s | %s | %.2f | %.2f | %.3f | %.2f | %.2f |", phantom, stage, e.mean_normal_deg,
              e.p95_normal_deg, e.rms_distance_voxels, e.max_distance_voxels, e.min_triangle_angle_deg);
  if (extra >= 0) std::printf(" %.3f |", extra);
  std::printf("\n");
}


}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 128;
  pipelines::PipelineOptions defaults;
  core::SmoothOptions so = defaults.smooth;
  if (argc > 2) so.pass_band = std::atof(argv[2]);
  if (argc > 3) so.iterations = std::atoi(argv[3]);
  if (argc > 4) so.feature_guard = std::atoi(argv[4]) != 0;
  std::printf("n = %d, pass band %.4g, degree %d, feature guard %d\n\n", n, so.pass_band,
              so.iterations, int(so.feature_guard));
  std::printf("| phantom | surface | mean normal error deg | p95 deg | centroid RMS vox | max vox | min angle deg | worst label volume error %% / smoothing s |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  const char* only = std::getenv("LM_ONLY");
  const core::AnalyticPhantom phantoms[] = {
      core::make_cut_ball_phantom(n), core::make_cut_ball_phantom(n, {0.6, 0.6, 1.3}),
      core::make_touching_balls_phantom(n), core::make_nested_spheres_phantom(n), core::make_torus_phantom(n),
      core::make_tube_phantom(n, 1.5)};
  for (const auto& ph : phantoms) {
    if (only && ph.name != only) continue;
    std::string name = ph.name;
    if (ph.volume.spacing[2] != ph.volume.spacing[0]) name += " 0.6x0.6x1.3";
    auto raw = core::extract_surface(ph.volume);
    if (!raw.ok()) {
      std::fprintf(stderr, "%s\n", raw.status().message().c_str());
      return 1;
    }
    row(name.c_str(), "raw", core::measure_truth_error(*raw, ph));
    SurfaceMesh smoothed = *raw;
    core::SmoothOptions o = so;
    o.set_voxel_frame(ph.volume);
    // As the pipeline smooths for a surface-only run (PipelineOptions::place_domain_junctions);
    // LM_LATTICE_JUNCTIONS=1 turns that off, as a run with tets does, and LM_FOLLOW_CONTACTS=1
    // lets the contacts follow their curves (--contacts-follow-curves on).
    const bool place = !std::getenv("LM_LATTICE_JUNCTIONS");
    if (place) o.start_offsets = core::domain_junction_offsets(*raw, ph.volume);
    o.contacts_follow_curves = std::getenv("LM_FOLLOW_CONTACTS") != nullptr;
    const auto t0 = std::chrono::steady_clock::now();
    if (auto st = core::smooth_surface(smoothed, o); !st.ok()) {
      std::fprintf(stderr, "%s\n", st.message().c_str());
      return 1;
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    row(name.c_str(), "smoothed", core::measure_truth_error(smoothed, ph), secs);
    std::printf("| %s | smoothed: worst label volume error %% | %.3f |\n", name.c_str(),
                core::worst_label_volume_error_percent(smoothed, ph.volume));
    pipelines::PipelineOptions po;
    po.smooth = o;
    po.smooth.start_offsets.clear();  // the pipeline computes its own
    using R = pipelines::PipelineOptions::Refinement;
    po.place_domain_junctions = place ? R::kOn : R::kOff;
    po.contacts_follow_curves = o.contacts_follow_curves ? R::kOn : R::kOff;
    po.tets = false;
    if (argc > 5) po.repair_first_step = std::atof(argv[5]);
    auto res = pipelines::run_pipeline(ph.volume, {}, po);
    if (!res.ok()) {
      std::printf("| %s | final | failed: %s |\n", name.c_str(), res.status().message().c_str());
      continue;
    }
    row(name.c_str(), "final", core::measure_truth_error(res->surface, ph),
        core::worst_label_volume_error_percent(res->surface, ph.volume));
  }
  return 0;
}
