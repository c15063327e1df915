// Side components (see the header): union-find over the 2 n triangle sides. Around each edge the
// incident triangles are sorted by angle about the edge; consecutive triangles bound one wedge,
// and the sides facing it are united. Which side faces the wedge of increasing angle is
// combinatorial: the front side when the triangle runs along the edge from its lower to its
// higher vertex id, else the back side (as in core/region_seeds.cpp, pass 1).
#include "labelmesh/core/side_components.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <utility>

namespace labelmesh::core {

namespace {

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

struct EdgeUse {
  std::int32_t a, b;   // edge vertices, a < b
  std::int32_t tri;    // triangle
  std::int32_t other;  // its third vertex
  bool forward;        // the triangle runs a -> b
};

std::int64_t find(std::vector<std::int64_t>& parent, std::int64_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

}  // namespace

SideComponents side_components(const SurfaceMesh& mesh) {
  const std::int64_t nt = static_cast<std::int64_t>(mesh.triangles.size());
  // The edge uses in (a, b, tri) order: bucketed by their lower vertex a (a counting sort, as
  // the uses of one vertex are few), then each bucket sorted. A global sort of the 3 n uses was
  // most of this function's time.
  const std::size_t np = mesh.points.size();
  std::vector<std::int64_t> start(np + 1, 0);
  for (std::int64_t t = 0; t < nt; ++t) {
    const auto& v = mesh.triangles[t];
    for (int k = 0; k < 3; ++k)
      if (v[k] != v[(k + 1) % 3]) ++start[std::min(v[k], v[(k + 1) % 3]) + 1];
  }
  for (std::size_t i = 0; i < np; ++i) start[i + 1] += start[i];
  std::vector<EdgeUse> uses(static_cast<std::size_t>(start[np]));
  {
    std::vector<std::int64_t> fill(start.begin(), start.end() - 1);
    for (std::int64_t t = 0; t < nt; ++t) {
      const auto& v = mesh.triangles[t];
      for (int k = 0; k < 3; ++k) {
        const std::int32_t p = v[k], q = v[(k + 1) % 3], r = v[(k + 2) % 3];
        if (p == q) continue;
        uses[fill[std::min(p, q)]++] = {std::min(p, q), std::max(p, q), static_cast<std::int32_t>(t), r, p < q};
      }
    }
  }
  for (std::size_t a = 0; a < np; ++a) {
    std::sort(uses.begin() + start[a], uses.begin() + start[a + 1], [](const EdgeUse& x, const EdgeUse& y) {
      return x.b < y.b || (x.b == y.b && x.tri < y.tri);
    });
  }
  std::vector<std::int64_t> parent(static_cast<std::size_t>(2 * nt));
  std::iota(parent.begin(), parent.end(), std::int64_t{0});
  auto unite = [&](std::int64_t x, std::int64_t y) {
    x = find(parent, x);
    y = find(parent, y);
    if (x == y) return;
    if (x > y) std::swap(x, y);
    parent[y] = x;
  };
  std::vector<std::pair<double, std::size_t>> fan;
  for (std::size_t begin = 0; begin < uses.size();) {
    std::size_t end = begin;
    while (end < uses.size() && uses[end].a == uses[begin].a && uses[end].b == uses[begin].b) ++end;
    if (end - begin == 2) {
      // A manifold edge: its two triangles bound both wedges (no sort needed).
      const EdgeUse& x = uses[begin];
      const EdgeUse& y = uses[begin + 1];
      unite(2 * std::int64_t{x.tri} + (x.forward ? 1 : 0), 2 * std::int64_t{y.tri} + (y.forward ? 0 : 1));
      unite(2 * std::int64_t{y.tri} + (y.forward ? 1 : 0), 2 * std::int64_t{x.tri} + (x.forward ? 0 : 1));
      begin = end;
      continue;
    }
    const Vec3& pa = mesh.points[uses[begin].a];
    const Vec3 d = sub(mesh.points[uses[begin].b], pa);
    int axis = 0;
    for (int a = 1; a < 3; ++a)
      if (std::abs(d[a]) < std::abs(d[axis])) axis = a;
    Vec3 ref{0, 0, 0};
    ref[axis] = 1;
    Vec3 e1 = cross(d, ref);
    const double l1 = std::max(std::sqrt(dot(e1, e1)), 1e-300);
    e1 = {e1[0] / l1, e1[1] / l1, e1[2] / l1};
    const double ld = std::max(std::sqrt(dot(d, d)), 1e-300);
    const Vec3 e2 = cross({d[0] / ld, d[1] / ld, d[2] / ld}, e1);
    fan.clear();
    for (std::size_t i = begin; i < end; ++i) {
      const Vec3 r = sub(mesh.points[uses[i].other], pa);
      fan.emplace_back(std::atan2(dot(r, e2), dot(r, e1)), i);
    }
    std::sort(fan.begin(), fan.end());
    const std::size_t k = fan.size();
    for (std::size_t i = 0; i < k; ++i) {
      const EdgeUse& x = uses[fan[i].second];
      const EdgeUse& y = uses[fan[(i + 1) % k].second];
      unite(2 * std::int64_t{x.tri} + (x.forward ? 1 : 0), 2 * std::int64_t{y.tri} + (y.forward ? 0 : 1));
    }
    begin = end;
  }
  SideComponents out;
  out.piece_of_side.assign(static_cast<std::size_t>(2 * nt), -1);
  // Number pieces by first side; a root whose sides disagree on the label is split by label.
  std::vector<std::int32_t> piece_of_root(static_cast<std::size_t>(2 * nt), -1);
  // Sets holding sides of several labels (an open or inconsistent surface, e.g. a block cut out of
  // a surface) get one piece per label: the first label's piece in piece_of_root, the others here
  // (a scan of the earlier sides instead made this quadratic: 80 s in the simplifier's blocks of
  // itk_KmeansT1PrelimSeg).
  std::map<std::pair<std::int64_t, Label>, std::int32_t> other_labels;
  for (std::int64_t s = 0; s < 2 * nt; ++s) {
    const std::int64_t r = find(parent, s);
    const Label l = mesh.labels[s / 2][s % 2];
    std::int32_t p = piece_of_root[r];
    if (p < 0) {
      p = piece_of_root[r] = out.count();
      out.piece_label.push_back(l);
    } else if (out.piece_label[p] != l) {
      const auto [it, inserted] = other_labels.try_emplace({r, l}, out.count());
      if (inserted) out.piece_label.push_back(l);
      p = it->second;
    }
    out.piece_of_side[s] = p;
  }
  return out;
}

}  // namespace labelmesh::core
