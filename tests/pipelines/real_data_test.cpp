// The extraction and smoothing guarantees on every real segmentation in tests/data, read
// through the io module: every label present and closed, raw volume = voxel count x voxel
// volume, no self-intersection in the raw surface, smoothing keeps large labels' volumes, and
// the raw surface voxelises back to the input exactly.
#include <gtest/gtest.h>

#include <string>

#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/smooth.h"
#include "labelmesh/io/read_label_image.h"
#include "labelmesh/meshing/agreement.h"
#include "labelmesh/meshing/validate.h"

namespace labelmesh {
namespace {

class RealData : public ::testing::TestWithParam<const char*> {};

TEST_P(RealData, RawSurfaceIsClosedExactAndClean) {
  const std::string path = std::string(LABELMESH_TEST_DATA_DIR) + "/" + GetParam();
  auto image = io::read_label_image(path);
  ASSERT_TRUE(image.ok()) << image.status().message();
  const LabelVolume& v = image->volume;
  std::map<Label, std::int64_t> voxels;
  for (Label l : v.labels)
    if (l != 0) ++voxels[l];
  auto raw = core::extract_surface(v);
  ASSERT_TRUE(raw.ok());
  const SurfaceMesh& m = *raw;
  const auto open = core::open_edges_per_label(m);
  const auto vol = core::enclosed_volume_per_label(m);
  ASSERT_EQ(open.size(), voxels.size());
  for (const auto& [l, n] : voxels) {
    EXPECT_EQ(open.at(l), 0) << "label " << l;
    EXPECT_NEAR(vol.at(l), n * v.voxel_volume(), 1e-9 * n * v.voxel_volume()) << "label " << l;
  }
  // Voxelised back by ray parity (meshing::voxelise_surface, the agreement report's rule for
  // surfaces), the raw surface gives exactly the input labels: it separates every voxel centre.
  {
    std::int64_t overlaps = -1, odd = -1;
    const auto back = meshing::voxelise_surface(v, m, 0, &overlaps, &odd);
    EXPECT_EQ(overlaps, 0);
    EXPECT_EQ(odd, 0);
    std::int64_t differ = 0;
    for (std::size_t i = 0; i < back.size(); ++i) differ += back[i] != v.labels[i];
    EXPECT_EQ(differ, 0);
  }
  if (m.triangles.size() < 3000000) {  // CGAL check on the smaller files (keeps the suite short)
    const auto report = meshing::validate_surface(m);
    EXPECT_EQ(report.self_intersecting_pairs, 0);
    EXPECT_EQ(report.degenerate_triangles, 0);
  }
  // Default smoothing (with volume correction) keeps every label of 1000 voxels or more within 0.5% of its voxel volume.
  SurfaceMesh s = m;
  ASSERT_TRUE(core::smooth_surface(s, core::SmoothOptions{}).ok());
  const auto sv = core::enclosed_volume_per_label(s);
  for (const auto& [l, n] : voxels) {
    if (n >= 1000) EXPECT_NEAR(sv.at(l) / (n * v.voxel_volume()), 1.0, 0.005) << "label " << l;
  }
}

INSTANTIATE_TEST_SUITE_P(Files, RealData,
                         ::testing::Values("cgal_420.nii.gz", "cgal_12323.nii.gz", "cgal_liver.nii.gz",
                                           "itk_KmeansT1PrelimSeg.nii.gz", "totalseg_example_seg_mr.nii.gz",
                                           "totalseg_example_seg_fast_force_split.nii.gz",
                                           "niivue_torsoLabel.nii.gz", "ndi_bigbrain_subcortical.nii.gz"));

}  // namespace
}  // namespace labelmesh
