// `labelmesh validate` end to end: labelmesh's own meshes of the demo in every tet format and as
// a surface, the same mesh rewritten by meshio (MSH 2.2, Medit, zlib-compressed base64 .vtu), by
// VTK (ascii, big-endian zlib binary, appended base64, appended zlib) and by gmsh (4.1, 2.2), a
// mesh shifted by one voxel (Dice as computed here from the phantom), a mesh missing a label,
// and bad files (exit 3, the file named, nothing written). Also the agreement section that
// `labelmesh demo` writes by default.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "labelmesh/core/phantom.h"

#include "run_shell.h"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr int kSize = 48;
const std::string kReference = "builtin:liver-phantom:48";

using labelmesh::testing::RunResult;

RunResult run_cmd(const std::string& cmd) { return labelmesh::testing::run_shell(cmd); }

RunResult run(const std::string& args) { return run_cmd(std::string(LABELMESH_CLI) + " " + args); }

// Runs a python script with the system python (meshio, numpy).
RunResult python(const fs::path& dir, const std::string& script) {
  const fs::path file = dir / "script.py";
  std::ofstream(file) << script;
  return run_cmd(std::string(LABELMESH_SYSTEM_PYTHON) + " " + file.string());
}

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

class ValidateCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("labelmesh_validate_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const auto r = run("demo --size " + std::to_string(kSize) + " -o " + (dir_ / "demo").string() +
                       " --formats vtp,vtu,msh,mesh -q");
    ASSERT_EQ(r.code, 0) << r.output;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  // Validates `mesh` into a fresh folder and returns its report (code checked).
  static json validate(const fs::path& mesh, const std::string& name, const std::string& extra = "") {
    const fs::path out = dir_ / ("v_" + name);
    fs::remove_all(out);
    const auto r = run("validate " + mesh.string() + " --reference " + kReference + " -o " + out.string() + " -q " + extra);
    EXPECT_EQ(r.code, 0) << r.output;
    if (r.code != 0) return json::object();
    return read_json(out / "report.json");
  }

  static std::map<int, json> per_label(const json& report) {
    std::map<int, json> m;
    for (const auto& e : report["agreement"]["per_label"]) m[e["label"].get<int>()] = e;
    return m;
  }

  static fs::path dir_;
};
fs::path ValidateCli::dir_;

TEST_F(ValidateCli, DemoReportHasAgreementByDefault) {
  const json r = read_json(dir_ / "demo" / "report.json");
  ASSERT_TRUE(r.contains("agreement"));
  const json& a = r["agreement"];
  EXPECT_EQ(a["source"], "tets");
  EXPECT_EQ(a["connectivity"], 6);
  EXPECT_EQ(a["per_label"].size(), 9u);
  EXPECT_TRUE(a["summary"]["labels_missing"].empty());
  EXPECT_GT(a["summary"]["min_dice"].get<double>(), 0.9);
  EXPECT_GT(r["timing_seconds"]["agreement"].get<double>(), 0.0);
  // Input voxel counts are those of the input section.
  std::map<int, long> voxels;
  for (const auto& e : r["input"]["labels"]) voxels[e["label"].get<int>()] = e["voxels"].get<long>();
  for (const auto& e : a["per_label"]) {
    EXPECT_EQ(e["input_voxels"].get<long>(), voxels[e["label"].get<int>()]);
    EXPECT_NEAR(e["distance_voxels"]["hd95"].get<double>() * (200.0 / kSize), e["distance_mm"]["hd95"].get<double>(), 1e-9);
  }
}

TEST_F(ValidateCli, SurfaceOnlyRunMeasuresTheSurface) {
  const fs::path out = dir_ / "no_tets";
  const auto r = run("demo --size 32 --no-tets -q -o " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const json a = read_json(out / "report.json")["agreement"];
  EXPECT_EQ(a["source"], "surface");
  EXPECT_EQ(a["per_label"].size(), 9u);
  EXPECT_GT(a["summary"]["min_dice"].get<double>(), 0.8);
  EXPECT_EQ(a["odd_crossing_lines"], 0);
  // --no-agreement leaves the section out.
  const auto r2 = run("demo --size 32 --no-tets --no-agreement -q -o " + out.string());
  ASSERT_EQ(r2.code, 0) << r2.output;
  EXPECT_FALSE(read_json(out / "report.json").contains("agreement"));
}

TEST_F(ValidateCli, OwnMeshesInEveryFormatAgree) {
  const json pipeline = read_json(dir_ / "demo" / "report.json");
  const auto expected = per_label(pipeline);
  for (const std::string f : {"tets.vtu", "tets.msh", "tets.mesh", "surface.vtp"}) {
    SCOPED_TRACE(f);
    const json r = validate(dir_ / "demo" / f, f);
    ASSERT_TRUE(r.contains("agreement"));
    for (const char* section : {"program", "input", "mesh", "agreement", "quality"}) EXPECT_TRUE(r.contains(section)) << section;
    EXPECT_EQ(r["agreement"]["source"], f == "surface.vtp" ? "surface" : "tets");
    const auto got = per_label(r);
    ASSERT_EQ(got.size(), 9u);
    for (const auto& [l, e] : got) {
      EXPECT_GT(e["dice"].get<double>(), 0.9) << l;
      EXPECT_EQ(e["input_components"], e["mesh_components"]) << l;
      EXPECT_TRUE(e["lost_components"].empty()) << l;
      // The same mesh read back: the same voxels as the pipeline measured (the surface by ray
      // parity, the tets by point-in-tet: both must find the same centres).
      EXPECT_EQ(e["mesh_voxels"], expected.at(l)["mesh_voxels"]) << l;
    }
    if (f != "surface.vtp") {
      EXPECT_EQ(r["quality"]["tets"], pipeline["tets"]["count"]);
      EXPECT_NEAR(r["quality"]["min_dihedral_deg"].get<double>(), pipeline["tets"]["min_dihedral_deg"].get<double>(), 1e-6);
    }
  }
}

TEST_F(ValidateCli, MeshesWrittenByMeshioAndAShiftedOne) {
  const fs::path d = dir_ / "meshio";
  fs::create_directories(d);
  const auto py = python(d, "import meshio, numpy as np\n"
                            "m = meshio.read('" + (dir_ / "demo" / "tets.vtu").string() + "')\n"
                            "mat = m.cell_data['material']\n"
                            "m.cell_data = {'gmsh:physical': mat, 'gmsh:geometrical': mat}\n"
                            "meshio.write('" + (d / "m22.msh").string() + "', m, file_format='gmsh22', binary=False)\n"
                            "m.cell_data = {'medit:ref': mat}\n"
                            "meshio.write('" + (d / "m.mesh").string() + "', m)\n"
                            "meshio.write('" + (d / "m.vtu").string() + "', m)\n"  // binary, zlib, base64
                            "original = m.points.copy()\n"
                            "m.points = m.points + np.array([200.0 / " + std::to_string(kSize) + ", 0, 0])\n"
                            "meshio.write('" + (d / "shifted.vtu").string() + "', m, binary=False)\n"
                            "keep = mat[0] != 9\n"
                            "m2 = meshio.Mesh(original, [('tetra', m.cells[0].data[keep])], cell_data={'material': [mat[0][keep]]})\n"
                            "meshio.write('" + (d / "no9.vtu").string() + "', m2)\n");
  ASSERT_EQ(py.code, 0) << py.output;
  // VTK's own writer in the modes its XML format allows.
  const auto vtk = python(d, "import vtk\n"
                             "r = vtk.vtkXMLUnstructuredGridReader()\n"
                             "r.SetFileName('" + (dir_ / "demo" / "tets.vtu").string() + "')\n"
                             "r.Update()\n"
                             "def write(name, mode, header64, big, zlib, encode=False):\n"
                             "    w = vtk.vtkXMLUnstructuredGridWriter()\n"
                             "    w.SetInputData(r.GetOutput())\n"
                             "    w.SetFileName('" + d.string() + "/' + name)\n"
                             "    mode(w)\n"
                             "    w.SetHeaderTypeToUInt64() if header64 else w.SetHeaderTypeToUInt32()\n"
                             "    w.SetByteOrderToBigEndian() if big else w.SetByteOrderToLittleEndian()\n"
                             "    w.SetCompressorTypeToZLib() if zlib else w.SetCompressorTypeToNone()\n"
                             "    w.SetEncodeAppendedData(encode)\n"
                             "    assert w.Write() == 1\n"
                             "write('vtk_ascii.vtu', lambda w: w.SetDataModeToAscii(), False, False, False)\n"
                             "write('vtk_binary_be32_zlib.vtu', lambda w: w.SetDataModeToBinary(), False, True, True)\n"
                             "write('vtk_appended_b64.vtu', lambda w: w.SetDataModeToAppended(), True, False, False, True)\n"
                             "write('vtk_appended_zlib.vtu', lambda w: w.SetDataModeToAppended(), True, False, True)\n");
  ASSERT_EQ(vtk.code, 0) << vtk.output;
  // Gmsh itself rewriting our .msh (its own 4.1 and 2.2 writers).
  for (const char* f : {"msh41", "msh22"}) {
    const auto g = run_cmd("gmsh " + (dir_ / "demo" / "tets.msh").string() + " -0 -format " + f + " -o " +
                           (d / (std::string("gmsh_") + f + ".msh")).string());
    ASSERT_EQ(g.code, 0) << g.output;
  }
  const auto own = per_label(read_json(dir_ / "demo" / "report.json"));
  for (const std::string f : {"m22.msh", "m.mesh", "m.vtu", "vtk_ascii.vtu", "vtk_binary_be32_zlib.vtu",
                              "vtk_appended_b64.vtu", "vtk_appended_zlib.vtu", "gmsh_msh41.msh", "gmsh_msh22.msh"}) {
    SCOPED_TRACE(f);
    const json r = validate(d / f, f);
    const auto got = per_label(r);
    ASSERT_EQ(got.size(), 9u);
    for (const auto& [l, e] : got) EXPECT_EQ(e["mesh_voxels"], own.at(l)["mesh_voxels"]) << l;
  }
  // Shifted by one voxel along x: the expected Dice is that of each label with itself moved by
  // one voxel, up to how far the unshifted mesh itself is from the voxels (1 - its own Dice: the
  // smoothed thin vessel differs most).
  const labelmesh::LabelVolume v = labelmesh::core::make_liver_phantom(kSize);
  std::map<int, long> count, overlap;
  for (std::int64_t k = 0; k < v.dims[2]; ++k)
    for (std::int64_t j = 0; j < v.dims[1]; ++j)
      for (std::int64_t i = 0; i < v.dims[0]; ++i) {
        const int l = v.at(i, j, k);
        if (l == 0) continue;
        ++count[l];
        if (v.at(i - 1, j, k) == l) ++overlap[l];  // the mesh moved by +1 covers (i, j, k) with (i - 1)'s label
      }
  const auto shifted = per_label(validate(d / "shifted.vtu", "shifted"));
  for (const auto& [l, n] : count) {
    const double dice = 2.0 * overlap[l] / (2.0 * n);
    const double own_error = 1.0 - own.at(l)["dice"].get<double>();
    EXPECT_NEAR(shifted.at(l)["dice"].get<double>(), dice, 0.01 + own_error) << l;
    EXPECT_LT(shifted.at(l)["dice"].get<double>(), 0.97) << l;
  }
  // A label missing from the mesh is reported, with its component as lost.
  const json r9 = validate(d / "no9.vtu", "no9");
  EXPECT_EQ(r9["agreement"]["summary"]["labels_missing"], json::array({9}));
  const auto l9 = per_label(r9).at(9);
  EXPECT_EQ(l9["mesh_voxels"], 0);
  EXPECT_EQ(l9["lost_components"].size(), l9["input_components"].get<std::size_t>());
  EXPECT_TRUE(l9["distance_mm"]["hd95"].is_null());
  EXPECT_EQ(r9["agreement"]["summary"]["lost_components"].get<int>(), l9["input_components"].get<int>());
}

TEST_F(ValidateCli, BadFilesExitThreeAndWriteNothing) {
  const fs::path d = dir_ / "bad";
  fs::create_directories(d);
  std::ofstream(d / "garbage.vtu") << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid><Piece NumberOfPoints=\"4\" NumberOfCells=\"1\">\n";
  std::ofstream(d / "truncated.msh") << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 4 1 4\n3 1 0 4\n1\n2\n";
  std::ofstream(d / "badid.mesh") << "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\nTetrahedra\n1\n1 2 3 9 1\nEnd\n";
  std::ofstream(d / "binary.msh") << "$MeshFormat\n4.1 1 8\n";
  std::ofstream(d / "nolabels.vtp") << "<VTKFile type=\"PolyData\"><PolyData><Piece NumberOfPoints=\"0\" NumberOfPolys=\"0\"></Piece></PolyData></VTKFile>\n";
  std::ofstream(d / "mesh.stl") << "solid x\nendsolid x\n";
  const fs::path out = d / "out";
  fs::create_directories(out);
  std::ofstream(out / "report.json") << "{\"earlier\": true}\n";
  for (const std::string f : {"missing.vtu", "garbage.vtu", "truncated.msh", "badid.mesh", "binary.msh", "nolabels.vtp", "mesh.stl"}) {
    SCOPED_TRACE(f);
    const auto r = run("validate " + (d / f).string() + " --reference " + kReference + " -o " + out.string());
    EXPECT_EQ(r.code, 3) << r.output;
    EXPECT_NE(r.output.find((d / f).string()), std::string::npos) << r.output;
    EXPECT_EQ(read_json(out / "report.json"), json::parse("{\"earlier\": true}"));
  }
  // A bad reference is bad input too.
  const auto r = run("validate " + (dir_ / "demo" / "tets.vtu").string() + " --reference " + (d / "garbage.vtu").string() + " -o " + out.string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_EQ(read_json(out / "report.json"), json::parse("{\"earlier\": true}"));
}

}  // namespace
