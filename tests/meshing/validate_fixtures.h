// Small surfaces built in code for the validate and repair tests.
#pragma once

#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "labelmesh/core/types.h"

namespace labelmesh::meshing::testing {

// A surface from points and triangles; every triangle gets the label pair {label, 0}.
inline SurfaceMesh make_mesh(std::vector<Vec3> points, std::vector<Triangle> triangles,
                             Label label = 1) {
  SurfaceMesh mesh;
  mesh.points = std::move(points);
  mesh.triangles = std::move(triangles);
  mesh.labels.assign(mesh.triangles.size(), LabelPair{label, 0});
  return mesh;
}

// The closed, outward-oriented surface of the axis-aligned box [lo, hi] (12 triangles).
inline SurfaceMesh make_box(const Vec3& lo, const Vec3& hi, Label label = 1) {
  std::vector<Vec3> p;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i)
        p.push_back({i ? hi[0] : lo[0], j ? hi[1] : lo[1], k ? hi[2] : lo[2]});
  // Vertex v = i + 2j + 4k. Quads (counter-clockwise seen from outside), split into two.
  const std::array<std::array<int, 4>, 6> quads{{
      {0, 2, 3, 1},  // z = lo
      {4, 5, 7, 6},  // z = hi
      {0, 1, 5, 4},  // y = lo
      {2, 6, 7, 3},  // y = hi
      {0, 4, 6, 2},  // x = lo
      {1, 3, 7, 5},  // x = hi
  }};
  std::vector<Triangle> t;
  for (const auto& q : quads) {
    t.push_back({q[0], q[1], q[2]});
    t.push_back({q[0], q[2], q[3]});
  }
  return make_mesh(std::move(p), std::move(t), label);
}

// A geodesic sphere: the icosahedron subdivided `levels` times (20 * 4^levels triangles).
inline SurfaceMesh make_sphere(const Vec3& centre, double radius, int levels, Label label = 1) {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> p{{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                      {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  std::vector<Triangle> t{{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                          {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                          {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                          {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  const auto normalise = [](Vec3 v) {
    const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    return Vec3{v[0] / n, v[1] / n, v[2] / n};
  };
  for (auto& v : p) v = normalise(v);
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    const auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      p.push_back(
          normalise({(p[a][0] + p[b][0]) / 2, (p[a][1] + p[b][1]) / 2, (p[a][2] + p[b][2]) / 2}));
      const int id = static_cast<int>(p.size()) - 1;
      mid.emplace(key, id);
      return id;
    };
    std::vector<Triangle> next;
    next.reserve(t.size() * 4);
    for (const auto& tri : t) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]),
                c = midpoint(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    t = std::move(next);
  }
  for (auto& v : p) {
    for (int d = 0; d < 3; ++d) v[d] = centre[d] + radius * v[d];
  }
  return make_mesh(std::move(p), std::move(t), label);
}

// Appends `b` to `a` (ids of b shifted).
inline void append(SurfaceMesh& a, const SurfaceMesh& b) {
  const auto shift = static_cast<std::int32_t>(a.points.size());
  a.points.insert(a.points.end(), b.points.begin(), b.points.end());
  for (auto t : b.triangles) a.triangles.push_back({t[0] + shift, t[1] + shift, t[2] + shift});
  a.labels.insert(a.labels.end(), b.labels.begin(), b.labels.end());
  a.node_classes.insert(a.node_classes.end(), b.node_classes.begin(), b.node_classes.end());
}

}  // namespace labelmesh::meshing::testing
