// The interface surface of a tet mesh (faces between tets of different labels, and boundary
// faces) and the connected tet regions per label, from the matched faces (core/tet_faces.h).
// Tets of one label sharing a face are joined in a union-find.
#include <algorithm>
#include <array>
#include <limits>
#include <map>
#include <numeric>
#include <vector>

#include "labelmesh/core/tet_faces.h"
#include "labelmesh/meshing/agreement.h"

namespace labelmesh::meshing {

namespace {

using core::TetFace;

std::int32_t find(std::vector<std::int32_t>& parent, std::int32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

double orient(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double w[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
  return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) + u[2] * (v[0] * w[1] - v[1] * w[0]);
}

}  // namespace

SurfaceMesh tet_interface_surface(const TetMesh& tets, std::vector<std::pair<Label, std::int64_t>>* components,
                                  std::int64_t faces_per_pass) {
  const auto nt = static_cast<std::int32_t>(tets.tets.size());
  std::vector<std::int32_t> parent(static_cast<std::size_t>(nt));
  std::iota(parent.begin(), parent.end(), 0);
  SurfaceMesh out;
  out.points = tets.points;
  auto emit = [&](const TetFace& r, Label other) {
    const Tet& tet = tets.tets[r.tet];
    Triangle tri = core::outward_tet_face(tet, r.face);
    // Other tools may write negatively oriented tets.
    if (orient(tets.points[tet[0]], tets.points[tet[1]], tets.points[tet[2]], tets.points[tet[3]]) < 0) {
      std::swap(tri[1], tri[2]);
    }
    const Label mine = tets.labels[r.tet];
    // Convention: background is [1]; between materials the smaller is [0] (outward for [0]).
    if (other != 0 && other < mine) {
      std::swap(tri[1], tri[2]);
      out.labels.push_back({other, mine});
    } else {
      out.labels.push_back({mine, other});
    }
    out.triangles.push_back(tri);
  };
  core::for_each_tet_face(
      tets.tets, tets.points.size(), &tets.labels,
      [&](const TetFace* first, const TetFace* last) {
        const auto n = last - first;
        if (n == 1) {
          emit(*first, 0);
          return;
        }
        // Two tets share the face (more is a non-conforming mesh: pair them in order).
        for (const TetFace* a = first; a + 1 < last; a += 2) {
          const TetFace &x = a[0], &y = a[1];
          const Label lx = tets.labels[x.tet], ly = tets.labels[y.tet];
          if (lx == ly) {
            const auto rx = find(parent, x.tet), ry = find(parent, y.tet);
            if (rx != ry) parent[std::max(rx, ry)] = std::min(rx, ry);
          } else {
            emit(lx < ly ? x : y, lx < ly ? ly : lx);
          }
        }
        if (n % 2 == 1) emit(last[-1], 0);
      },
      faces_per_pass);
  if (components) {
    std::map<Label, std::int64_t> count;
    for (std::int32_t t = 0; t < nt; ++t) {
      if (tets.labels[t] != 0 && find(parent, t) == t) ++count[tets.labels[t]];
    }
    components->assign(count.begin(), count.end());
  }
  return out;
}

}  // namespace labelmesh::meshing
