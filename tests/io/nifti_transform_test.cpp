// NIfTI qform/sform: the frame follows nibabel's rule (sform first) or the forced choice, is
// converted to LPS, and a disagreement is reported. Fixtures are written by hand (nifti_test_util.h)
// and expected positions computed from the header fields, independently of the reader.
#include <gtest/gtest.h>

#include <cmath>

#include "io/nifti_test_util.h"
#include "io/read_test_util.h"
#include "labelmesh/io/read_label_image.h"

namespace labelmesh::io {
namespace {

using labelmesh::testing::NiftiSpec;
using labelmesh::testing::nifti_lps;
using labelmesh::testing::nifti_qform;
using labelmesh::testing::nifti_sform;
using testing::TempDir;

std::vector<std::int16_t> cube(const NiftiSpec& s) {
  std::vector<std::int16_t> v(static_cast<std::size_t>(s.dims[0]) * s.dims[1] * s.dims[2], 0);
  for (int k = 5; k <= 9; ++k)
    for (int j = 4; j <= 8; ++j)
      for (int i = 3; i <= 6; ++i) v[i + s.dims[0] * (j + s.dims[1] * k)] = 1;
  return v;
}

// Every corner voxel of the image lands where the RAS affine `m` (converted to LPS) puts it.
void expect_frame(const LabelVolume& vol, const std::array<double, 12>& m) {
  for (int corner = 0; corner < 8; ++corner) {
    const double i = corner & 1 ? vol.dims[0] - 1 : 0, j = corner & 2 ? vol.dims[1] - 1 : 0,
                 k = corner & 4 ? vol.dims[2] - 1 : 0;
    const Vec3 got = vol.index_to_physical(i, j, k);
    const auto want = nifti_lps(m, i, j, k);
    for (int r = 0; r < 3; ++r)
      EXPECT_NEAR(got[r], want[r], 1e-4) << "corner " << corner << " coordinate " << r;
  }
}

// A 2 mm MNI-like header: the sform flips x (radiological storage) and shifts the origin to the
// MNI one; the qform left behind is an unrotated frame at another origin.
NiftiSpec disagreeing() {
  NiftiSpec s;
  s.qform_code = 1;  // scanner
  s.qoffset = {-20, -30, -10};
  s.sform_code = 4;  // MNI152
  s.srow = {-2, 0, 0, 90, 0, 2, 0, -126, 0, 0, 2, -72};
  return s;
}

TEST(NiftiTransform, SformWinsByDefaultAndTheDisagreementIsReported) {
  TempDir dir;
  for (bool gz : {false, true}) {
    SCOPED_TRACE(gz ? ".nii.gz" : ".nii");
    const NiftiSpec s = disagreeing();
    const std::string path = dir.file(gz ? "atlas.nii.gz" : "atlas.nii");
    labelmesh::testing::write_nifti1(path, s, cube(s), gz);
    auto img = read_label_image(path);
    ASSERT_TRUE(img.ok()) << img.status().message();
    expect_frame(img->volume, nifti_sform(s));
    EXPECT_NEAR(img->volume.spacing[0], 2.0, 1e-6);
    EXPECT_NEAR(img->volume.direction_determinant(), -1.0, 1e-9) << "sform with x flipped";
    EXPECT_TRUE(img->nifti.present);
    EXPECT_EQ(img->nifti.used, "sform");
    EXPECT_TRUE(img->nifti.disagree);
    EXPECT_GT(img->nifti.disagreement_mm, 100.0);
    EXPECT_EQ(img->nifti.qform_code, 1);
    EXPECT_EQ(img->nifti.sform_code, 4);
    EXPECT_DOUBLE_EQ(img->nifti.sform[3], 90.0);
    EXPECT_DOUBLE_EQ(img->nifti.qform[3], -20.0);
    ASSERT_EQ(img->warnings.size(), 1u);
    EXPECT_EQ(img->warnings[0].rfind(path + ": ", 0), 0u) << img->warnings[0];
    EXPECT_NE(img->warnings[0].find("disagree"), std::string::npos) << img->warnings[0];
    EXPECT_NE(img->warnings[0].find("using the sform"), std::string::npos) << img->warnings[0];

    ReadOptions q;
    q.nifti_transform = NiftiTransform::kQform;
    auto qi = read_label_image(path, q);
    ASSERT_TRUE(qi.ok()) << qi.status().message();
    expect_frame(qi->volume, nifti_qform(s));
    EXPECT_EQ(qi->nifti.used, "qform");
    ASSERT_EQ(qi->warnings.size(), 1u);
    EXPECT_NE(qi->warnings[0].find("using the qform"), std::string::npos) << qi->warnings[0];

    ReadOptions sf;
    sf.nifti_transform = NiftiTransform::kSform;
    auto si = read_label_image(path, sf);
    ASSERT_TRUE(si.ok()) << si.status().message();
    expect_frame(si->volume, nifti_sform(s));
  }
}

TEST(NiftiTransform, QformOnlyMatchesItkForARotatedLeftHandedFrame) {
  // sform_code 0: the qform is used; ITK reads the qform too, so its frame is an independent
  // check of the quaternion formula (rotation about an oblique axis, qfac = -1).
  TempDir dir;
  NiftiSpec s;
  s.qform_code = 1;
  s.sform_code = 0;
  const double angle = 0.7, ax = 1 / std::sqrt(3.0);
  s.quatern = {static_cast<float>(ax * std::sin(angle / 2)), static_cast<float>(ax * std::sin(angle / 2)),
               static_cast<float>(ax * std::sin(angle / 2))};
  s.qfac = -1;
  s.pixdim = {0.6f, 0.7f, 1.3f};
  s.qoffset = {12.5f, -40, 7};
  const std::string path = dir.file("rotated.nii");
  labelmesh::testing::write_nifti1(path, s, cube(s), false);
  auto img = read_label_image(path);
  ASSERT_TRUE(img.ok()) << img.status().message();
  EXPECT_EQ(img->nifti.used, "qform");
  EXPECT_FALSE(img->nifti.disagree);
  EXPECT_TRUE(img->warnings.empty());
  expect_frame(img->volume, nifti_qform(s));
  // ITK's own frame for the same file.
  testing::register_itk_writers();
  itk::ImageIOBase::Pointer io =
      itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::IOFileModeEnum::ReadMode);
  ASSERT_TRUE(io);
  io->SetFileName(path);
  io->ReadImageInformation();
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(img->volume.spacing[d], io->GetSpacing(d), 1e-5);
    EXPECT_NEAR(img->volume.origin[d], io->GetOrigin(d), 1e-4);
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(img->volume.direction[r * 3 + d], io->GetDirection(d)[r], 1e-5);
  }
  // Forcing the absent sform is an error naming the file.
  ReadOptions sf;
  sf.nifti_transform = NiftiTransform::kSform;
  auto forced = read_label_image(path, sf);
  ASSERT_FALSE(forced.ok());
  EXPECT_EQ(forced.status().message().rfind(path + ": ", 0), 0u) << forced.status().message();
  EXPECT_NE(forced.status().message().find("sform_code is 0"), std::string::npos);
}

TEST(NiftiTransform, AgreeingTransformsGiveNoWarning) {
  TempDir dir;
  NiftiSpec s;
  s.qform_code = 1;
  s.sform_code = 1;
  s.qoffset = {-9, 11, 3};
  s.srow = {2, 0, 0, -9, 0, 2, 0, 11, 0, 0, 2, 3};
  const std::string path = dir.file("agree.nii");
  labelmesh::testing::write_nifti1(path, s, cube(s), false);
  auto img = read_label_image(path);
  ASSERT_TRUE(img.ok()) << img.status().message();
  EXPECT_FALSE(img->nifti.disagree);
  EXPECT_LT(img->nifti.disagreement_mm, 1e-3);
  EXPECT_TRUE(img->warnings.empty()) << img->warnings[0];
  expect_frame(img->volume, nifti_sform(s));
}

TEST(NiftiTransform, NeitherCodeSetKeepsPixdimOnly) {
  TempDir dir;
  NiftiSpec s;
  s.qform_code = 0;
  s.sform_code = 0;
  s.pixdim = {1.5f, 2, 2.5f};
  s.qoffset = {50, 50, 50};                             // ignored without a qform code
  s.srow = {3, 0, 0, 70, 0, 3, 0, 70, 0, 0, 3, 70};     // ignored without an sform code
  const std::string path = dir.file("plain.nii");
  labelmesh::testing::write_nifti1(path, s, cube(s), false);
  auto img = read_label_image(path);
  ASSERT_TRUE(img.ok()) << img.status().message();
  EXPECT_EQ(img->nifti.used, "pixdim");
  // No orientation stored: voxel (i, j, k) at (i, j, k) x pixdim in LPS, origin 0 (ITK's reading,
  // kept); the qoffset and srow fields are ignored. As a RAS affine: x and y negated.
  expect_frame(img->volume, {-1.5, 0, 0, 0, 0, -2, 0, 0, 0, 0, 2.5, 0});
  ReadOptions q;
  q.nifti_transform = NiftiTransform::kQform;
  EXPECT_FALSE(read_label_image(path, q).ok());
}

TEST(NiftiTransform, ShearedOrSingularSformIsRefused) {
  TempDir dir;
  NiftiSpec s;
  s.qform_code = 1;
  s.sform_code = 2;
  s.srow = {2, 0.8f, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0};
  const std::string path = dir.file("shear.nii");
  labelmesh::testing::write_nifti1(path, s, cube(s), false);
  auto img = read_label_image(path);
  ASSERT_FALSE(img.ok());
  EXPECT_EQ(img.status().code(), StatusCode::kInvalidInput);
  EXPECT_NE(img.status().message().find("sheared"), std::string::npos) << img.status().message();
  ReadOptions q;  // the qform is still usable on request
  q.nifti_transform = NiftiTransform::kQform;
  EXPECT_TRUE(read_label_image(path, q).ok());
  s.srow = {0, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0};
  const std::string singular = dir.file("singular.nii");
  labelmesh::testing::write_nifti1(singular, s, cube(s), false);
  auto bad = read_label_image(singular);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("singular"), std::string::npos) << bad.status().message();
}

TEST(NiftiTransform, RealFilesWhoseTransformsAgreeStayWhereItkPutsThem) {
  // None of tests/data's NIfTI files has disagreeing transforms (codes: 0/2, 2/1, 2/2): the
  // frame must be ITK's, without a warning.
  testing::register_itk_writers();
  for (const char* name : {"cgal_liver.nii.gz", "cgal_420.nii.gz", "itk_KmeansT1PrelimSeg.nii.gz",
                           "niivue_torsoLabel.nii.gz", "totalseg_example_seg_mr.nii.gz",
                           "totalseg_example_seg_fast_force_split.nii.gz"}) {
    SCOPED_TRACE(name);
    const std::string path = std::string(LABELMESH_TEST_DATA_DIR) + "/" + name;
    auto img = read_label_image(path);
    ASSERT_TRUE(img.ok()) << img.status().message();
    EXPECT_TRUE(img->warnings.empty()) << img->warnings[0];
    EXPECT_FALSE(img->nifti.disagree);
    itk::ImageIOBase::Pointer io =
        itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::IOFileModeEnum::ReadMode);
    ASSERT_TRUE(io);
    io->SetFileName(path);
    io->ReadImageInformation();
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR(img->volume.spacing[d], io->GetSpacing(d), 1e-4);
      EXPECT_NEAR(img->volume.origin[d], io->GetOrigin(d), 1e-3);
      for (int r = 0; r < 3; ++r)
        EXPECT_NEAR(img->volume.direction[r * 3 + d], io->GetDirection(d)[r], 1e-4);
    }
  }
}

}  // namespace
}  // namespace labelmesh::io
