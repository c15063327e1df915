// Domain-junction start positions (see the header): one Newton step of the trilinear material
// indicator towards its one-half crossing.
#include "labelmesh/core/junction_placement.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <tbb/enumerable_thread_specific.h>

#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/parallel.h"

namespace labelmesh::core {

namespace {

// Crease test: rings of the raw surface (half a voxel each) and the taper of the angle.
constexpr int kCreaseRings = 8;
constexpr double kCreaseStartDeg = 20, kCreaseEndDeg = 40;
// Offsets taper linearly to zero over this many rings towards nodes that stay on the lattice.
constexpr int kAnchorRings = 6;

// Trilinear interpolant of the material indicator (label != 0; outside the image 0) at the
// continuous index q (voxel centres at integers).
double material_fraction(const LabelVolume& volume, const Vec3& q) {
  const double fx = std::floor(q[0]), fy = std::floor(q[1]), fz = std::floor(q[2]);
  const auto i = static_cast<std::int64_t>(fx), j = static_cast<std::int64_t>(fy), k = static_cast<std::int64_t>(fz);
  const double u = q[0] - fx, v = q[1] - fy, w = q[2] - fz;
  double f = 0;
  for (int c = 0; c < 8; ++c) {
    const int a = c & 1, b = (c >> 1) & 1, d = (c >> 2) & 1;
    if (volume.at(i + a, j + b, k + d) == 0) continue;
    f += (a ? u : 1 - u) * (b ? v : 1 - v) * (d ? w : 1 - w);
  }
  return f;
}

constexpr double kPi = 3.14159265358979323846;

// Scratch of one thread for crease_angle: visit stamps per point and per triangle.
struct RingScratch {
  std::vector<std::int32_t> point_mark, tri_mark;
  std::vector<std::int32_t> front, next;
};

// The materials of node v's background triangles: how many (3 when three or more), the first
// two in mats.
int background_materials(const SurfaceMesh& raw, const Csr& tris, std::int32_t v, Label mats[2]) {
  int count = 0;
  for (std::int64_t k = tris.offsets[v]; k < tris.offsets[v + 1]; ++k) {
    const LabelPair& lp = raw.labels[tris.ids[k]];
    if (lp[1] != 0) continue;
    if (count > 0 && (lp[0] == mats[0] || (count > 1 && lp[0] == mats[1]))) continue;
    if (count == 2) return 3;
    mats[count++] = lp[0];
  }
  return count;
}

// Ring distance (at most kAnchorRings) of every node from the nearest curve node that stays on
// the lattice whatever the offsets: frozen nodes, and domain-junction nodes of three or more
// materials (where curves branch). Placed nodes next to them would bend the curve into a kink
// there, and a frozen contact's wedges narrow with it (the demo at 40^3: its narrowest wedge
// 28 -> 3.5 degrees without this taper).
std::vector<std::uint8_t> anchor_rings(const SurfaceMesh& raw, const Csr& tris) {
  const auto n = static_cast<std::int64_t>(raw.points.size());
  std::vector<std::uint8_t> ring(static_cast<std::size_t>(n), kAnchorRings);
  std::vector<std::int32_t> front, next;
  for (std::int64_t v = 0; v < n; ++v) {
    const NodeClass c = raw.node_classes[v];
    Label mats[2];
    if (c == NodeClass::kFrozen ||
        (c == NodeClass::kDomainJunction && background_materials(raw, tris, static_cast<std::int32_t>(v), mats) != 2)) {
      ring[v] = 0;
      front.push_back(static_cast<std::int32_t>(v));
    }
  }
  for (int r = 1; r < kAnchorRings && !front.empty(); ++r) {
    next.clear();
    for (const std::int32_t u : front)
      for (std::int64_t k = tris.offsets[u]; k < tris.offsets[u + 1]; ++k)
        for (const std::int32_t w : raw.triangles[tris.ids[k]])
          if (ring[w] > r) {
            ring[w] = static_cast<std::uint8_t>(r);
            next.push_back(w);
          }
    front.swap(next);
  }
  return ring;
}

// The angle (degrees) between the summed area vectors of the two materials' background
// triangles within kCreaseRings rings of node v, or -1 when v's background triangles do not
// belong to exactly two materials.
double crease_angle(const SurfaceMesh& raw, const Csr& tris, std::int32_t v, RingScratch& s) {
  Label mats[2] = {0, 0};
  if (background_materials(raw, tris, v, mats) != 2) return -1;
  if (s.point_mark.size() != raw.points.size()) s.point_mark.assign(raw.points.size(), -1);
  if (s.tri_mark.size() != raw.triangles.size()) s.tri_mark.assign(raw.triangles.size(), -1);
  Vec3 area[2] = {{0, 0, 0}, {0, 0, 0}};
  s.front.assign(1, v);
  s.point_mark[v] = v;
  for (int ring = 0; ring < kCreaseRings && !s.front.empty(); ++ring) {
    s.next.clear();
    for (const std::int32_t u : s.front) {
      for (std::int64_t k = tris.offsets[u]; k < tris.offsets[u + 1]; ++k) {
        const std::int32_t t = tris.ids[k];
        if (s.tri_mark[t] == v) continue;
        s.tri_mark[t] = v;
        const Triangle& tr = raw.triangles[t];
        const LabelPair& lp = raw.labels[t];
        if (lp[1] == 0 && (lp[0] == mats[0] || lp[0] == mats[1])) {
          const Vec3 &a = raw.points[tr[0]], &b = raw.points[tr[1]], &c = raw.points[tr[2]];
          const Vec3 e1{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
          Vec3& sum = area[lp[0] == mats[0] ? 0 : 1];
          sum[0] += e1[1] * e2[2] - e1[2] * e2[1];
          sum[1] += e1[2] * e2[0] - e1[0] * e2[2];
          sum[2] += e1[0] * e2[1] - e1[1] * e2[0];
        }
        for (const std::int32_t w : tr) {
          if (s.point_mark[w] == v) continue;
          s.point_mark[w] = v;
          s.next.push_back(w);
        }
      }
    }
    s.front.swap(s.next);
  }
  const double aa = area[0][0] * area[0][0] + area[0][1] * area[0][1] + area[0][2] * area[0][2];
  const double bb = area[1][0] * area[1][0] + area[1][1] * area[1][1] + area[1][2] * area[1][2];
  if (!(aa > 0 && bb > 0)) return -1;
  const double c = (area[0][0] * area[1][0] + area[0][1] * area[1][1] + area[0][2] * area[1][2]) / std::sqrt(aa * bb);
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / kPi;
}

}  // namespace

std::vector<StartOffset> domain_junction_offsets(const SurfaceMesh& raw, const LabelVolume& volume, int threads) {
  std::vector<StartOffset> out;
  if (raw.node_classes.size() != raw.points.size()) return out;
  const auto& d = volume.direction;  // columns are the image axes
  const Vec3& sp = volume.spacing;
  const auto n = static_cast<std::int64_t>(raw.points.size());
  constexpr std::int64_t kChunk = 1 << 16;
  const std::int64_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<std::vector<StartOffset>> parts(static_cast<std::size_t>(chunks));
  const Csr tris = vertex_triangles(raw);
  const std::vector<std::uint8_t> anchor = anchor_rings(raw, tris);
  tbb::enumerable_thread_specific<RingScratch> scratch;
  parallel_for_chunks(0, n, kChunk, threads, [&](std::int64_t b, std::int64_t e, std::int64_t ci) {
    auto& part = parts[static_cast<std::size_t>(ci)];
    RingScratch& rs = scratch.local();
    for (std::int64_t v = b; v < e; ++v) {
      if (raw.node_classes[v] != NodeClass::kDomainJunction || anchor[v] == 0) continue;
      // Only where the outer boundary runs on smoothly across the curve (a T: an inner interface
      // ending on it); at a crease (a Y: two materials that touch) the half crossing lies outside
      // the true curve.
      const double crease = crease_angle(raw, tris, static_cast<std::int32_t>(v), rs);
      if (crease < 0 || crease >= kCreaseEndDeg) continue;
      const double weight = std::clamp((kCreaseEndDeg - crease) / (kCreaseEndDeg - kCreaseStartDeg), 0.0, 1.0) *
                            static_cast<double>(anchor[v]) / kAnchorRings;
      const Vec3& p = raw.points[v];
      const Vec3 r{p[0] - volume.origin[0], p[1] - volume.origin[1], p[2] - volume.origin[2]};
      Vec3 q;  // continuous index
      for (int a = 0; a < 3; ++a) q[a] = (d[a] * r[0] + d[3 + a] * r[1] + d[6 + a] * r[2]) / sp[a];
      const double f = material_fraction(volume, q) - 0.5;
      if (f == 0) continue;
      // Gradient per mm along each image axis, central differences over one voxel.
      Vec3 g;
      double gg = 0;
      for (int a = 0; a < 3; ++a) {
        Vec3 hi = q, lo = q;
        hi[a] += 0.5;
        lo[a] -= 0.5;
        g[a] = (material_fraction(volume, hi) - material_fraction(volume, lo)) / sp[a];
        gg += g[a] * g[a];
      }
      if (!(gg > 0)) continue;
      // Newton step in mm along the image axes, then at most half a voxel along each axis.
      Vec3 s;
      double scale = 1;
      for (int a = 0; a < 3; ++a) {
        s[a] = -f * g[a] / gg;
        const double limit = 0.5 * sp[a];
        if (std::abs(s[a]) > limit) scale = std::min(scale, limit / std::abs(s[a]));
      }
      StartOffset o;
      o.node = static_cast<std::int32_t>(v);
      scale *= weight;
      for (int c = 0; c < 3; ++c)
        o.offset[c] = scale * (d[3 * c] * s[0] + d[3 * c + 1] * s[1] + d[3 * c + 2] * s[2]);
      part.push_back(o);
    }
  });
  std::size_t total = 0;
  for (const auto& part : parts) total += part.size();
  out.reserve(total);
  for (const auto& part : parts) out.insert(out.end(), part.begin(), part.end());
  return out;
}

}  // namespace labelmesh::core
