// Tet-mesh writers, each file read back by an independent reader (VTK 9.1, meshio 5, the gmsh
// binary, xml.etree; see check_tets.py) and compared with the fixture's known per-label volumes
// and interfaces (counted on cube faces, independently of the writers' face extraction).
#include "labelmesh/io/write_tets.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "labelmesh/core/parallel.h"

#include "io/write_test_util.h"

namespace labelmesh::io {
namespace {

using testing::run_checker;
using testing::ScratchDir;
using testing::TetGrid;

LabelTable table() { return testing::test_table(); }  // 1 liver, 2 right kidney, 7 unnamed

struct Expected {
  TetGrid grid;
  TetMesh mesh;
  std::map<Label, double> volume;
  std::map<LabelPair, TetGrid::Interface> interfaces;
  // Documented tag rule: largest label + 1 + index of the pair in ascending order.
  std::map<LabelPair, int> tag;
  std::map<Label, std::string> sanitized = {{0, "background"}, {1, "liver"}, {2, "right_kidney"},
                                            {7, "label_7"}};
  Expected() : Expected(TetGrid{}) {}
  explicit Expected(const TetGrid& g)
      : grid(g), mesh(grid.mesh()), volume(grid.volume_per_label()), interfaces(grid.interfaces()) {
    int k = 0;
    for (const auto& [pair, f] : interfaces) tag[pair] = 8 + k++;
  }
};

// Counts, volumes per label and orientation of the tets.
void expect_tets(const nlohmann::json& j, const Expected& e, bool by_label = true) {
  EXPECT_EQ(j["points"].get<std::size_t>(), e.mesh.points.size());
  EXPECT_EQ(j["tets"].get<std::size_t>(), e.mesh.tets.size());
  const double h3 = e.grid.h * e.grid.h * e.grid.h;
  EXPECT_NEAR(j["min_tet_volume"].get<double>(), h3 / 6, 1e-12);  // all positive
  if (!by_label) return;
  ASSERT_EQ(j["volume_per_label"].size(), e.volume.size()) << j["volume_per_label"].dump();
  for (const auto& [label, vol] : e.volume) {
    const std::string key = std::to_string(label);
    EXPECT_NEAR(j["volume_per_label"][key].get<double>(), vol, 1e-9) << label;
    EXPECT_EQ(j["tets_per_label"][key].get<double>(), std::round(vol / h3) * 6) << label;
  }
}

// Interface triangle groups keyed by `key(pair)`: counts, and orientation (each label's
// interfaces enclose exactly its volume when signed + for pair[0] and - for pair[1]).
template <class KeyFn>
void expect_interfaces(const nlohmann::json& groups, const Expected& e, KeyFn key) {
  ASSERT_EQ(groups.size(), e.interfaces.size()) << groups.dump();
  std::map<Label, double> enclosed;
  for (const auto& [pair, f] : e.interfaces) {
    const std::string k = key(pair);
    ASSERT_TRUE(groups.contains(k)) << k << " in " << groups.dump();
    EXPECT_EQ(groups[k]["count"].get<std::int64_t>(), f.triangles) << k;
    const double sv = groups[k]["signed_volume"].get<double>();
    enclosed[pair[0]] += sv;
    enclosed[pair[1]] -= sv;
  }
  for (const auto& [label, vol] : e.volume) EXPECT_NEAR(enclosed[label], vol, 1e-9) << label;
}

TEST(WriteTets, FixtureHasExpectedInterfaces) {
  const Expected e;
  std::vector<LabelPair> pairs;
  for (const auto& [p, f] : e.interfaces) pairs.push_back(p);
  EXPECT_EQ(pairs, (std::vector<LabelPair>{{1, 0}, {1, 2}, {2, 0}, {2, 7}, {7, 0}}));
  EXPECT_EQ(e.interfaces.at({1, 2}).triangles, 2 * 3 * 2);  // the x = 2 plane: 3 x 2 cube faces
  EXPECT_EQ(e.interfaces.at({2, 7}).triangles, 2 * 3);      // three faces of the corner cube
  EXPECT_EQ(e.mesh.tets.size(), 4u * 3 * 2 * 6);
}

TEST(WriteTets, VtuReadByVtkAndMeshio) {
  ScratchDir dir;
  const Expected e;
  const std::string path = dir.file("tets.vtu");
  ASSERT_TRUE(write_tets_vtu(path, e.mesh, table()).ok());
  for (const std::string kind : {"vtu", "vtu-meshio"}) {
    const auto j = run_checker("check_tets.py", kind, path);
    ASSERT_TRUE(j["ok"].get<bool>()) << j.dump();
    expect_tets(j, e);
    EXPECT_EQ(j["labels"].get<std::vector<Label>>(), e.mesh.labels) << kind;
    if (kind == "vtu") {
      EXPECT_EQ(j["cell_types"], nlohmann::json::array({10}));
      EXPECT_EQ(j["material_type"], "int");
      EXPECT_DOUBLE_EQ(j["first_points"][1][0].get<double>(), e.mesh.points[1][0]);
    }
  }
}

TEST(WriteTets, MshReadByMeshio) {
  ScratchDir dir;
  const Expected e;
  const std::string path = dir.file("tets.msh");
  ASSERT_TRUE(write_tets_msh(path, e.mesh, table()).ok());
  const auto j = run_checker("check_tets.py", "msh", path);
  ASSERT_TRUE(j["ok"].get<bool>()) << j.dump();
  expect_tets(j, e);
  expect_interfaces(j["tri_groups"], e, [&](LabelPair p) { return std::to_string(e.tag.at(p)); });
  const auto& names = j["physical_names"];
  EXPECT_EQ(names["3"]["1"], "liver");
  EXPECT_EQ(names["3"]["2"], "right kidney");
  EXPECT_EQ(names["3"]["7"], "label_7");
  EXPECT_EQ(names["2"][std::to_string(e.tag.at({1, 0}))], "liver|background");
  EXPECT_EQ(names["2"][std::to_string(e.tag.at({1, 2}))], "liver|right kidney");
  EXPECT_EQ(names["2"][std::to_string(e.tag.at({2, 7}))], "right kidney|label_7");
  EXPECT_EQ(names["2"][std::to_string(e.tag.at({7, 0}))], "label_7|background");
}

// A grid of several of find_tet_interfaces' chunks (32,768 tets, 16,384 vertices each): the
// file is the same for 1, 2 and 5 threads, and meshio reads its interfaces as counted on the cubes.
TEST(WriteTets, MshOfManyChunksIsTheSameForAnyThreadCount) {
  ScratchDir dir;
  TetGrid g;
  g.nx = 30;
  g.ny = 30;
  g.nz = 28;
  const Expected e(g);
  ASSERT_GT(e.mesh.tets.size(), 4u * 32768);
  ASSERT_GT(e.mesh.points.size(), 16384u);
  std::vector<std::string> bytes;
  for (int threads : {1, 2, 5}) {
    const std::string path = dir.file("tets" + std::to_string(threads) + ".msh");
    Status st;
    core::with_threads(threads, [&] { st = write_tets_msh(path, e.mesh, table()); });
    ASSERT_TRUE(st.ok()) << st.message();
    std::ifstream in(path, std::ios::binary);
    bytes.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  EXPECT_FALSE(bytes[0].empty());
  EXPECT_TRUE(bytes[1] == bytes[0]) << "2 threads";
  EXPECT_TRUE(bytes[2] == bytes[0]) << "5 threads";
  const auto j = run_checker("check_tets.py", "msh", dir.file("tets1.msh"));
  ASSERT_TRUE(j["ok"].get<bool>()) << j.dump();
  expect_tets(j, e);
  expect_interfaces(j["tri_groups"], e, [&](LabelPair p) { return std::to_string(e.tag.at(p)); });
}

TEST(WriteTets, MshAcceptedByGmsh) {
  ScratchDir dir;
  const Expected e;
  const std::string path = dir.file("tets.msh");
  ASSERT_TRUE(write_tets_msh(path, e.mesh, table()).ok());
  const auto j = run_checker("check_tets.py", "gmsh", path);
  ASSERT_TRUE(j["ok"].get<bool>()) << j.dump();
  EXPECT_EQ(j["check_returncode"].get<int>(), 0) << j.dump();
  EXPECT_TRUE(j["check_errors"].empty()) << j.dump();
  EXPECT_EQ(j["save_returncode"].get<int>(), 0) << j.dump();
  EXPECT_TRUE(j["save_errors"].empty()) << j.dump();
  ASSERT_TRUE(j.contains("resaved")) << j.dump();
  // What gmsh itself wrote back still has our labels, volumes and interfaces.
  expect_tets(j["resaved"], e);
  expect_interfaces(j["resaved"]["tri_groups"], e,
                    [&](LabelPair p) { return std::to_string(e.tag.at(p)); });
}

TEST(WriteTets, MeditReadByMeshio) {
  ScratchDir dir;
  const Expected e;
  const std::string path = dir.file("tets.mesh");
  ASSERT_TRUE(write_tets_medit(path, e.mesh, table()).ok());
  const auto j = run_checker("check_tets.py", "medit", path);
  ASSERT_TRUE(j["ok"].get<bool>()) << j.dump();
  expect_tets(j, e);
  expect_interfaces(j["tri_groups"], e, [&](LabelPair p) { return std::to_string(e.tag.at(p)); });
}

TEST(WriteTets, AbaqusReadByMeshio) {
  ScratchDir dir;
  const Expected e;
  const std::string path = dir.file("tets.inp");
  ASSERT_TRUE(write_tets_abaqus(path, e.mesh, table()).ok());
  const auto j = run_checker("check_tets.py", "inp", path);
  ASSERT_TRUE(j["ok"].get<bool>()) << j.dump();
  EXPECT_EQ(j["points"].get<std::size_t>(), e.mesh.points.size());
  EXPECT_EQ(j["tets"].get<std::size_t>(), e.mesh.tets.size());
  const double h3 = e.grid.h * e.grid.h * e.grid.h;
  ASSERT_EQ(j["cell_sets"].size(), 3u) << j["cell_sets"].dump();
  for (const auto& [label, vol] : e.volume) {
    const auto& set = j["cell_sets"][e.sanitized.at(label)];
    ASSERT_TRUE(set.is_object()) << e.sanitized.at(label);
    EXPECT_NEAR(set["volume"].get<double>(), vol, 1e-9);
    EXPECT_NEAR(set["min_volume"].get<double>(), h3 / 6, 1e-12);
    EXPECT_EQ(set["count"].get<double>(), std::round(vol / h3) * 6);
  }
  ASSERT_EQ(j["point_sets"].size(), e.interfaces.size());
  for (const auto& [pair, f] : e.interfaces) {
    const std::string name = e.sanitized.at(pair[0]) + "__" + e.sanitized.at(pair[1]);
    const std::vector<std::int32_t> expected(f.nodes.begin(), f.nodes.end());
    EXPECT_EQ(j["point_sets"][name].get<std::vector<std::int32_t>>(), expected) << name;
  }
}

TEST(WriteTets, FebioParsedAsXml) {
  ScratchDir dir;
  const Expected e;
  const std::string path = dir.file("tets.feb");
  ASSERT_TRUE(write_tets_febio(path, e.mesh, table()).ok());
  const auto j = run_checker("check_tets.py", "feb", path);
  ASSERT_TRUE(j["ok"].get<bool>()) << j.dump();
  expect_tets(j, e, /*by_label=*/false);
  EXPECT_EQ(j["spec_version"], "3.0");
  EXPECT_TRUE(j["element_ids_sequential"].get<bool>());
  const double h3 = e.grid.h * e.grid.h * e.grid.h;
  for (const auto& [label, vol] : e.volume) {
    const std::string name = e.sanitized.at(label);
    EXPECT_NEAR(j["volume_per_name"][name].get<double>(), vol, 1e-9) << name;
    EXPECT_EQ(j["tets_per_name"][name].get<double>(), std::round(vol / h3) * 6) << name;
  }
  expect_interfaces(j["tri_groups"], e, [&](LabelPair p) {
    return e.sanitized.at(p[0]) + "__" + e.sanitized.at(p[1]);
  });
  EXPECT_EQ(j["domains"], nlohmann::json::parse(R"([["liver","liver"],["right_kidney","right_kidney"],["label_7","label_7"]])"));
  EXPECT_EQ(j["materials"], nlohmann::json::parse(R"(["liver","right_kidney","label_7"])"));
}

TEST(WriteTets, TetgenReadByMeshio) {
  ScratchDir dir;
  const Expected e;
  const std::string base = dir.file("tets");
  ASSERT_TRUE(write_tets_tetgen(base, e.mesh, table()).ok());
  const auto j = run_checker("check_tets.py", "tetgen", base);
  ASSERT_TRUE(j["ok"].get<bool>()) << j.dump();
  expect_tets(j, e);
  expect_interfaces(j["tri_groups"], e, [&](LabelPair p) { return std::to_string(e.tag.at(p)); });
  EXPECT_EQ(j["face_markers"].get<int>(), 1);
}

TEST(WriteTets, InvalidMeshesAndPathsAreReported) {
  ScratchDir dir;
  const Expected e;
  { std::ofstream(dir.file("file.txt")) << "x"; }
  const std::string bad = dir.file("file.txt/sub/tets");
  for (auto* writer : {&write_tets_vtu, &write_tets_msh, &write_tets_medit, &write_tets_abaqus,
                       &write_tets_febio, &write_tets_tetgen}) {
    const Status s = (*writer)(bad, e.mesh, {});
    EXPECT_EQ(s.code(), StatusCode::kIoError);
    EXPECT_EQ(s.message().rfind(bad, 0), 0u) << s.message();
  }
  TetMesh zero = e.mesh;
  zero.labels[5] = 0;
  Status s = write_tets_msh(dir.file("z.msh"), zero, {});
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find("label 0"), std::string::npos) << s.message();
  TetMesh out_of_range = e.mesh;
  out_of_range.tets[3][2] = static_cast<std::int32_t>(e.mesh.points.size());
  EXPECT_EQ(write_tets_vtu(dir.file("r.vtu"), out_of_range, {}).code(), StatusCode::kInvalidInput);
  TetMesh triple = e.mesh;  // the same tet three times: a face shared by three tets
  triple.tets.push_back(triple.tets[0]);
  triple.tets.push_back(triple.tets[0]);
  triple.labels.push_back(1);
  triple.labels.push_back(1);
  s = write_tets_medit(dir.file("t.mesh"), triple, {});
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find("shared by 3 tets"), std::string::npos) << s.message();
}

TEST(WriteTets, EmptyMeshGivesValidEmptyFiles) {
  ScratchDir dir;
  const TetMesh empty;
  ASSERT_TRUE(write_tets_vtu(dir.file("e.vtu"), empty, {}).ok());
  ASSERT_TRUE(write_tets_msh(dir.file("e.msh"), empty, {}).ok());
  const auto v = run_checker("check_tets.py", "vtu", dir.file("e.vtu"));
  ASSERT_TRUE(v["ok"].get<bool>()) << v.dump();
  EXPECT_EQ(v["tets"].get<int>(), 0);
  const auto g = run_checker("check_tets.py", "gmsh", dir.file("e.msh"));
  ASSERT_TRUE(g["ok"].get<bool>()) << g.dump();
  EXPECT_EQ(g["check_returncode"].get<int>(), 0) << g.dump();
  EXPECT_TRUE(g["check_errors"].empty()) << g.dump();
}

}  // namespace
}  // namespace labelmesh::io
