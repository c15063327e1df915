// End-to-end tests of the labelmesh CLI: real runs on the phantom and on real segmentations,
// bad inputs (clear error, exit code, no output), configs and presets, and an independent
// reader (VTK and meshio through the system python) checking what we wrote.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <zlib.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "run_shell.h"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

using labelmesh::testing::RunResult;

RunResult run(const std::string& args) { return labelmesh::testing::run_shell(std::string(LABELMESH_CLI) + " " + args); }

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("labelmesh_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

std::string data(const std::string& name) { return std::string(LABELMESH_TEST_DATA_DIR) + "/" + name; }

// A minimal NIfTI-1 writer (single file .nii), independent of ITK, to make bad inputs.
template <class T>
void write_nifti(const fs::path& path, std::vector<short> dims, short datatype, short bitpix,
                 const std::vector<T>& values) {
  char h[352] = {};
  auto put = [&](int off, auto v) { std::memcpy(h + off, &v, sizeof v); };
  put(0, int(348));
  short dim[8] = {};
  dim[0] = static_cast<short>(dims.size());
  for (size_t i = 0; i < dims.size(); ++i) dim[i + 1] = dims[i];
  std::memcpy(h + 40, dim, sizeof dim);
  put(70, datatype);
  put(72, bitpix);
  float pixdim[8] = {1, 1, 1, 1, 1, 1, 1, 1};
  std::memcpy(h + 76, pixdim, sizeof pixdim);
  put(108, float(352));  // vox_offset
  put(252, short(0));    // qform_code
  put(254, short(0));    // sform_code
  std::memcpy(h + 344, "n+1\0", 4);
  std::ofstream out(path, std::ios::binary);
  out.write(h, sizeof h);
  out.write(reinterpret_cast<const char*>(values.data()), static_cast<std::streamsize>(values.size() * sizeof(T)));
}

std::vector<fs::path> files_in(const fs::path& d) {
  std::vector<fs::path> f;
  if (!fs::exists(d)) return f;
  for (const auto& e : fs::recursive_directory_iterator(d)) f.push_back(e.path());
  return f;
}

TEST(Cli, HelpListsOptionsDefaultsAndExitCodes) {
  auto r = run("mesh --help");
  EXPECT_EQ(r.code, 0);
  for (const char* s : {"--target-ratio", "--smooth-lambda", "--no-tets", "--threads", "--preset", "--config",
                        "--max-volume-label", "--preserve-surface", "Exit codes", "TetGen failed"}) {
    EXPECT_NE(r.output.find(s), std::string::npos) << s;
  }
  EXPECT_EQ(run("--version").code, 0);
  EXPECT_NE(run("").code, 0);
  EXPECT_EQ(run("mesh --bogus x -o y").code, 2);
}

TEST(Cli, DemoWritesTheContractOutputs) {
  const fs::path out = temp_dir("demo");
  auto r = run("demo --size 40 -o " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"surface.vtp", "tets.vtu", "tets.msh", "report.json"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  // No temporaries left behind.
  for (const auto& f : files_in(out)) EXPECT_EQ(f.filename().string().find(".labelmesh-tmp"), std::string::npos) << f;
  const json rep = read_json(out / "report.json");
  EXPECT_EQ(rep["program"]["name"], "labelmesh");
  EXPECT_FALSE(rep["program"]["version"].get<std::string>().empty());
  EXPECT_TRUE(rep["config"].contains("target-ratio"));
  EXPECT_EQ(rep["input"]["labels"].size(), 10u);  // background + 8 segments + vessel
  EXPECT_EQ(rep["surface"]["self_intersecting_pairs"], 0);
  EXPECT_EQ(rep["surface"]["open_edges"]["total"], 0);
  EXPECT_EQ(rep["tets"]["per_label"].size(), 9u);
  for (const auto& stage : {"read", "extract", "smooth", "validate", "simplify", "tets", "write"}) {
    EXPECT_TRUE(rep["timing_seconds"].contains(stage)) << stage;
  }
  // Per-label tet volume equals the surface's, and stays near the voxel volume.
  for (const auto& l : rep["tets"]["per_label"]) {
    EXPECT_NEAR(l["volume_mm3"].get<double>(), l["surface_volume_mm3"].get<double>(),
                1e-6 * l["surface_volume_mm3"].get<double>());
    EXPECT_NEAR(l["volume_mm3"].get<double>() / l["voxel_mm3"].get<double>(), 1.0, 0.05) << l.dump();
  }
}

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// report.json without what legitimately differs between runs: timings, memory, the command line,
// the thread count and the output folder.
// Removes every "seconds" and "seconds_per_part" member (stage timings), at any depth.
void erase_timings(json& j) {
  if (!j.is_object() && !j.is_array()) return;
  if (j.is_object()) {
    j.erase("seconds");
    j.erase("seconds_per_part");
  }
  for (auto& v : j) erase_timings(v);
}

json report_without_run_fields(const fs::path& p) {
  json r = read_json(p);
  erase_timings(r);
  r.erase("timing_seconds");
  r.erase("peak_memory_mb");
  r["program"].erase("command");
  r["config"].erase("threads");
  r["config"].erase("output");
  r["outputs"].erase("folder");
  return r;
}

// --threads 1, 2 and 5 (more than this machine's cores: the TBB pool is raised for it) write
// byte-identical files, end to end: extraction, smoothing, validation, repair, simplification,
// Hausdorff, tets and writers. Two runs: the default pipeline, and one whose over-smoothing makes
// the repair stage work.
TEST(Cli, OutputsAreIdenticalForAnyThreadCount) {
  struct Case {
    std::string name, args;
  };
  for (const Case& c : {Case{"default", "demo --size 40 -q --formats vtp,vtu,msh,inp"},
                        Case{"repair", "demo --size 32 -q --no-tets --smooth laplacian --smooth-iterations 30 "
                                       "--smooth-lambda 0.9"}}) {
    std::vector<fs::path> outs;
    for (int threads : {1, 2, 5}) {
      outs.push_back(temp_dir("threads_" + c.name + std::to_string(threads)));
      auto r = run(c.args + " --threads " + std::to_string(threads) + " -o " + outs.back().string());
      ASSERT_EQ(r.code, 0) << c.name << " " << threads << ": " << r.output;
    }
    if (c.name == "repair") {  // the case does exercise repair
      EXPECT_GT(read_json(outs[0] / "report.json")["surface"]["validation"]["repair"]["initial_pairs"].get<int>(), 0);
    }
    std::vector<std::string> names;
    for (const auto& f : files_in(outs[0])) names.push_back(f.filename().string());
    EXPECT_GE(names.size(), c.name == "default" ? 5u : 2u);
    for (std::size_t i = 1; i < outs.size(); ++i) {
      EXPECT_EQ(files_in(outs[i]).size(), names.size()) << c.name;
      for (const auto& n : names) {
        if (n == "report.json") {
          const json a = report_without_run_fields(outs[0] / n), b = report_without_run_fields(outs[i] / n);
          EXPECT_TRUE(a == b) << c.name << " " << n << ": " << json::diff(a, b).dump();
        } else {
          std::string a = file_bytes(outs[0] / n), b = file_bytes(outs[i] / n);
          if (n == "report.html") {
            // The page's run details (stage times, the configuration with --threads and -o).
            for (std::string* h : {&a, &b}) {
              const auto from = h->find("<h2 id=\"details\">"), to = h->find("</details>");
              if (from != std::string::npos && to != std::string::npos && to > from) h->erase(from, to - from);
            }
          }
          EXPECT_FALSE(a.empty()) << n;
          EXPECT_TRUE(a == b) << c.name << ": " << n << " differs between 1 and " << (i == 1 ? 2 : 5) << " threads";
        }
      }
    }
  }
}

// The CLI re-executes itself once with glibc's huge-page malloc tunable (pipelines/src/
// huge_pages.cpp); report.json says whether it ran with it. The surface is byte-identical either
// way, and LABELMESH_HUGE_PAGES=0 turns it off.
TEST(Cli, HugePagesChangeTimesNotOutputs) {
  const fs::path on = temp_dir("huge_on"), off = temp_dir("huge_off");
  const std::string args = "demo --size 32 -q --no-tets --formats vtp -o ";
  auto a = run(args + on.string());
  ASSERT_EQ(a.code, 0) << a.output;
  auto b = labelmesh::testing::run_shell("LABELMESH_HUGE_PAGES=0 " + std::string(LABELMESH_CLI) + " " + args + off.string());
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_FALSE(read_json(off / "report.json")["program"]["malloc_huge_pages"].get<bool>());
  std::ifstream thp("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string mode;
#if !defined(__SANITIZE_ADDRESS__)
  if (std::getline(thp, mode) && mode.find("[never]") == std::string::npos)
    EXPECT_TRUE(read_json(on / "report.json")["program"]["malloc_huge_pages"].get<bool>());
#endif
  EXPECT_EQ(file_bytes(on / "surface.vtp"), file_bytes(off / "surface.vtp"));
  EXPECT_FALSE(file_bytes(on / "surface.vtp").empty());
}

// Self-intersections are checked globally only where no earlier check covers the surface, and
// report.json says why for each stage; --full-validation checks everywhere and confirms the
// skipped checks would have found nothing.
TEST(Cli, SelfIntersectionChecksAreNotRepeated) {
  const fs::path raw = temp_dir("raw_only");
  auto r = run("demo --size 24 -q --no-tets --no-simplify --smooth none -o " + raw.string());
  ASSERT_EQ(r.code, 0) << r.output;
  json v = read_json(raw / "report.json")["surface"]["validation"];
  EXPECT_NE(v["after_smoothing"]["self_intersections"].get<std::string>().find("by construction"), std::string::npos);
  EXPECT_FALSE(v["after_smoothing"].contains("self_intersecting_pairs"));  // nothing claimed
  EXPECT_NE(v["final"]["self_intersections"].get<std::string>().find("by construction"), std::string::npos);

  const fs::path lean = temp_dir("lean"), full = temp_dir("full");
  r = run("demo --size 32 -q --no-tets -o " + lean.string());
  ASSERT_EQ(r.code, 0) << r.output;
  r = run("demo --size 32 -q --no-tets --full-validation -o " + full.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const json a = read_json(lean / "report.json"), b = read_json(full / "report.json");
  EXPECT_EQ(a["surface"]["validation"]["after_smoothing"]["self_intersections"],
            "checked globally (exact predicates)");
  EXPECT_NE(a["surface"]["validation"]["final"]["self_intersections"].get<std::string>().find("every collapse"),
            std::string::npos);
  EXPECT_EQ(b["surface"]["validation"]["final"]["self_intersections"], "checked globally (exact predicates)");
  EXPECT_EQ(b["surface"]["validation"]["final"]["self_intersecting_pairs"], 0);
  EXPECT_EQ(file_bytes(lean / "surface.vtp"), file_bytes(full / "surface.vtp"));  // checks only

  // The raw surface checked anyway has no intersecting pair.
  const fs::path raw_full = temp_dir("raw_full");
  r = run("demo --size 24 -q --no-tets --no-simplify --smooth none --full-validation -o " + raw_full.string());
  ASSERT_EQ(r.code, 0) << r.output;
  v = read_json(raw_full / "report.json")["surface"]["validation"];
  EXPECT_EQ(v["after_smoothing"]["self_intersections"], "checked globally (exact predicates)");
  EXPECT_EQ(v["after_smoothing"]["self_intersecting_pairs"], 0);
  EXPECT_EQ(v["final"]["self_intersecting_pairs"], 0);
}

// The independent check: VTK and meshio read our files, count and measure.
TEST(Cli, OutputsReadBackWithVtkAndMeshio) {
  const fs::path out = temp_dir("readback");
  auto r = run("mesh " + data("totalseg_example_seg_mr.nii.gz") + " -o " + out.string() + " -q");
  ASSERT_EQ(r.code, 0) << r.output;
  const fs::path script = out / "check.py";
  std::ofstream(script) << R"PY(
import json, sys
import vtk, meshio, numpy as np
from vtk.util.numpy_support import vtk_to_numpy
d = sys.argv[1]
res = {}
rd = vtk.vtkXMLPolyDataReader(); rd.SetFileName(d + "/surface.vtp"); rd.Update()
pd = rd.GetOutput()
labels = vtk_to_numpy(pd.GetCellData().GetArray("labels"))
res["surface_triangles"] = pd.GetNumberOfCells()
res["surface_points"] = pd.GetNumberOfPoints()
res["surface_labels"] = sorted(set(int(x) for x in labels.flatten()) - {0})
res["node_class_max"] = int(vtk_to_numpy(pd.GetPointData().GetArray("node_class")).max())
res["bounds"] = list(pd.GetBounds())
m = meshio.read(d + "/tets.vtu")
tets = m.cells_dict["tetra"]; mat = m.cell_data_dict["material"]["tetra"]
p = m.points[tets]
vol = np.abs(np.einsum("ij,ij->i", p[:,1]-p[:,0], np.cross(p[:,2]-p[:,0], p[:,3]-p[:,0]))) / 6
res["tets"] = int(len(tets))
res["volume_per_label"] = {str(int(l)): float(vol[mat == l].sum()) for l in np.unique(mat)}
g = meshio.read(d + "/tets.msh")
res["msh_tets"] = int(sum(len(c.data) for c in g.cells if c.type == "tetra"))
print(json.dumps(res))
)PY";
  auto py = std::string(LABELMESH_SYSTEM_PYTHON) + " " + script.string() + " " + out.string() + " 2>&1";
  FILE* p = popen(py.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string text;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) text.append(buf, n);
  ASSERT_EQ(pclose(p), 0) << text;
  const json got = json::parse(text.substr(text.find('{')));
  const json rep = read_json(out / "report.json");
  EXPECT_EQ(got["surface_triangles"], rep["surface"]["triangles"]);
  EXPECT_EQ(got["surface_points"], rep["surface"]["vertices"]);
  EXPECT_EQ(got["tets"], rep["tets"]["count"]);
  EXPECT_EQ(got["msh_tets"], rep["tets"]["count"]);
  EXPECT_LE(got["node_class_max"].get<int>(), 4);
  // Every input label is in the surface and in the tets, with the voxel volume (within 5%).
  std::vector<int> input_labels;
  for (const auto& l : rep["input"]["labels"]) {
    if (l["label"] == 0) continue;
    input_labels.push_back(l["label"]);
    const std::string key = std::to_string(l["label"].get<int>());
    ASSERT_TRUE(got["volume_per_label"].contains(key)) << key;
    const double voxel = l["volume_mm3"];
    if (l["voxels"].get<int>() >= 1000) {
      EXPECT_NEAR(got["volume_per_label"][key].get<double>() / voxel, 1.0, 0.05) << key;
    }
  }
  EXPECT_EQ(got["surface_labels"].get<std::vector<int>>(), input_labels);
  // Physical placement: the surface lies within the image's physical bounding box (voxel
  // boundaries), with half a voxel of slack for Taubin smoothing's slight outward overshoot.
  const auto& in = rep["input"];
  for (int a = 0; a < 3; ++a) {
    double lo = 1e300, hi = -1e300;
    for (int corner = 0; corner < 8; ++corner) {
      double x = in["origin"][a].get<double>();
      for (int b = 0; b < 3; ++b) {
        const double idx = ((corner >> b) & 1) ? in["dimensions"][b].get<double>() - 0.5 : -0.5;
        x += in["direction"][3 * a + b].get<double>() * idx * in["spacing"][b].get<double>();
      }
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    const double slack = 0.5 * in["spacing"][a].get<double>();
    EXPECT_GE(got["bounds"][2 * a].get<double>(), lo - slack);
    EXPECT_LE(got["bounds"][2 * a + 1].get<double>(), hi + slack);
    EXPECT_LE(got["bounds"][2 * a].get<double>(), lo + 0.5 * (hi - lo));  // not shifted away
  }
}

TEST(Cli, RealLiverSegmentationMeshes) {
  const fs::path out = temp_dir("liver");
  auto r = run("mesh " + data("cgal_liver.nii.gz") + " -o " + out.string() + " --preset liver-fe -q");
  ASSERT_EQ(r.code, 0) << r.output;
  const json rep = read_json(out / "report.json");
  EXPECT_EQ(rep["config"]["preset"], "liver-fe");
  EXPECT_TRUE(fs::exists(out / "tets.inp"));  // the preset's formats
  // The preset resolves contacts (regions touching only along a voxel edge or at a corner).
  ASSERT_TRUE(rep.contains("contacts"));
  EXPECT_LT(rep["contacts"]["contacts_after"].get<int>(), rep["contacts"]["contacts_before"].get<int>());
  EXPECT_EQ(rep["surface"]["self_intersecting_pairs"], 0);
  EXPECT_EQ(rep["surface"]["open_edges"]["total"], 0);
  std::set<int> tet_labels;
  for (const auto& l : rep["tets"]["per_label"]) tet_labels.insert(l["label"].get<int>());
  EXPECT_EQ(tet_labels, (std::set<int>{84, 85, 127, 255}));
}

// 61 labels, many meeting along lines and touching diagonally: the windowed-sinc smoothing lays
// unconnected vertices within 1e-8 mm of each other there, which TetGen merged before they were
// separated (it then refused the surface: "duplicated facets", exit 5).
TEST(Cli, RealTotalSegmentatorFileMeshes) {
  const fs::path out = temp_dir("totalseg");
  auto r = run("mesh " + data("totalseg_example_seg_fast_force_split.nii.gz") + " -o " + out.string() + " -q");
  ASSERT_EQ(r.code, 0) << r.output;
  const json rep = read_json(out / "report.json");
  EXPECT_EQ(rep["surface"]["self_intersecting_pairs"], 0);
  EXPECT_EQ(rep["surface"]["open_edges"]["total"], 0);
  EXPECT_GT(rep["surface"]["vertex_separation"]["pairs_found"].get<int>(), 0);
  EXPECT_GT(rep["surface"]["vertex_separation"]["pairs_separated"].get<int>(), 0);
  EXPECT_LT(rep["surface"]["vertex_separation"]["closest_before_mm"].get<double>(), 1e-6);
  EXPECT_EQ(rep["surface"]["junction_zip"]["undone"], false);
  EXPECT_GT(rep["surface"]["junction_zip"]["caps_removed"].get<int>(), 0);
  EXPECT_EQ(rep["tets"]["per_label"].size(), 61u);
  // Within half a voxel of the smoothed surface, both ways (the simplifier's deviation bound
  // and the undo of the relaxation's far moves; before them 0.74 voxel), and where the largest
  // distance is.
  const json& h = rep["surface"]["hausdorff_to_smoothed"];
  EXPECT_LE(h["voxels"].get<double>(), 0.5) << h.dump();
  EXPECT_EQ(h["smoothed_to_final_at_lps_mm"].size(), 3u);
  EXPECT_GT(rep["simplification"]["rejected_by_deviation"].get<int>(), 0);
  EXPECT_GT(rep["surface"]["deviation_restore"]["vertices_restored"].get<int>(), 0);
}

TEST(Cli, ValidationFailureSaysWhereAndWritesNoMesh) {
  // Heavy Laplacian smoothing folds thin parts of the phantom; with repair off this must stop
  // with exit 4, a message, and report.failed.json naming intersecting triangles.
  const fs::path out = temp_dir("validation");
  auto r = run("demo --size 32 -q --no-repair --smooth laplacian --smooth-iterations 100 --smooth-lambda 0.9 -o " +
               out.string());
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("self-intersecting"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "surface.vtp"));
  EXPECT_FALSE(fs::exists(out / "report.json"));
  ASSERT_TRUE(fs::exists(out / "report.failed.json"));
  const json rep = read_json(out / "report.failed.json");
  EXPECT_GT(rep["surface"]["validation"]["after_smoothing"]["self_intersecting_pairs"].get<int>(), 0);
  EXPECT_FALSE(rep["surface"]["validation"]["after_smoothing"]["first_pairs"].empty());
  // With repair on (the default), moderate over-smoothing is repaired and the run succeeds.
  const fs::path ok = temp_dir("repaired");
  r = run("demo --size 32 -q --smooth laplacian --smooth-iterations 30 --smooth-lambda 0.9 -o " + ok.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const json good = read_json(ok / "report.json");
  EXPECT_EQ(good["surface"]["self_intersecting_pairs"], 0);
  EXPECT_GT(good["surface"]["validation"]["repair"]["initial_pairs"].get<int>(), 0);  // repair did work
  EXPECT_EQ(good["surface"]["validation"]["repair"]["remaining_pairs"], 0);
}

TEST(Cli, ConfigFileAndCommandLineOverride) {
  const fs::path out = temp_dir("config");
  const fs::path cfg = out / "cfg.json";
  std::ofstream(cfg) << R"({"target-ratio": 0.2, "smooth-iterations": 5, "no-tets": true})";
  auto r = run("demo --size 24 -q -o " + (out / "a").string() + " --config " + cfg.string() + " --smooth-iterations 7");
  ASSERT_EQ(r.code, 0) << r.output;
  const json rep = read_json(out / "a" / "report.json");
  EXPECT_EQ(rep["config"]["smooth-iterations"], "7");  // command line wins
  EXPECT_EQ(rep["config"]["target-ratio"], "0.2");     // from the file
  EXPECT_FALSE(rep.contains("tets"));
  EXPECT_FALSE(fs::exists(out / "a" / "tets.vtu"));
  // TOML works too; an unknown key is a usage error naming it.
  const fs::path toml = out / "cfg.toml";
  std::ofstream(toml) << "no-tets = true\nbogus-option = 3\n";
  r = run("demo --size 16 -q -o " + (out / "b").string() + " --config " + toml.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("bogus-option"), std::string::npos) << r.output;
  r = run("demo --size 16 -q -o " + (out / "c").string() + " --preset no-such-preset");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("liver-fe"), std::string::npos) << r.output;  // lists the available ones
}

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = temp_dir("bad"); }
  // Runs on `input`, expects a one-line error naming the file, the exit code, and no outputs.
  void expect_rejected(const fs::path& input, int code, const std::string& words) {
    const fs::path out = dir_ / ("out_" + input.filename().string());
    auto r = run("mesh " + input.string() + " -o " + out.string() + " -q");
    EXPECT_EQ(r.code, code) << r.output;
    EXPECT_NE(r.output.find(input.string()), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(words), std::string::npos) << r.output;
    EXPECT_TRUE(files_in(out).empty()) << out;
  }
  fs::path dir_;
};

TEST_F(BadInput, MissingFile) { expect_rejected(dir_ / "missing.nii.gz", 3, "missing.nii.gz"); }

TEST_F(BadInput, TruncatedGzip) {
  std::ifstream in(data("totalseg_example_seg_mr.nii.gz"), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(dir_ / "truncated.nii.gz", std::ios::binary).write(bytes.data(), bytes.size() / 2);
  expect_rejected(dir_ / "truncated.nii.gz", 3, "truncated.nii.gz");
}

TEST_F(BadInput, TwoDImage) {
  write_nifti<short>(dir_ / "flat.nii", {8, 8}, 4, 16, std::vector<short>(64, 1));
  expect_rejected(dir_ / "flat.nii", 3, "2D");
}

TEST_F(BadInput, FourDWithSeveralVolumes) {
  write_nifti<short>(dir_ / "fourd.nii", {4, 4, 4, 2}, 4, 16, std::vector<short>(128, 1));
  expect_rejected(dir_ / "fourd.nii", 3, "4D");
}

TEST_F(BadInput, NonIntegralFloats) {
  std::vector<float> v(64, 1.0f);
  v[5] = 2.5f;
  write_nifti<float>(dir_ / "float.nii", {4, 4, 4}, 16, 32, v);
  expect_rejected(dir_ / "float.nii", 3, "integ");
}

TEST_F(BadInput, NegativeLabels) {
  std::vector<short> v(64, 1);
  v[3] = -2;
  write_nifti<short>(dir_ / "negative.nii", {4, 4, 4}, 4, 16, v);
  expect_rejected(dir_ / "negative.nii", 3, "negative");
}

TEST_F(BadInput, NoLabelledVoxel) {
  write_nifti<short>(dir_ / "empty.nii", {4, 4, 4}, 4, 16, std::vector<short>(64, 0));
  expect_rejected(dir_ / "empty.nii", 3, "labelled");
}

TEST_F(BadInput, UnwritableOutputFolder) {
  std::ofstream(dir_ / "afile") << "x";
  auto r = run("mesh " + data("cgal_420.nii.gz") + " -o " + (dir_ / "afile" / "sub").string() + " -q");
  EXPECT_EQ(r.code, 6) << r.output;
  EXPECT_NE(r.output.find("afile"), std::string::npos) << r.output;
}

TEST_F(BadInput, FailedRunKeepsTheGoodEarlierOutput) {
  const fs::path out = dir_ / "keep";
  ASSERT_EQ(run("mesh " + data("cgal_12323.nii.gz") + " -o " + out.string() + " -q").code, 0);
  std::ifstream before_in(out / "report.json");
  const std::string before((std::istreambuf_iterator<char>(before_in)), {});
  const auto files_before = files_in(out);
  write_nifti<short>(dir_ / "empty2.nii", {4, 4, 4}, 4, 16, std::vector<short>(64, 0));
  EXPECT_EQ(run("mesh " + (dir_ / "empty2.nii").string() + " -o " + out.string() + " -q").code, 3);
  std::ifstream after_in(out / "report.json");
  const std::string after((std::istreambuf_iterator<char>(after_in)), {});
  EXPECT_EQ(before, after);
  EXPECT_EQ(files_in(out), files_before);
}

TEST(Cli, ValidOddInputs) {
  const fs::path d = temp_dir("odd");
  // Sparse labels 3 and 1605, no background at all, one label only, the largest label value.
  std::vector<int> sparse(6 * 5 * 4);
  for (size_t i = 0; i < sparse.size(); ++i) sparse[i] = (i % 6) < 3 ? 3 : 1605;
  write_nifti<int>(d / "sparse.nii", {6, 5, 4}, 8, 32, sparse);
  std::vector<int> big(27, 1);
  big[13] = 2147483647;
  write_nifti<int>(d / "big.nii", {3, 3, 3}, 8, 32, big);
  write_nifti<unsigned char>(d / "single.nii", {5, 5, 5}, 2, 8, std::vector<unsigned char>(125, 7));
  for (const char* f : {"sparse.nii", "big.nii", "single.nii"}) {
    const fs::path out = d / (std::string("out_") + f);
    auto r = run("mesh " + (d / f).string() + " -o " + out.string() + " -q");
    ASSERT_EQ(r.code, 0) << f << ": " << r.output;
    const json rep = read_json(out / "report.json");
    // Every input label is meshed; labels of a few voxels shrink under smoothing (a lone voxel is
    // all staircase), so volumes are checked for labels of 27 voxels or more.
    std::set<int> in_labels, tet_labels;
    for (const auto& l : rep["input"]["labels"])
      if (l["label"] != 0) in_labels.insert(l["label"].get<int>());
    for (const auto& l : rep["tets"]["per_label"]) {
      tet_labels.insert(l["label"].get<int>());
      if (l["voxel_mm3"].get<double>() >= 27) {
        EXPECT_NEAR(l["volume_mm3"].get<double>(), l["voxel_mm3"].get<double>(), 0.2 * l["voxel_mm3"].get<double>()) << f;
      }
    }
    EXPECT_EQ(in_labels, tet_labels) << f;
  }
}

}  // namespace
