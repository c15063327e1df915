// The CLI on a NIfTI whose qform and sform disagree: the output surface lands where the chosen
// transform puts the labelled voxels (sform by default, qform with --nifti-transform qform), the
// warning reaches stderr and report.json holds both matrices. Positions are read back with VTK
// through the system python, independently of our writer.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "io/nifti_test_util.h"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::pair<int, std::string> shell(const std::string& cmd) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  if (!p) return {-1, out};
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// Bounds (xmin xmax ymin ymax zmin zmax) of surface.vtp, read with VTK.
std::array<double, 6> vtp_bounds(const fs::path& vtp) {
  const std::string py = std::string(LABELMESH_SYSTEM_PYTHON) +
                         " -c \"import sys, vtk; r = vtk.vtkXMLPolyDataReader(); "
                         "r.SetFileName(sys.argv[1]); r.Update(); "
                         "print(*r.GetOutput().GetBounds())\" " +
                         vtp.string();
  auto [code, out] = shell(py);
  std::array<double, 6> b{};
  EXPECT_EQ(code, 0) << out;
  std::istringstream is(out);
  for (double& x : b) is >> x;
  return b;
}

// LPS bounds of the voxel box [lo - 0.5, hi + 0.5] under the RAS affine m.
std::array<double, 6> expected_bounds(const std::array<double, 12>& m, std::array<int, 3> lo,
                                      std::array<int, 3> hi) {
  std::array<double, 6> b{1e300, -1e300, 1e300, -1e300, 1e300, -1e300};
  for (int c = 0; c < 8; ++c) {
    const auto p = labelmesh::testing::nifti_lps(m, c & 1 ? hi[0] + 0.5 : lo[0] - 0.5,
                                                 c & 2 ? hi[1] + 0.5 : lo[1] - 0.5,
                                                 c & 4 ? hi[2] + 0.5 : lo[2] - 0.5);
    for (int r = 0; r < 3; ++r) {
      b[2 * r] = std::min(b[2 * r], p[r]);
      b[2 * r + 1] = std::max(b[2 * r + 1], p[r]);
    }
  }
  return b;
}

TEST(CliNifti, QformSformDisagreementBothWays) {
  const fs::path dir = fs::temp_directory_path() / ("labelmesh_cli_nifti_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  labelmesh::testing::NiftiSpec s;
  s.dims = {16, 16, 16};
  s.qform_code = 1;
  s.qoffset = {-20, -30, -10};
  s.sform_code = 4;
  s.srow = {-2, 0, 0, 90, 0, 2, 0, -126, 0, 0, 2, -72};
  std::vector<std::int16_t> v(16 * 16 * 16, 0);
  const std::array<int, 3> lo{3, 4, 5}, hi{9, 10, 11};
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i) v[i + 16 * (j + 16 * k)] = 1;
  const fs::path input = dir / "atlas.nii.gz";
  labelmesh::testing::write_nifti1(input.string(), s, v, true);

  struct Way {
    std::string option, used;
    std::array<double, 12> affine;
  };
  for (const Way& way : {Way{"", "sform", labelmesh::testing::nifti_sform(s)},
                         Way{"--nifti-transform qform", "qform", labelmesh::testing::nifti_qform(s)},
                         Way{"--nifti-transform sform", "sform", labelmesh::testing::nifti_sform(s)}}) {
    SCOPED_TRACE(way.used + " " + way.option);
    const fs::path out = dir / ("out_" + way.used + std::to_string(way.option.size()));
    auto [code, text] = shell(std::string(LABELMESH_CLI) + " mesh " + input.string() + " -o " +
                              out.string() + " --no-tets --no-simplify --formats vtp " + way.option);
    ASSERT_EQ(code, 0) << text;
    EXPECT_NE(text.find("labelmesh: warning: " + input.string() + ": NIfTI qform"), std::string::npos) << text;
    EXPECT_NE(text.find("using the " + way.used), std::string::npos) << text;
    // Physical placement: the smoothed surface of the box stays within a voxel of its faces;
    // the two transforms put it more than 100 mm apart.
    const auto got = vtp_bounds(out / "surface.vtp");
    const auto want = expected_bounds(way.affine, lo, hi);
    for (int n = 0; n < 6; ++n) EXPECT_NEAR(got[n], want[n], 1.0) << "bound " << n;
    std::ifstream rin(out / "report.json");
    const json rep = json::parse(rin);
    const json& nifti = rep["input"]["nifti"];
    EXPECT_EQ(nifti["transform_used"], way.used);
    EXPECT_EQ(nifti["qform_code"], 1);
    EXPECT_EQ(nifti["sform_code"], 4);
    EXPECT_TRUE(nifti["qform_sform_disagree"].get<bool>());
    EXPECT_GT(nifti["qform_sform_distance_mm"].get<double>(), 100.0);
    EXPECT_DOUBLE_EQ(nifti["sform_ras"][0][3].get<double>(), 90.0);
    EXPECT_DOUBLE_EQ(nifti["qform_ras"][1][3].get<double>(), -30.0);
    ASSERT_EQ(rep["input"]["warnings"].size(), 1u);
  }
  {  // A bad value of the option is a usage error.
    auto [code, text] = shell(std::string(LABELMESH_CLI) + " mesh " + input.string() + " -o " +
                              (dir / "bad").string() + " --nifti-transform best");
    EXPECT_EQ(code, 2) << text;
  }
  fs::remove_all(dir);
}

}  // namespace
