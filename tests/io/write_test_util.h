// Fixtures and helpers for the writer tests: meshes built in code with known volumes and
// interfaces, a scratch folder per test, and the independent python checkers (run with the
// system python, which has vtk 9.1 and meshio 5) whose JSON output the tests compare.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "labelmesh/core/types.h"

namespace labelmesh::io::testing {

// A fresh, empty folder for one test, removed at the end.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("labelmesh_iowrite_" + std::to_string(::getpid()) + "_" + info->test_suite_name() +
             "_" + info->name());
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Runs tests/io/<script> <kind> <path> with the system python and parses its JSON output.
inline nlohmann::json run_checker(const std::string& script, const std::string& kind,
                                  const std::string& path) {
  const std::string script_path = std::string(LABELMESH_TEST_DATA_DIR) + "/../io/" + script;
  const std::string cmd = std::string("'") + LABELMESH_SYSTEM_PYTHON + "' '" + script_path + "' " +
                          kind + " '" + path + "' 2>&1";
  std::string output;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[65536];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) output.append(buf, n);
    ::pclose(p);
  }
  // The JSON is the last line; readers may have printed warnings before it.
  std::string last = output;
  while (!last.empty() && last.back() == '\n') last.pop_back();
  if (auto nl = last.rfind('\n'); nl != std::string::npos) last = last.substr(nl + 1);
  nlohmann::json j = nlohmann::json::parse(last, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return {{"ok", false}, {"error", "checker output is not JSON: " + output}};
  return j;
}

// Signed volume of a tet.
inline double tet_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double w[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
  return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
          u[2] * (v[0] * w[1] - v[1] * w[0])) /
         6.0;
}

// Two boxes sharing a face: [0,1]x[0,1]x[0,1] (label 1, volume 1) and [1,3]x[0,1]x[0,1]
// (label 2, volume 2), shifted by `origin`. 12 points, 22 triangles: 10 for (1, 0), 2 for (1, 2),
// 10 for (2, 0); node class 3 (domain junction) on the shared plane x = 1, 0 elsewhere.
inline SurfaceMesh two_boxes(const Vec3& origin = {0, 0, 0}) {
  SurfaceMesh m;
  std::map<Vec3, std::int32_t> ids;
  auto pt = [&](Vec3 p) {
    auto it = ids.find(p);
    if (it != ids.end()) return it->second;
    const auto id = static_cast<std::int32_t>(m.points.size());
    ids[p] = id;
    m.points.push_back(p);
    m.node_classes.push_back(p[0] == 1.0 ? NodeClass::kDomainJunction : NodeClass::kDomain);
    return id;
  };
  // Face of box [lo, hi] on axis a, outward direction s (+1/-1): CCW seen from outside.
  auto face = [&](Vec3 lo, Vec3 hi, int a, int s, LabelPair pair) {
    const int u = (a + 1) % 3, v = (a + 2) % 3;
    std::array<Vec3, 4> c;
    const double uv[4][2] = {{lo[u], lo[v]}, {hi[u], lo[v]}, {hi[u], hi[v]}, {lo[u], hi[v]}};
    for (int i = 0; i < 4; ++i) {
      c[i][a] = s > 0 ? hi[a] : lo[a];
      c[i][u] = uv[i][0];
      c[i][v] = uv[i][1];
    }
    if (s < 0) std::swap(c[1], c[3]);
    const std::int32_t q[4] = {pt(c[0]), pt(c[1]), pt(c[2]), pt(c[3])};
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
    m.labels.push_back(pair);
    m.labels.push_back(pair);
  };
  const Vec3 a_lo{0, 0, 0}, a_hi{1, 1, 1}, b_lo{1, 0, 0}, b_hi{3, 1, 1};
  for (int axis = 0; axis < 3; ++axis) {
    for (int s : {-1, 1}) {
      face(a_lo, a_hi, axis, s, axis == 0 && s > 0 ? LabelPair{1, 2} : LabelPair{1, 0});
      if (!(axis == 0 && s < 0)) face(b_lo, b_hi, axis, s, {2, 0});
    }
  }
  for (Vec3& p : m.points) {
    for (int i = 0; i < 3; ++i) p[i] += origin[i];
  }
  return m;
}

inline LabelTable test_table() {
  LabelTable t;
  t[1].name = "liver";
  t[2].name = "right kidney";
  return t;
}

// A structured grid of nx x ny x nz cubes of size h at `origin`, each cube cut into 6 positive
// tets (Kuhn subdivision, conforming between cubes). Cube (i, j, k) has label cube_label(i, j, k).
struct TetGrid {
  int nx = 4, ny = 3, nz = 2;
  double h = 0.5;
  Vec3 origin{10.0, -5.0, 2.0};
  Label cube_label(int i, int j, int k) const {
    if (i == nx - 1 && j == ny - 1 && k == nz - 1) return 7;
    return i < nx / 2 ? 1 : 2;
  }
  Label label_or_zero(int i, int j, int k) const {
    if (i < 0 || j < 0 || k < 0 || i >= nx || j >= ny || k >= nz) return 0;
    return cube_label(i, j, k);
  }
  std::int32_t node(int i, int j, int k) const { return i + (nx + 1) * (j + (ny + 1) * k); }

  TetMesh mesh() const {
    TetMesh t;
    for (int k = 0; k <= nz; ++k)
      for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i)
          t.points.push_back({origin[0] + h * i, origin[1] + h * j, origin[2] + h * k});
    const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
          for (const auto& p : perms) {
            int c[3] = {i, j, k};
            Tet tet;
            tet[0] = node(c[0], c[1], c[2]);
            for (int s = 0; s < 3; ++s) {
              ++c[p[s]];
              tet[s + 1] = node(c[0], c[1], c[2]);
            }
            const auto& P = t.points;
            if (tet_volume(P[tet[0]], P[tet[1]], P[tet[2]], P[tet[3]]) < 0) std::swap(tet[1], tet[2]);
            t.tets.push_back(tet);
            t.labels.push_back(cube_label(i, j, k));
          }
    return t;
  }

  std::map<Label, double> volume_per_label() const {
    std::map<Label, double> v;
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) v[cube_label(i, j, k)] += h * h * h;
    return v;
  }

  // Interfaces counted on cube faces (each face = 2 triangles) and their nodes (0-based).
  struct Interface {
    std::int64_t triangles = 0;
    std::set<std::int32_t> nodes;
  };
  std::map<LabelPair, Interface> interfaces() const {
    std::map<LabelPair, Interface> out;
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
          for (int axis = 0; axis < 3; ++axis)
            for (int s : {-1, 1}) {
              int n[3] = {i, j, k};
              n[axis] += s;
              const Label a = cube_label(i, j, k), b = label_or_zero(n[0], n[1], n[2]);
              if (a == b || (b != 0 && b < a)) continue;  // count each pair once, smaller side
              Interface& f = out[{a, b}];
              f.triangles += 2;
              const int plane = s > 0 ? (axis == 0 ? i : axis == 1 ? j : k) + 1
                                      : (axis == 0 ? i : axis == 1 ? j : k);
              for (int du = 0; du <= 1; ++du)
                for (int dv = 0; dv <= 1; ++dv) {
                  int c[3] = {i, j, k};
                  c[axis] = plane;
                  c[(axis + 1) % 3] += du;
                  c[(axis + 2) % 3] += dv;
                  f.nodes.insert(node(c[0], c[1], c[2]));
                }
            }
    return out;
  }
};

}  // namespace labelmesh::io::testing
