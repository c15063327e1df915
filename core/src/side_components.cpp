// Side components (see the header): union-find over the 2 n triangle sides. Around each edge the
// incident triangles are sorted by angle about the edge; consecutive triangles bound one wedge,
// and the sides facing it are united. Which side faces the wedge of increasing angle is
// combinatorial: the front side when the triangle runs along the edge from its lower to its
// higher vertex id, else the back side (as in core/region_seeds.cpp, pass 1).
#include "labelmesh/core/side_components.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <numeric>
#include <utility>

#include "labelmesh/core/mesh_measures.h"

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

// Sides are numbered 2 t and 2 t + 1 for triangle ids t < 2^31, so they fit 32 unsigned bits.
using Side = std::uint32_t;

// Union-find with path halving; a set's root is always its smallest side (unite() hangs the
// larger root under the smaller), so parent[x] <= x throughout.
Side find(std::vector<Side>& parent, Side x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

}  // namespace

SideComponents side_components(const SurfaceMesh& mesh) { return side_components(mesh, vertex_triangles(mesh)); }

SideComponents side_components(const SurfaceMesh& mesh, const Csr& tris) {
  const std::int64_t nt = static_cast<std::int64_t>(mesh.triangles.size());
  const std::int64_t np = static_cast<std::int64_t>(mesh.points.size());
  if (nt > std::numeric_limits<std::int32_t>::max())
    throw std::length_error("side_components: over 2^31 triangles (triangle ids are 32-bit)");
  std::vector<Side> parent(static_cast<std::size_t>(2 * nt));
  std::iota(parent.begin(), parent.end(), Side{0});
  auto unite = [&](Side x, Side y) {
    x = find(parent, x);
    y = find(parent, y);
    if (x == y) return;
    if (x > y) std::swap(x, y);
    parent[y] = x;
  };
  // The uses of the edges whose lower vertex is a, in (b, tri) order, gathered from a's triangles
  // (vertex_triangles rows are ascending; a triangle that holds a twice is listed twice).
  std::vector<EdgeUse> uses;
  std::vector<std::pair<double, std::size_t>> fan;
  for (std::int64_t a = 0; a < np; ++a) {
    uses.clear();
    std::int32_t last = -1;
    for (std::int64_t k = tris.offsets[a]; k < tris.offsets[a + 1]; ++k) {
      const std::int32_t t = tris.ids[k];
      if (t == last) continue;
      last = t;
      const auto& v = mesh.triangles[t];
      for (int c = 0; c < 3; ++c) {
        const std::int32_t p = v[c], q = v[(c + 1) % 3], r = v[(c + 2) % 3];
        if (p == q || std::min(p, q) != a) continue;
        uses.push_back({std::min(p, q), std::max(p, q), t, r, p < q});
      }
    }
    std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
      return x.b < y.b || (x.b == y.b && x.tri < y.tri);
    });
    for (std::size_t begin = 0; begin < uses.size();) {
      std::size_t end = begin;
      while (end < uses.size() && uses[end].b == uses[begin].b) ++end;
      if (end - begin == 2) {
        // A manifold edge: its two triangles bound both wedges (no sort needed).
        const EdgeUse& x = uses[begin];
        const EdgeUse& y = uses[begin + 1];
        unite(2 * static_cast<Side>(x.tri) + (x.forward ? 1 : 0), 2 * static_cast<Side>(y.tri) + (y.forward ? 0 : 1));
        unite(2 * static_cast<Side>(y.tri) + (y.forward ? 1 : 0), 2 * static_cast<Side>(x.tri) + (x.forward ? 0 : 1));
        begin = end;
        continue;
      }
      const Vec3& pa = mesh.points[uses[begin].a];
      const Vec3 d = sub(mesh.points[uses[begin].b], pa);
      int axis = 0;
      for (int ax = 1; ax < 3; ++ax)
        if (std::abs(d[ax]) < std::abs(d[axis])) axis = ax;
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
        unite(2 * static_cast<Side>(x.tri) + (x.forward ? 1 : 0), 2 * static_cast<Side>(y.tri) + (y.forward ? 0 : 1));
      }
      begin = end;
    }
  }
  SideComponents out;
  out.piece_of_side.assign(static_cast<std::size_t>(2 * nt), -1);
  // Pieces are numbered by their first side, which is their set's root (the smallest side). In
  // ascending order every parent is resolved before its children, so one pass gives each side its
  // root; a root whose sides disagree on the label is split by label.
  // Sets holding sides of several labels (an open or inconsistent surface, e.g. a block cut out of
  // a surface) get one piece per label: the first label's piece is the root's own, the others are
  // in this map (a scan of the earlier sides instead made this quadratic: 80 s in the
  // simplifier's blocks of itk_KmeansT1PrelimSeg).
  std::map<std::pair<Side, Label>, std::int32_t> other_labels;
  for (Side s = 0; s < static_cast<Side>(2 * nt); ++s) {
    const Side r = parent[s] = parent[parent[s]];
    const Label l = mesh.labels[s / 2][s % 2];
    std::int32_t p;
    if (r == s) {
      p = out.count();
      out.piece_label.push_back(l);
    } else {
      p = out.piece_of_side[r];
      if (out.piece_label[p] != l) {
        if (out.mixed_side < 0) {
          out.mixed_side = s;
          out.mixed_with = out.piece_label[p];
        }
        const auto [it, inserted] = other_labels.try_emplace({r, l}, out.count());
        if (inserted) out.piece_label.push_back(l);
        p = it->second;
      }
    }
    out.piece_of_side[s] = p;
  }
  return out;
}

}  // namespace labelmesh::core
