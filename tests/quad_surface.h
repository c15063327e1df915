// QuadSurface: hand-made labelled surfaces for tests (boxes and quads, equal points merged).
#pragma once

#include <map>

#include "labelmesh/core/types.h"

namespace labelmesh::testing {


// Builds a surface from quads, merging equal points.
class QuadSurface {
 public:
  // Quad p0..p3 counter-clockwise seen from the front; `behind` and `front` are its labels.
  void add_quad(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3, Label behind,
                Label front) {
    const std::int32_t a = id(p0), b = id(p1), c = id(p2), d = id(p3);
    mesh_.triangles.push_back({a, b, c});
    mesh_.triangles.push_back({a, c, d});
    mesh_.labels.push_back({behind, front});
    mesh_.labels.push_back({behind, front});
  }
  // The six faces of box [lo, hi], normals outward (or inward when `inward`); `skip_axis_face`
  // leaves out one face (axis * 2 + (0 for the low face, 1 for the high face)), -1 for none.
  void add_box(const Vec3& lo, const Vec3& hi, Label behind, Label front, bool inward = false,
               int skip_face = -1) {
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int side = 0; side < 2; ++side) {
        if (axis * 2 + side == skip_face) continue;
        auto corner = [&](double su, double sv) {
          Vec3 p;
          p[axis] = side ? hi[axis] : lo[axis];
          p[u] = su ? hi[u] : lo[u];
          p[v] = sv ? hi[v] : lo[v];
          return p;
        };
        // (u, v) counter-clockwise seen from +axis; reversed for the low face.
        Vec3 q[4] = {corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)};
        const bool outward_is_plus = side == 1;
        if (outward_is_plus == inward) std::swap(q[1], q[3]);
        add_quad(q[0], q[1], q[2], q[3], behind, front);
      }
    }
  }
  const SurfaceMesh& mesh() const { return mesh_; }

 private:
  std::int32_t id(const Vec3& p) {
    auto it = ids_.find(p);
    if (it != ids_.end()) return it->second;
    const auto i = static_cast<std::int32_t>(mesh_.points.size());
    mesh_.points.push_back(p);
    ids_.emplace(p, i);
    return i;
  }
  SurfaceMesh mesh_;
  std::map<Vec3, std::int32_t> ids_;
};

}  // namespace labelmesh::testing
