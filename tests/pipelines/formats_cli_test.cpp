// Issue "formats and interoperability" through the CLI: a 3D Slicer .seg.nrrd with names,
// colours and sparse label values round-trips into names in tets.msh and tets.inp; --formats
// writes every format; --space RAS mirrors x and y; --labels-only/--merge select labels.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

int run(const std::string& args, std::string* output = nullptr) {
  const std::string cmd = std::string(LABELMESH_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("labelmesh_fmt_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A 10x8x6 Slicer segmentation: two named segments with sparse values 3 and 1605, one layer.
void write_seg_nrrd(const fs::path& path) {
  const int nx = 10, ny = 8, nz = 6;
  std::vector<std::uint16_t> v(nx * ny * nz, 0);
  for (int k = 1; k < nz - 1; ++k)
    for (int j = 1; j < ny - 1; ++j)
      for (int i = 1; i < nx - 1; ++i) v[i + nx * (j + ny * k)] = i < nx / 2 ? 3 : 1605;
  std::ofstream out(path, std::ios::binary);
  out << "NRRD0004\n"
         "type: unsigned short\n"
         "dimension: 3\n"
         "space: left-posterior-superior\n"
         "sizes: 10 8 6\n"
         "space directions: (1.5,0,0) (0,1.5,0) (0,0,2)\n"
         "kinds: domain domain domain\n"
         "endian: little\n"
         "encoding: raw\n"
         "space origin: (10,20,30)\n"
         "Segment0_ID:=Segment_1\n"
         "Segment0_Name:=Left lobe\n"
         "Segment0_Color:=0.9 0.2 0.1\n"
         "Segment0_LabelValue:=3\n"
         "Segment0_Layer:=0\n"
         "Segment1_ID:=Segment_2\n"
         "Segment1_Name:=Right lobe\n"
         "Segment1_Color:=0.1 0.3 0.8\n"
         "Segment1_LabelValue:=1605\n"
         "Segment1_Layer:=0\n"
         "\n";
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * 2));
}

TEST(FormatsCli, SegNrrdNamesReachMshAndInp) {
  const fs::path d = temp_dir("seg");
  write_seg_nrrd(d / "lobes.seg.nrrd");
  std::string out;
  ASSERT_EQ(run("mesh " + (d / "lobes.seg.nrrd").string() + " -o " + (d / "out").string() +
                    " -q --formats vtp,vtk,stl,obj,ply,vtu,msh,mesh,inp,feb,tetgen", &out), 0) << out;
  for (const char* f : {"surface.vtp", "surface.vtk", "surface.obj", "surface.ply", "tets.vtu", "tets.msh",
                        "tets.mesh", "tets.inp", "tets.feb", "tets.node", "tets.ele", "tets.face", "report.json"}) {
    EXPECT_TRUE(fs::exists(d / "out" / f)) << f;
  }
  EXPECT_TRUE(fs::exists(d / "out" / "labels" / "Left_lobe.stl"));
  EXPECT_TRUE(fs::exists(d / "out" / "labels" / "Right_lobe.stl"));
  const std::string msh = slurp(d / "out" / "tets.msh");
  EXPECT_NE(msh.find("3 3 \"Left lobe\""), std::string::npos);
  EXPECT_NE(msh.find("3 1605 \"Right lobe\""), std::string::npos);
  const std::string inp = slurp(d / "out" / "tets.inp");
  EXPECT_NE(inp.find("ELSET=Left_lobe"), std::string::npos);
  EXPECT_NE(inp.find("ELSET=Right_lobe"), std::string::npos);
  const json rep = json::parse(slurp(d / "out" / "report.json"));
  std::set<std::string> names;
  for (const auto& l : rep["input"]["labels"])
    if (l.contains("name")) names.insert(l["name"]);
  EXPECT_EQ(names, (std::set<std::string>{"Left lobe", "Right lobe"}));
  // Independent reader: meshio reads every volume format with both labels.
  const fs::path script = d / "check.py";
  std::ofstream(script) << R"PY(
import sys, meshio, numpy as np
d = sys.argv[1]
for f, key in [("tets.vtu", "material"), ("tets.msh", "gmsh:physical"), ("tets.mesh", "medit:ref")]:
    m = meshio.read(d + "/" + f)
    vals = set(int(x) for x in m.cell_data_dict[key]["tetra"])
    assert vals == {3, 1605}, (f, vals)
m = meshio.read(d + "/tets.inp")
assert sum(len(c.data) for c in m.cells if c.type == "tetra") > 0
print("ok")
)PY";
  std::string py_out;
  FILE* p = popen((std::string(LABELMESH_SYSTEM_PYTHON) + " " + script.string() + " " + (d / "out").string() + " 2>&1").c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) py_out.append(buf, n);
  EXPECT_EQ(pclose(p), 0) << py_out;
}

TEST(FormatsCli, SpaceRasMirrorsXAndY) {
  const fs::path d = temp_dir("ras");
  ASSERT_EQ(run("demo --size 20 -q --no-tets -o " + (d / "lps").string()), 0);
  ASSERT_EQ(run("demo --size 20 -q --no-tets --space RAS --formats obj -o " + (d / "ras").string()), 0);
  ASSERT_EQ(run("demo --size 20 -q --no-tets --formats obj -o " + (d / "lps2").string()), 0);
  std::istringstream a(slurp(d / "lps2" / "surface.obj")), b(slurp(d / "ras" / "surface.obj"));
  std::string la, lb;
  int checked = 0;
  while (std::getline(a, la) && std::getline(b, lb)) {
    if (la.rfind("v ", 0) != 0) continue;
    double x1, y1, z1, x2, y2, z2;
    std::sscanf(la.c_str(), "v %lf %lf %lf", &x1, &y1, &z1);
    std::sscanf(lb.c_str(), "v %lf %lf %lf", &x2, &y2, &z2);
    EXPECT_DOUBLE_EQ(x1, -x2);
    EXPECT_DOUBLE_EQ(y1, -y2);
    EXPECT_DOUBLE_EQ(z1, z2);
    ++checked;
  }
  EXPECT_GT(checked, 100);
  const json rep = json::parse(slurp(d / "ras" / "report.json"));
  EXPECT_EQ(rep["outputs"]["space"], "RAS");
}

TEST(FormatsCli, LabelsOnlyMergeAndLabelTable) {
  const fs::path d = temp_dir("sel");
  std::ofstream(d / "names.txt") << "# ITK-SNAP Label Description File\n"
                                    "    0     0    0    0        0  0  0    \"Clear Label\"\n"
                                    "    2   255    0    0        1  1  1    \"Segment two\"\n"
                                    "    5     0  255    0        1  1  1    \"Segment five\"\n";
  std::string out;
  ASSERT_EQ(run("demo --size 24 -q --no-tets -o " + (d / "o").string() + " --labels " + (d / "names.txt").string() +
                    " --merge 1:2 --labels-only 2,5", &out), 0) << out;
  const json rep = json::parse(slurp(d / "o" / "report.json"));
  std::set<int> labels;
  for (const auto& l : rep["input"]["labels"]) labels.insert(l["label"].get<int>());
  EXPECT_EQ(labels, (std::set<int>{0, 2, 5}));
  bool named = false;
  for (const auto& l : rep["surface"]["triangles_per_interface"])
    if (l["names"][0] == "Segment two") named = true;
  EXPECT_TRUE(named);
  // Unknown label ids and bad tables are clear errors.
  EXPECT_EQ(run("demo --size 16 -q -o " + (d / "x").string() + " --labels-only 42", &out), 2);
  EXPECT_NE(out.find("42"), std::string::npos) << out;
  std::ofstream(d / "bad.txt") << "1 liver 300 0 0\n";
  EXPECT_EQ(run("demo --size 16 -q -o " + (d / "y").string() + " --labels " + (d / "bad.txt").string(), &out), 3);
  EXPECT_NE(out.find("bad.txt:1"), std::string::npos) << out;
}

}  // namespace
