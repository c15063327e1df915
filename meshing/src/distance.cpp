// Approximate two-sided Hausdorff distance between triangle surfaces. Each direction samples the
// source surface (vertices, and optionally triangle centroids and edge mid-points) and measures
// the distance of every sample to the target surface with a CGAL AABB tree (exact closest points
// on triangles, inexact constructions). Degenerate target triangles are left out of the tree.
#include "labelmesh/meshing/distance.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace labelmesh::meshing {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Tri = K::Triangle_3;
using Primitive = CGAL::AABB_triangle_primitive<K, std::vector<Tri>::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

Point to_point(const Vec3& p) { return Point(p[0], p[1], p[2]); }

double one_sided(const SurfaceMesh& from, const SurfaceMesh& to, const HausdorffOptions& options) {
  std::vector<Tri> triangles;
  triangles.reserve(to.triangles.size());
  for (const auto& t : to.triangles) {
    Tri tri(to_point(to.points[t[0]]), to_point(to.points[t[1]]), to_point(to.points[t[2]]));
    if (!tri.is_degenerate()) triangles.push_back(tri);
  }
  if (triangles.empty()) {
    return from.triangles.empty() ? 0.0 : std::numeric_limits<double>::infinity();
  }
  Tree tree(triangles.begin(), triangles.end());
  tree.accelerate_distance_queries();
  double worst = 0;
  auto measure = [&](const Vec3& p) { worst = std::max(worst, tree.squared_distance(to_point(p))); };
  // Only points used by triangles are samples of the surface.
  std::vector<char> used(from.points.size(), 0);
  for (const auto& t : from.triangles) {
    for (int c = 0; c < 3; ++c) used[t[c]] = 1;
  }
  for (std::size_t v = 0; v < from.points.size(); ++v) {
    if (used[v]) measure(from.points[v]);
  }
  if (options.sample_triangles) {
    for (const auto& t : from.triangles) {
      const Vec3& a = from.points[t[0]];
      const Vec3& b = from.points[t[1]];
      const Vec3& c = from.points[t[2]];
      measure({(a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3, (a[2] + b[2] + c[2]) / 3});
      for (int e = 0; e < 3; ++e) {
        const Vec3& p = from.points[t[e]];
        const Vec3& q = from.points[t[(e + 1) % 3]];
        measure({(p[0] + q[0]) / 2, (p[1] + q[1]) / 2, (p[2] + q[2]) / 2});
      }
    }
  }
  return std::sqrt(worst);
}

}  // namespace

HausdorffResult hausdorff_distance(const SurfaceMesh& a, const SurfaceMesh& b,
                                   const HausdorffOptions& options) {
  HausdorffResult r;
  r.a_to_b = one_sided(a, b, options);
  r.b_to_a = one_sided(b, a, options);
  r.symmetric = std::max(r.a_to_b, r.b_to_a);
  return r;
}

}  // namespace labelmesh::meshing
