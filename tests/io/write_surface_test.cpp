// Surface writers, each file read back by an independent reader (VTK 9.1 / meshio 5 in the system
// python, see check_surface.py) and compared with what was written.
#include "labelmesh/io/write_surface.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "io/write_test_util.h"
#include "labelmesh/io/output_set.h"

namespace labelmesh::io {
namespace {

using testing::run_checker;
using testing::ScratchDir;
using testing::two_boxes;

// Points equal to `tol` (0 = bit exact; float readers need about 1e-7 relative).
void expect_points(const nlohmann::json& got, const SurfaceMesh& m, double tol = 0.0) {
  ASSERT_EQ(got.size(), m.points.size());
  double worst = 0.0;
  std::size_t worst_at = 0;
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double d = std::abs(got[i][c].get<double>() - m.points[i][c]);
      if (d > worst) worst = d, worst_at = i;
    }
  }
  EXPECT_LE(worst, tol) << "point " << worst_at;
}

void expect_triangles(const nlohmann::json& got, const SurfaceMesh& m) {
  ASSERT_EQ(got.size(), m.triangles.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    ASSERT_EQ(got[t].size(), 3u) << t;
    for (int c = 0; c < 3; ++c) ASSERT_EQ(got[t][c].get<int>(), m.triangles[t][c]) << t;
  }
}

void expect_labels(const nlohmann::json& got, const SurfaceMesh& m) {
  ASSERT_EQ(got.size(), m.labels.size());
  for (std::size_t t = 0; t < m.labels.size(); ++t) {
    ASSERT_EQ(got[t][0].get<int>(), m.labels[t][0]) << t;
    ASSERT_EQ(got[t][1].get<int>(), m.labels[t][1]) << t;
  }
}

void expect_node_classes(const nlohmann::json& got, const SurfaceMesh& m) {
  ASSERT_EQ(got.size(), m.node_classes.size());
  for (std::size_t v = 0; v < m.node_classes.size(); ++v) {
    ASSERT_EQ(got[v].get<int>(), static_cast<int>(m.node_classes[v])) << v;
  }
}

TEST(WriteSurface, FixtureIsClosedAndOutward) {
  // Guards the fixture itself: signed volume of each label's boundary is its box volume.
  const SurfaceMesh m = two_boxes();
  std::map<Label, double> vol;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& a = m.points[m.triangles[t][0]];
    const auto& b = m.points[m.triangles[t][1]];
    const auto& c = m.points[m.triangles[t][2]];
    const double v = testing::tet_volume({0, 0, 0}, a, b, c);
    vol[m.labels[t][0]] += v;
    vol[m.labels[t][1]] -= v;
  }
  EXPECT_NEAR(vol[1], 1.0, 1e-12);
  EXPECT_NEAR(vol[2], 2.0, 1e-12);
  EXPECT_EQ(m.points.size(), 12u);
  EXPECT_EQ(m.triangles.size(), 22u);
}

TEST(WriteSurface, VtpReadByVtk) {
  ScratchDir dir;
  const SurfaceMesh m = two_boxes({-12.5, 3.25, 100.125});
  const std::string path = dir.file("surface.vtp");
  ASSERT_TRUE(write_surface_vtp(path, m, testing::test_table()).ok());
  const auto j = run_checker("check_surface.py", "vtp", path);
  ASSERT_TRUE(j["ok"].get<bool>()) << j.dump();
  expect_points(j["points"], m);
  expect_triangles(j["triangles"], m);
  expect_labels(j["labels"], m);
  expect_node_classes(j["node_class"], m);
  EXPECT_EQ(j["cell_types"], nlohmann::json::array({5}));  // VTK_TRIANGLE only
  EXPECT_EQ(j["num_polys"].get<int>(), 22);
  EXPECT_EQ(j["labels_type"], "int");
  EXPECT_EQ(j["labels_components"].get<int>(), 2);
  EXPECT_EQ(j["node_class_type"], "unsigned char");
  EXPECT_EQ(j["label_names"]["0"], "background");
  EXPECT_EQ(j["label_names"]["1"], "liver");
  EXPECT_EQ(j["label_names"]["2"], "right kidney");
}

TEST(WriteSurface, VtpWithoutNodeClassesOmitsTheArray) {
  ScratchDir dir;
  SurfaceMesh m = two_boxes();
  m.node_classes.clear();
  const std::string path = dir.file("surface.vtp");
  ASSERT_TRUE(write_surface_vtp(path, m, {}).ok());
  const auto j = run_checker("check_surface.py", "vtp", path);
  ASSERT_TRUE(j["ok"].get<bool>()) << j.dump();
  EXPECT_FALSE(j.contains("node_class"));
  expect_labels(j["labels"], m);
  EXPECT_EQ(j["label_names"]["2"], "label_2");
}

TEST(WriteSurface, LegacyVtkReadByVtkAndByHand) {
  ScratchDir dir;
  const SurfaceMesh m = two_boxes({0.1, 0.2, 0.3});
  const std::string path = dir.file("surface.vtk");
  ASSERT_TRUE(write_surface_vtk(path, m, testing::test_table()).ok());
  const auto v = run_checker("check_surface.py", "vtk", path);
  ASSERT_TRUE(v["ok"].get<bool>()) << v.dump();
  expect_points(v["points"], m);
  expect_triangles(v["triangles"], m);
  expect_labels(v["labels"], m);
  expect_node_classes(v["node_class"], m);
  EXPECT_EQ(v["cell_types"], nlohmann::json::array({5}));
  // meshio 5.0 reads no legacy POLYDATA, so the second reader is a plain struct parse.
  const auto mi = run_checker("check_surface.py", "vtk-plain", path);
  ASSERT_TRUE(mi["ok"].get<bool>()) << mi.dump();
  expect_points(mi["points"], m);
  expect_triangles(mi["triangles"], m);
  expect_labels(mi["labels"], m);
  expect_node_classes(mi["node_class"], m);
}

TEST(WriteSurface, ObjHasOneGroupPerLabelPair) {
  ScratchDir dir;
  const SurfaceMesh m = two_boxes();
  const std::string path = dir.file("surface.obj");
  ASSERT_TRUE(write_surface_obj(path, m, testing::test_table()).ok());
  const auto j = run_checker("check_surface.py", "obj", path);
  ASSERT_TRUE(j["ok"].get<bool>()) << j.dump();
  expect_points(j["points"], m);
  EXPECT_EQ(j["group_order"], nlohmann::json::array({"liver__background", "liver__right_kidney",
                                                     "right_kidney__background"}));
  // Each group holds exactly the triangles of its pair, in mesh order, same orientation.
  const std::map<std::string, LabelPair> pair_of = {{"liver__background", {1, 0}},
                                                    {"liver__right_kidney", {1, 2}},
                                                    {"right_kidney__background", {2, 0}}};
  for (const auto& [name, pair] : pair_of) {
    std::vector<std::vector<int>> expected;
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      if (m.labels[t] == pair) expected.push_back({m.triangles[t][0], m.triangles[t][1], m.triangles[t][2]});
    }
    EXPECT_EQ(j["groups"][name].get<std::vector<std::vector<int>>>(), expected) << name;
  }
  int meshio_total = 0;
  for (const auto& n : j["meshio_block_sizes"]) meshio_total += n.get<int>();
  EXPECT_EQ(meshio_total, 22);
  EXPECT_EQ(j["vtk_points"].get<int>(), 12);
  EXPECT_EQ(j["vtk_polys"].get<int>(), 22);
}

TEST(WriteSurface, PlyReadByVtkWithFaceLabels) {
  ScratchDir dir;
  const SurfaceMesh m = two_boxes({5, 6, 7});
  const std::string path = dir.file("surface.ply");
  ASSERT_TRUE(write_surface_ply(path, m, {}).ok());
  const auto j = run_checker("check_surface.py", "ply", path);
  ASSERT_TRUE(j["ok"].get<bool>()) << j.dump();
  expect_points(j["raw_points"], m);
  expect_points(j["points"], m, 1e-5);  // vtkPLYReader converts to float
  expect_triangles(j["triangles"], m);
  expect_labels(j["labels"], m);
  expect_node_classes(j["node_class"], m);
  EXPECT_EQ(j["trailing_bytes"].get<int>(), 0);
}

TEST(WriteSurface, LabelStlsAreClosedOutwardAndHaveTheLabelVolume) {
  ScratchDir dir;
  const SurfaceMesh m = two_boxes({-3, 4, -5});
  OutputSet out(dir.file("run"));
  ASSERT_TRUE(out.prepare().ok());
  auto names = write_label_stls(out, m, testing::test_table());
  ASSERT_TRUE(names.ok()) << names.status().message();
  EXPECT_EQ(*names, (std::vector<std::string>{"labels/liver.stl", "labels/right_kidney.stl"}));
  EXPECT_FALSE(std::filesystem::exists(dir.file("run/labels/liver.stl")));  // staged only
  ASSERT_TRUE(out.commit().ok());
  const std::map<std::string, double> volume = {{"labels/liver.stl", 1.0},
                                                {"labels/right_kidney.stl", 2.0}};
  for (const auto& [name, vol] : volume) {
    const auto j = run_checker("check_surface.py", "stl", dir.file("run/" + name));
    ASSERT_TRUE(j["ok"].get<bool>()) << j.dump();
    EXPECT_EQ(j["triangles"].get<int>(), 12) << name;
    EXPECT_EQ(j["header_count"].get<int>(), 12) << name;
    EXPECT_FALSE(j["header_starts_with_solid"].get<bool>());
    EXPECT_EQ(j["points"].get<int>(), 8) << name;  // vtkSTLReader merges coincident points
    EXPECT_EQ(j["boundary_edges"].get<int>(), 0) << name;
    EXPECT_NEAR(j["volume"].get<double>(), vol, 1e-5) << name;
    EXPECT_NEAR(j["signed_volume"].get<double>(), vol, 1e-5) << name;  // outward
  }
}

TEST(WriteSurface, UnnamedAndCollidingLabelNamesAreMadeUnique) {
  ScratchDir dir;
  SurfaceMesh m = two_boxes();
  LabelTable table;
  table[1].name = "a b";
  table[2].name = "a/b";  // sanitises to the same "a_b"
  OutputSet out(dir.file("run"));
  ASSERT_TRUE(out.prepare().ok());
  auto names = write_label_stls(out, m, table);
  ASSERT_TRUE(names.ok());
  EXPECT_EQ(*names, (std::vector<std::string>{"labels/a_b.stl", "labels/a_b_2.stl"}));
  ASSERT_TRUE(out.commit().ok());
  EXPECT_TRUE(std::filesystem::exists(dir.file("run/labels/a_b_2.stl")));
  OutputSet out2(dir.file("run2"));
  ASSERT_TRUE(out2.prepare().ok());
  auto unnamed = write_label_stls(out2, m, {});
  ASSERT_TRUE(unnamed.ok());
  EXPECT_EQ(*unnamed, (std::vector<std::string>{"labels/label_1.stl", "labels/label_2.stl"}));
}

TEST(WriteSurface, LargeSurfaceCrossesBufferBoundaries) {
  // 80k triangles (several MiB per file): every byte must survive the buffer flushes.
  ScratchDir dir;
  SurfaceMesh m;
  const int n = 201;  // grid of n x n points in z = 0, labels vary per row
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) m.points.push_back({i * 0.1, j * 0.3 + 1e-7 * i, 0.0});
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = i + n * j, b = a + 1, c = a + n, d = c + 1;
      m.triangles.push_back({a, b, d});
      m.triangles.push_back({a, d, c});
      m.labels.push_back({1 + j % 5, 0});
      m.labels.push_back({1 + j % 5, 6 + i % 3});
    }
  m.node_classes.assign(m.points.size(), NodeClass::kInterface);
  for (std::size_t v = 0; v < m.points.size(); v += 7) m.node_classes[v] = NodeClass::kFrozen;
  for (const std::string kind : {"vtp", "vtk", "ply"}) {
    const std::string path = dir.file("big." + kind);
    Status s = kind == "vtp" ? write_surface_vtp(path, m, {})
               : kind == "vtk" ? write_surface_vtk(path, m, {})
                               : write_surface_ply(path, m, {});
    ASSERT_TRUE(s.ok()) << s.message();
    const auto j = run_checker("check_surface.py", kind, path);
    ASSERT_TRUE(j["ok"].get<bool>()) << kind << ": " << j.dump().substr(0, 500);
    expect_points(j["points"], m, kind == "ply" ? 1e-5 : 0.0);  // vtkPLYReader: float
    if (kind == "ply") expect_points(j["raw_points"], m);
    expect_triangles(j["triangles"], m);
    expect_labels(j["labels"], m);
    expect_node_classes(j["node_class"], m);
  }
}

TEST(WriteSurface, EmptySurfaceGivesValidEmptyFiles) {
  ScratchDir dir;
  const SurfaceMesh empty;
  for (const std::string kind : {"vtp", "vtk", "ply"}) {
    const std::string path = dir.file("empty." + kind);
    Status s = kind == "vtp" ? write_surface_vtp(path, empty, {})
               : kind == "vtk" ? write_surface_vtk(path, empty, {})
                               : write_surface_ply(path, empty, {});
    ASSERT_TRUE(s.ok()) << s.message();
    const auto j = run_checker("check_surface.py", kind, path);
    ASSERT_TRUE(j["ok"].get<bool>()) << kind << ": " << j.dump();
    EXPECT_TRUE(j["triangles"].empty()) << kind;
  }
  OutputSet out(dir.file("run"));
  ASSERT_TRUE(out.prepare().ok());
  auto names = write_label_stls(out, empty, {});
  ASSERT_TRUE(names.ok());
  EXPECT_TRUE(names->empty());
}

TEST(WriteSurface, ErrorsNameThePath) {
  ScratchDir dir;
  const SurfaceMesh m = two_boxes();
  { std::ofstream(dir.file("file.txt")) << "x"; }
  const std::string bad = dir.file("file.txt/sub/surface.vtp");
  for (auto* writer : {&write_surface_vtp, &write_surface_vtk, &write_surface_obj, &write_surface_ply}) {
    const Status s = (*writer)(bad, m, {});
    EXPECT_EQ(s.code(), StatusCode::kIoError);
    EXPECT_EQ(s.message().rfind(bad + ": ", 0), 0u) << s.message();
  }
  SurfaceMesh broken = m;
  broken.labels.pop_back();
  EXPECT_EQ(write_surface_vtp(dir.file("x.vtp"), broken, {}).code(), StatusCode::kInvalidInput);
  broken = m;
  broken.triangles[3][1] = 12;
  EXPECT_EQ(write_surface_ply(dir.file("x.ply"), broken, {}).code(), StatusCode::kInvalidInput);
}

#if defined(__linux__)
TEST(WriteSurface, FullDiskIsReportedAtClose) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const Status s = write_surface_vtp("/dev/full", two_boxes(), {});
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_NE(s.message().find("/dev/full: write failed"), std::string::npos) << s.message();
}
#endif

}  // namespace
}  // namespace labelmesh::io
