// Wedge-order check around non-manifold edges (see wedge_order.h). The triangles on an edge a-b
// are sorted by the angle of their third vertex about the edge axis. Which side of a triangle
// faces the next wedge (increasing angle) is combinatorial: its front when it runs a -> b in its
// own vertex order (its normal is then (b - a) x (c - a), pointing towards increasing angle),
// else its back. Consecutive triangles must present the same label to the wedge between them.
#include "labelmesh/meshing/wedge_order.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <vector>

#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/parallel.h"
#include "live_stars.h"

namespace labelmesh::meshing {

namespace {

using detail::runs;

// The third vertex of t on edge a-b; t[0] for a triangle that repeats a vertex (validation
// reads meshes from other tools, which may hold such).
std::int32_t third(const Triangle& t, std::int32_t a, std::int32_t b) {
  const std::int32_t c = detail::third(t, a, b);
  return c < 0 ? t[0] : c;
}

struct FanItem {
  double angle;
  std::uint32_t i;
};

// The fan's triangles sorted by the angle of their third vertex about the axis a -> b, into
// `out` (angle in (-pi, pi], index into fan). False for a zero-length edge or a first
// triangle lying on the axis.
bool sort_fan(const Vec3& pa, const Vec3& pb, std::span<const EdgeFanEntry> fan, std::vector<FanItem>& out) {
  const std::size_t n = fan.size();
  Vec3 u{pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]};
  const double ul = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  if (!(ul > 0)) return false;
  for (double& x : u) x /= ul;
  out.resize(n);
  Vec3 r{0, 0, 0}, s{0, 0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& pc = fan[i].third;
    Vec3 w{pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]};
    const double along = w[0] * u[0] + w[1] * u[1] + w[2] * u[2];
    for (int k = 0; k < 3; ++k) w[k] -= along * u[k];
    if (i == 0) {
      const double wl = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
      if (!(wl > 0)) return false;
      for (int k = 0; k < 3; ++k) r[k] = w[k] / wl;
      s = {u[1] * r[2] - u[2] * r[1], u[2] * r[0] - u[0] * r[2], u[0] * r[1] - u[1] * r[0]};
    }
    const double x = w[0] * r[0] + w[1] * r[1] + w[2] * r[2];
    const double y = w[0] * s[0] + w[1] * s[1] + w[2] * s[2];
    out[i] = {std::atan2(y, x), static_cast<std::uint32_t>(i)};
  }
  std::sort(out.begin(), out.end(),
            [](const FanItem& p, const FanItem& q) { return p.angle < q.angle || (p.angle == q.angle && p.i < q.i); });
  return true;
}

constexpr double kTwoPi = 6.283185307179586;

// The wedge after sorted item i (up to the next one, around), radians.
double wedge_after(const std::vector<FanItem>& it, std::size_t i) {
  return i + 1 < it.size() ? it[i + 1].angle - it[i].angle : it[0].angle + kTwoPi - it[i].angle;
}

}  // namespace

bool wedges_consistent(const Vec3& pa, const Vec3& pb, std::span<const EdgeFanEntry> fan,
                       double min_wedge_rad) {
  const std::size_t n = fan.size();
  if (n < 2 || (n < 3 && !(min_wedge_rad > 0))) return true;
  if (n == 2) {
    // Two triangles (the common case, called for every edge a simplifier's collapse changes):
    // each shows the other the label it must, whatever their order, and the narrower of the
    // two wedges is the unsigned angle between their third vertices about the axis.
    const EdgeFanEntry &e0 = fan[0], &e1 = fan[1];
    if (e0.labels[e0.forward ? 1 : 0] != e1.labels[e1.forward ? 0 : 1] ||
        e1.labels[e1.forward ? 1 : 0] != e0.labels[e0.forward ? 0 : 1]) {
      return false;
    }
    Vec3 u{pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]};
    const double uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    if (!(uu > 0)) return false;
    auto across = [&](const Vec3& pc) {  // pc - pa without its component along the axis
      Vec3 w{pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]};
      const double along = (w[0] * u[0] + w[1] * u[1] + w[2] * u[2]) / uu;
      for (int k = 0; k < 3; ++k) w[k] -= along * u[k];
      return w;
    };
    const Vec3 w0 = across(e0.third), w1 = across(e1.third);
    const double l0 = w0[0] * w0[0] + w0[1] * w0[1] + w0[2] * w0[2];
    const double l1 = w1[0] * w1[0] + w1[1] * w1[1] + w1[2] * w1[2];
    if (!(l0 > 0) || !(l1 > 0)) return false;
    const double c = (w0[0] * w1[0] + w0[1] * w1[1] + w0[2] * w1[2]) / std::sqrt(l0 * l1);
    thread_local double cached_rad = -1, cached_cos = 1;  // one bound per caller in practice
    if (min_wedge_rad != cached_rad) {
      cached_rad = min_wedge_rad;
      cached_cos = std::cos(min_wedge_rad);
    }
    return c <= cached_cos;
  }
  const int state = fan_order_state(pa, pb, fan, min_wedge_rad);
  return min_wedge_rad > 0 ? state == 2 : state >= 1;
}

int fan_order_state(const Vec3& pa, const Vec3& pb, std::span<const EdgeFanEntry> fan, double min_wedge_rad) {
  const std::size_t n = fan.size();
  thread_local std::vector<FanItem> it;
  if (!sort_fan(pa, pb, fan, it)) return -1;
  bool wide = min_wedge_rad > 0;
  for (std::size_t i = 0; i < n; ++i) {
    const EdgeFanEntry& e0 = fan[it[i].i];
    const EdgeFanEntry& e1 = fan[it[(i + 1) % n].i];
    // The label e0 shows to the wedge of increasing angle, and the one e1 shows behind it.
    if (e0.labels[e0.forward ? 1 : 0] != e1.labels[e1.forward ? 0 : 1]) return -1;
    if (wide && wedge_after(it, i) < min_wedge_rad) wide = false;
  }
  return wide ? 2 : 1;
}

bool fan_wedges(const Vec3& pa, const Vec3& pb, std::span<const EdgeFanEntry> fan, std::vector<FanWedge>& out) {
  out.clear();
  const std::size_t n = fan.size();
  if (n < 2) return true;
  thread_local std::vector<FanItem> it;
  if (!sort_fan(pa, pb, fan, it)) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const EdgeFanEntry& e0 = fan[it[i].i];
    out.push_back({it[i].i, it[(i + 1) % n].i, e0.labels[e0.forward ? 1 : 0], wedge_after(it, i)});
  }
  return true;
}

bool edge_wedges_consistent(const SurfaceMesh& mesh, std::int32_t a, std::int32_t b,
                            std::span<const std::int32_t> tris) {
  if (tris.size() < 3) return true;
  std::vector<EdgeFanEntry> fan;
  fan.reserve(tris.size());
  for (std::int32_t t : tris) {
    const Triangle& tr = mesh.triangles[t];
    fan.push_back({mesh.points[third(tr, a, b)], runs(tr, a, b), mesh.labels[t]});
  }
  return wedges_consistent(mesh.points[a], mesh.points[b], fan);
}

namespace {

// Calls fn(a, b, triangles on a-b, out) for every edge a < b with at least `min_triangles`
// triangles, and returns what the calls appended to `out`, in ascending (a, b) as one pass would:
// the vertices a are taken in fixed chunks on the arena's threads, each chunk with its own list,
// and the lists are joined in chunk order. fn must be safe to call from several threads.
template <typename Result, typename Fn>
std::vector<Result> gather_edge_fans(const SurfaceMesh& mesh, std::size_t min_triangles, Fn&& fn) {
  const core::Csr vt = core::vertex_triangles(mesh);
  const auto n = static_cast<std::int64_t>(vt.size());
  constexpr std::int64_t kChunk = 1 << 14;
  std::vector<std::vector<Result>> found(static_cast<std::size_t>((n + kChunk - 1) / kChunk));
  core::parallel_for_chunks(0, n, kChunk, 0, [&](std::int64_t begin, std::int64_t end, std::int64_t c) {
    std::vector<Result>& out = found[static_cast<std::size_t>(c)];
    std::vector<std::int32_t> on_edge;
    std::vector<std::int32_t> others;
    for (std::int64_t a = begin; a < end; ++a) {
      // Neighbours b > a through the triangles of a, each edge once.
      others.clear();
      for (std::int64_t k = vt.offsets[a]; k < vt.offsets[a + 1]; ++k) {
        for (std::int32_t v : mesh.triangles[vt.ids[k]])
          if (v > static_cast<std::int32_t>(a)) others.push_back(v);
      }
      std::sort(others.begin(), others.end());
      for (std::size_t i = 0; i < others.size();) {
        std::size_t j = i;
        while (j < others.size() && others[j] == others[i]) ++j;
        if (j - i >= min_triangles) {
          const std::int32_t b = others[i];
          on_edge.clear();
          for (std::int64_t k = vt.offsets[a]; k < vt.offsets[a + 1]; ++k) {
            const Triangle& t = mesh.triangles[vt.ids[k]];
            if (t[0] == b || t[1] == b || t[2] == b) on_edge.push_back(vt.ids[k]);
          }
          fn(static_cast<std::int32_t>(a), b, std::span<const std::int32_t>(on_edge), out);
        }
        i = j;
      }
    }
  });
  return core::join_chunks(found);
}

}  // namespace

std::vector<std::array<std::int32_t, 2>> find_wedge_violations(const SurfaceMesh& mesh) {
  using Edge = std::array<std::int32_t, 2>;
  return gather_edge_fans<Edge>(mesh, 3, [&](std::int32_t a, std::int32_t b, std::span<const std::int32_t> tris,
                                             std::vector<Edge>& bad) {
    if (!edge_wedges_consistent(mesh, a, b, tris)) bad.push_back({a, b});
  });
}

namespace {

// The wedges of non-background labels narrower than max_rad around edge a-b (a < b), whose
// triangles are `tris`, appended to `found`.
void edge_narrow_wedges(const SurfaceMesh& mesh, std::int32_t a, std::int32_t b, std::span<const std::int32_t> tris,
                        double max_rad, std::vector<Wedge>& found) {
  thread_local std::vector<EdgeFanEntry> fan;
  thread_local std::vector<FanItem> items;
  fan.clear();
  for (std::int32_t t : tris) {
    const Triangle& tr = mesh.triangles[t];
    fan.push_back({mesh.points[third(tr, a, b)], runs(tr, a, b), mesh.labels[t]});
  }
  if (!sort_fan(mesh.points[a], mesh.points[b], fan, items)) return;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const double w = wedge_after(items, i);
    const EdgeFanEntry& e0 = fan[items[i].i];
    const Label label = e0.labels[e0.forward ? 1 : 0];
    if (w < max_rad && label != 0) found.push_back({a, b, label, w * 360 / kTwoPi});
  }
}

void sort_narrowest_first(std::vector<Wedge>& wedges) {
  std::sort(wedges.begin(), wedges.end(), [](const Wedge& p, const Wedge& q) {
    return p.angle_deg < q.angle_deg || (p.angle_deg == q.angle_deg && std::tie(p.a, p.b, p.label) < std::tie(q.a, q.b, q.label));
  });
}

}  // namespace

std::vector<Wedge> narrow_wedges(const SurfaceMesh& mesh, double max_deg) {
  const double max_rad = max_deg * kTwoPi / 360;
  std::vector<Wedge> out = gather_edge_fans<Wedge>(
      mesh, 2, [&](std::int32_t a, std::int32_t b, std::span<const std::int32_t> tris, std::vector<Wedge>& found) {
        edge_narrow_wedges(mesh, a, b, tris, max_rad, found);
      });
  sort_narrowest_first(out);
  return out;
}

std::vector<Wedge> narrow_wedges_after_moves(const SurfaceMesh& mesh, double max_deg, const std::vector<Wedge>& before,
                                             const std::vector<std::int32_t>& moved, const core::Csr& vertex_tris) {
  using Edge = std::array<std::int32_t, 2>;
  // A wedge on edge a-b depends on the positions of a, b and the third corners of the triangles
  // on it: the edges whose fans a moved vertex is in are the edges of the triangles around it.
  std::vector<Edge> changed;
  for (const std::int32_t c : moved) {
    for (std::int64_t k = vertex_tris.offsets[c]; k < vertex_tris.offsets[c + 1]; ++k) {
      const Triangle& tr = mesh.triangles[vertex_tris.ids[k]];
      for (int e = 0; e < 3; ++e) {
        const std::int32_t p = tr[e], q = tr[(e + 1) % 3];
        changed.push_back({std::min(p, q), std::max(p, q)});
      }
    }
  }
  std::sort(changed.begin(), changed.end());
  changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
  std::vector<Wedge> out;
  out.reserve(before.size());
  for (const Wedge& w : before) {
    if (!std::binary_search(changed.begin(), changed.end(), Edge{w.a, w.b})) out.push_back(w);
  }
  const double max_rad = max_deg * kTwoPi / 360;
  std::vector<std::int32_t> on_edge;
  for (const auto& [a, b] : changed) {
    on_edge.clear();
    for (std::int64_t k = vertex_tris.offsets[a]; k < vertex_tris.offsets[a + 1]; ++k) {
      const Triangle& t = mesh.triangles[vertex_tris.ids[k]];
      if (t[0] == b || t[1] == b || t[2] == b) on_edge.push_back(vertex_tris.ids[k]);
    }
    if (on_edge.size() >= 2) edge_narrow_wedges(mesh, a, b, std::span<const std::int32_t>(on_edge), max_rad, out);
  }
  sort_narrowest_first(out);
  return out;
}

}  // namespace labelmesh::meshing
