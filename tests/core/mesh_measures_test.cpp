// Tests of core::open_edges_per_label against a direct count: random soups of triangles on few
// vertices (edges shared by many triangles, repeated corners, several labels), closed and opened
// surfaces, and ids out of range.
#include "labelmesh/core/mesh_measures.h"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <tuple>

#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/phantom.h"

namespace labelmesh::core {
namespace {

// Per label: the edges held by an odd number of that label's triangles (a triangle counts once
// per side it has on the edge, as a repeated corner makes it).
std::map<Label, std::int64_t> direct_count(const SurfaceMesh& mesh) {
  std::map<std::tuple<Label, std::int32_t, std::int32_t>, int> held;
  std::map<Label, std::int64_t> open;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (Label l : mesh.labels[t]) {
      if (l == 0) continue;
      open[l];
      for (int e = 0; e < 3; ++e) {
        const std::int32_t a = mesh.triangles[t][e], b = mesh.triangles[t][(e + 1) % 3];
        ++held[{l, std::min(a, b), std::max(a, b)}];
      }
    }
  }
  for (const auto& [key, n] : held)
    if (n % 2) ++open[std::get<0>(key)];
  return open;
}

TEST(OpenEdges, MatchADirectCountOnRandomSoups) {
  std::mt19937 rng(9);
  for (int trial = 0; trial < 20; ++trial) {
    SurfaceMesh mesh;
    const int points = 5 + trial * 3;
    mesh.points.assign(static_cast<std::size_t>(points), Vec3{0, 0, 0});
    std::uniform_int_distribution<std::int32_t> vertex(0, points - 1);
    std::uniform_int_distribution<Label> label(0, 4);
    for (int t = 0; t < 40 * (trial + 1); ++t) {
      Triangle tri{vertex(rng), vertex(rng), vertex(rng)};  // repeated corners happen
      mesh.triangles.push_back(tri);
      mesh.labels.push_back({label(rng), label(rng)});
    }
    EXPECT_EQ(open_edges_per_label(mesh), direct_count(mesh)) << "trial " << trial;
  }
}

TEST(OpenEdges, ClosedPhantomThenOpenedAndOutOfRangeIds) {
  auto surface = extract_surface(make_liver_phantom(24));
  ASSERT_TRUE(surface.ok());
  SurfaceMesh mesh = *surface;
  const auto closed = open_edges_per_label(mesh);
  EXPECT_EQ(closed.size(), 9u);
  for (const auto& [l, n] : closed) EXPECT_EQ(n, 0) << l;
  // Remove a triangle: its three edges open for both of its labels.
  const LabelPair removed = mesh.labels[100];
  mesh.triangles.erase(mesh.triangles.begin() + 100);
  mesh.labels.erase(mesh.labels.begin() + 100);
  const auto opened = open_edges_per_label(mesh);
  EXPECT_EQ(opened, direct_count(mesh));
  for (Label l : removed)
    if (l != 0) EXPECT_EQ(opened.at(l), 3);
  // An id out of range is counted as given, without reading any point.
  mesh.triangles.push_back({0, 1, static_cast<std::int32_t>(mesh.points.size()) + 5});
  mesh.labels.push_back({1, 0});
  EXPECT_EQ(open_edges_per_label(mesh), direct_count(mesh));
}

}  // namespace
}  // namespace labelmesh::core
