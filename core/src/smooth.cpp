// Constrained smoothing, after Reitinger et al. 2005, section 4.
//
// Every method moves vertex i towards the mean of its admissible neighbours j (uniform weights
// 1/N, equation 2 of the paper). Admissible by node class:
//   domain, interface          -> every neighbour
//   domain-junction            -> domain-junction (and, for Laplacian/Taubin, domain) neighbours
//   junction                   -> junction and domain-junction neighbours
//   frozen                     -> never moves (26-connected contacts would grow spikes); with
//                                 SmoothOptions::contacts_follow_curves, as junction nodes
// The constraint keeps junction curves on themselves and domain-junction curves on the outer
// surface, so no ridges form where interfaces meet (Figure 7 of the paper).
//
// Laplacian and Taubin (Taubin, "Curve and surface smoothing without shrinkage", ICCV 1995):
// the paper's filters, Jacobi steps x <- x + f (mean - x) with f = lambda (and mu for Taubin).
//
// Windowed sinc (default; Taubin, Zhang and Golub, "Optimal surface smoothing as filter design",
// ECCV 1996, the basis of VTK's vtkWindowedSincPolyDataFilter): with W the neighbour-average
// operator and K = I - W, the output is f(K) x for a polynomial f approximating the ideal low
// pass that keeps eigenvalues k < k_PB: f = sum_n w_n c_n T_n(1 - k), T_n the Chebyshev
// polynomials (computed by the recurrence x_{n+1} = 2 W x_n - x_{n-1}), c_n the Fourier
// coefficients of the pass band and w_n a Hann window; normalised so f(0) = 1. Taubin's lambda|mu
// pairs act at the scale of a few edges; the raw surface has 8 triangles per voxel face, so the
// voxel terraces are low frequencies for them and survive 40 pairs. A designed low pass reaches
// them in one pass. Junction and domain-junction nodes average only the curve neighbours they
// share an edge of three or more triangles with, so curves are smoothed as curves, in the same
// pass as the surfaces (as VTK's non-manifold smoothing). After the filter, every curve's vertices
// are re-spaced evenly along it and domain/interface nodes relaxed tangentially (straightening a
// staircased curve shortens it unevenly, which would leave slivers along it).
//
// Feature guard (windowed sinc): where the filter moved a vertex further than a voxel from its raw
// position it is flattening a structure as small as the terraces (a thin tube, a lone voxel); the
// result is blended there towards a gentle filter, and towards the raw position where even that
// one moves too far (SmoothOptions::feature_guard).
// Volume correction (preserve_volume): core/volume_correction.h, per closed piece of each label.
// Every step is a Jacobi update (read old, write new into reused buffers) over fixed chunks, so the
// result does not depend on the thread count.
#include "labelmesh/core/smooth.h"

#include <algorithm>
#include <cmath>
#include <array>
#include <utility>
#include <vector>

#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/parallel.h"
#include "labelmesh/core/side_components.h"
#include "labelmesh/core/volume_correction.h"

namespace labelmesh::core {

namespace {

// contacts_follow_curves: frozen nodes take the junction rule (SmoothOptions).
bool admissible(NodeClass self, NodeClass other, bool contacts_follow_curves) {
  switch (self) {
    case NodeClass::kDomain:
    case NodeClass::kInterface:
      return true;
    case NodeClass::kDomainJunction:
      return other == NodeClass::kDomainJunction || other == NodeClass::kDomain ||
             other == NodeClass::kFrozen;
    case NodeClass::kJunction:
      return other == NodeClass::kJunction || other == NodeClass::kDomainJunction ||
             other == NodeClass::kFrozen;
    case NodeClass::kFrozen:
      return contacts_follow_curves && (other == NodeClass::kJunction || other == NodeClass::kDomainJunction ||
                                        other == NodeClass::kFrozen);
  }
  return false;
}

}  // namespace

namespace {

constexpr double kPi = 3.14159265358979323846;

// Mean of v's neighbours in nb (which must be non-empty), at positions x.
Vec3 neighbour_mean(const std::vector<Vec3>& x, const Csr& nb, std::int32_t v) {
  const std::int64_t lo = nb.offsets[v], hi = nb.offsets[v + 1];
  double sx = 0, sy = 0, sz = 0;
  for (std::int64_t k = lo; k < hi; ++k) {
    const Vec3& q = x[nb.ids[k]];
    sx += q[0];
    sy += q[1];
    sz += q[2];
  }
  const double inv = 1.0 / static_cast<double>(hi - lo);
  return Vec3{sx * inv, sy * inv, sz * inv};
}

// Admissible neighbours of every vertex, compacted (CSR).
Csr admissible_neighbors(const SurfaceMesh& mesh, const Csr& all, bool contacts_follow_curves) {
  const std::int64_t n = static_cast<std::int64_t>(mesh.points.size());
  Csr nb;
  nb.offsets.assign(static_cast<std::size_t>(n + 1), 0);
  nb.ids.reserve(all.ids.size());
  for (std::int64_t v = 0; v < n; ++v) {
    const NodeClass self = mesh.node_classes[v];
    for (std::int64_t e = all.offsets[v]; e < all.offsets[v + 1]; ++e) {
      const std::int32_t w = all.ids[e];
      if (admissible(self, mesh.node_classes[w], contacts_follow_curves)) nb.ids.push_back(w);
    }
    nb.offsets[v + 1] = static_cast<std::int64_t>(nb.ids.size());
  }
  return nb;
}

// Neighbours for the windowed sinc: domain and interface nodes take every neighbour; junction
// and domain-junction nodes take the neighbours they share a curve edge with (an edge of three or
// more triangles, where interfaces meet) among the classes admissible() allows; frozen nodes none,
// or, with contacts_follow_curves, their curve neighbours as junction nodes.
// Following only curve edges keeps a staircased junction curve a chain: the raw surface also has
// junction-to-junction chords across a patch, and averaging over those squeezes the patch's first
// row of triangles into slivers.
Csr sinc_neighbors(const SurfaceMesh& mesh, const Csr& all, const Csr& tris, bool contacts_follow_curves) {
  const std::int64_t n = static_cast<std::int64_t>(mesh.points.size());
  auto keep = [&](std::int64_t v, std::int32_t w) {
    const NodeClass self = mesh.node_classes[v];
    if (!admissible(self, mesh.node_classes[w], contacts_follow_curves)) return false;
    if (self == NodeClass::kDomain || self == NodeClass::kInterface) return true;
    int shared = 0;
    for (std::int64_t k = tris.offsets[v]; k < tris.offsets[v + 1]; ++k) {
      const auto& t = mesh.triangles[tris.ids[k]];
      if (t[0] == w || t[1] == w || t[2] == w) ++shared;
    }
    return shared >= 3;
  };
  // Two parallel passes over fixed chunks: count each row, then fill it.
  Csr nb;
  nb.offsets.assign(static_cast<std::size_t>(n + 1), 0);
  constexpr std::int64_t kChunk = 16384;
  parallel_for_chunks(0, n, kChunk, 0, [&](std::int64_t b, std::int64_t e, std::int64_t) {
    for (std::int64_t v = b; v < e; ++v) {
      std::int64_t count = 0;
      for (std::int64_t k = all.offsets[v]; k < all.offsets[v + 1]; ++k) count += keep(v, all.ids[k]);
      nb.offsets[v + 1] = count;
    }
  });
  for (std::int64_t v = 0; v < n; ++v) nb.offsets[v + 1] += nb.offsets[v];
  nb.ids.resize(static_cast<std::size_t>(nb.offsets[n]));
  parallel_for_chunks(0, n, kChunk, 0, [&](std::int64_t b, std::int64_t e, std::int64_t) {
    for (std::int64_t v = b; v < e; ++v) {
      std::int64_t out = nb.offsets[v];
      for (std::int64_t k = all.offsets[v]; k < all.offsets[v + 1]; ++k)
        if (keep(v, all.ids[k])) nb.ids[out++] = all.ids[k];
    }
  });
  return nb;
}

// Coefficients w_n c_n of the windowed-sinc low pass of degree `degree` and pass band k_pb,
// normalised to sum 1 (f(0) = 1).
std::vector<double> sinc_coefficients(int degree, double pass_band) {
  const double theta = std::acos(std::clamp(1.0 - pass_band, -1.0, 1.0));
  std::vector<double> c(static_cast<std::size_t>(degree) + 1);
  double sum = 0;
  for (int i = 0; i <= degree; ++i) {
    const double ideal = i == 0 ? theta / kPi : 2.0 * std::sin(i * theta) / (i * kPi);
    const double window = 0.5 + 0.5 * std::cos(i * kPi / (degree + 1));
    c[i] = ideal * window;
    sum += c[i];
  }
  for (double& x : c) x /= sum;
  return c;
}

// Windowed-sinc filters of the vertices in `ids` (the others fixed), all from the same Chebyshev
// sequence x_n = T_n(W) x_0: filter j replaces *outs[j] (which must hold x_0 on entry) by
// sum_n coefs[j][n] x_n. Filters of different degrees and pass bands share the recurrence, so the
// strong filter and the guard's gentle one cost one sequence of neighbour averages.
// prev and cur each hold every point (reused buffers); x_{n+1} = 2 W x_n - x_{n-1} overwrites
// x_{n-1} in place (each vertex reads only its own old value there).
struct SincBuffers {
  std::vector<Vec3> prev, cur;
};

void sinc_filter(const std::vector<std::int32_t>& ids, const Csr& nb, const std::vector<std::vector<double>>& coefs,
                 const std::vector<std::vector<Vec3>*>& outs, int threads, SincBuffers& buf) {
  if (ids.empty() || outs.empty()) return;
  const std::int64_t m = static_cast<std::int64_t>(ids.size());
  const std::vector<Vec3>& x0 = *outs[0];
  buf.prev = x0;
  buf.cur = x0;
  std::size_t degree = 0;
  for (const auto& c : coefs) degree = std::max(degree, c.size());
  constexpr std::int64_t kChunk = 8192;
  // x_1 = W x_0 (prev holds x_0); then every output starts at c_0 x_0 + c_1 x_1.
  parallel_for_chunks(0, m, kChunk, threads, [&](std::int64_t b, std::int64_t e, std::int64_t) {
    for (std::int64_t i = b; i < e; ++i) buf.cur[ids[i]] = neighbour_mean(buf.prev, nb, ids[i]);
  });
  parallel_for_chunks(0, m, kChunk, threads, [&](std::int64_t b, std::int64_t e, std::int64_t) {
    for (std::size_t j = 0; j < outs.size(); ++j) {
      std::vector<Vec3>& acc = *outs[j];
      const std::vector<double>& coef = coefs[j];
      for (std::int64_t i = b; i < e; ++i) {
        const std::int32_t v = ids[i];
        const Vec3 &p = buf.prev[v], &x1 = buf.cur[v];
        for (int a = 0; a < 3; ++a) acc[v][a] = coef[0] * p[a] + (coef.size() > 1 ? coef[1] * x1[a] : 0.0);
      }
    }
  });
  for (std::size_t n = 2; n < degree; ++n) {
    parallel_for_chunks(0, m, kChunk, threads, [&](std::int64_t b, std::int64_t e, std::int64_t) {
      for (std::int64_t i = b; i < e; ++i) {
        const std::int32_t v = ids[i];
        const Vec3 mean = neighbour_mean(buf.cur, nb, v);
        Vec3& x = buf.prev[v];
        for (int a = 0; a < 3; ++a) x[a] = 2.0 * mean[a] - x[a];
        for (std::size_t j = 0; j < outs.size(); ++j) {
          if (n >= coefs[j].size()) continue;
          const double cn = coefs[j][n];
          Vec3& acc = (*outs[j])[v];
          for (int a = 0; a < 3; ++a) acc[a] += cn * x[a];
        }
      }
    });
    buf.prev.swap(buf.cur);  // fixed vertices hold their position in both
  }
}

// Spaces the vertices of every junction and domain-junction curve evenly along it. Straightening
// a staircased curve shortens it by up to sqrt(3), unevenly, so neighbouring curve vertices can end
// up a tenth of an edge apart and the first row of triangles of each patch along it turns into
// slivers. Chains run between nodes (frozen points, curve ends, points where curves branch or
// meet): each chain keeps its polyline and its ends, its inner vertices move along it to equal
// arc-length steps. Closed loops keep their lowest-id vertex. Sequential (curves are short).
void respace_curves(std::vector<Vec3>& points, const std::vector<NodeClass>& classes, const Csr& nb) {
  const std::int64_t n = static_cast<std::int64_t>(points.size());
  auto is_curve = [&](std::int64_t v) {
    return classes[v] == NodeClass::kJunction || classes[v] == NodeClass::kDomainJunction;
  };
  // Undirected curve graph: v -- w when w is a curve neighbour of v or v of w. Its nodes (a small
  // share of the vertices) get local numbers in ascending vertex order; edges[row[i] .. row[i+1])
  // are node i's, as (vertex, neighbour) pairs sorted by neighbour.
  std::vector<std::pair<std::int32_t, std::int32_t>> edges;
  for (std::int64_t v = 0; v < n; ++v) {
    if (!is_curve(v)) continue;
    for (std::int64_t k = nb.offsets[v]; k < nb.offsets[v + 1]; ++k) {
      edges.emplace_back(static_cast<std::int32_t>(v), nb.ids[k]);
      edges.emplace_back(nb.ids[k], static_cast<std::int32_t>(v));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<std::int32_t> nodes;
  std::vector<std::size_t> row;
  for (std::size_t i = 0; i < edges.size(); ++i)
    if (i == 0 || edges[i].first != edges[i - 1].first) {
      nodes.push_back(edges[i].first);
      row.push_back(i);
    }
  row.push_back(edges.size());
  auto local = [&](std::int32_t v) {
    return static_cast<std::size_t>(std::lower_bound(nodes.begin(), nodes.end(), v) - nodes.begin());
  };
  auto degree = [&](std::size_t i) { return row[i + 1] - row[i]; };
  auto interior_node = [&](std::size_t i) { return is_curve(nodes[i]) && degree(i) == 2; };
  std::vector<char> done(nodes.size(), 0);
  std::vector<std::int32_t> chain;
  std::vector<double> arc;
  auto respace = [&]() {
    const std::size_t m = chain.size();
    if (m < 3) return;
    arc.assign(m, 0.0);
    for (std::size_t i = 1; i < m; ++i) {
      const Vec3 &p = points[chain[i - 1]], &q = points[chain[i]];
      arc[i] = arc[i - 1] + std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                                      (p[2] - q[2]) * (p[2] - q[2]));
    }
    const double total = arc[m - 1];
    if (!(total > 0)) return;
    std::vector<Vec3> placed(m);
    std::size_t seg = 1;
    for (std::size_t i = 1; i + 1 < m; ++i) {
      const double s = total * static_cast<double>(i) / static_cast<double>(m - 1);
      while (seg + 1 < m && arc[seg] < s) ++seg;
      const double len = arc[seg] - arc[seg - 1];
      const double f = len > 0 ? (s - arc[seg - 1]) / len : 0.0;
      const Vec3 &p = points[chain[seg - 1]], &q = points[chain[seg]];
      placed[i] = {p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1]), p[2] + f * (q[2] - p[2])};
    }
    for (std::size_t i = 1; i + 1 < m; ++i) points[chain[i]] = placed[i];
  };
  // Walks from node `start` through its neighbour `first` (local numbers) until a node that is
  // not interior, or back to start.
  auto walk = [&](std::size_t start, std::size_t first) {
    chain.assign({nodes[start]});
    std::size_t prev = start, cur = first;
    while (true) {
      chain.push_back(nodes[cur]);
      if (!interior_node(cur) || cur == start) break;
      done[cur] = 1;
      const std::int32_t a = edges[row[cur]].second, b = edges[row[cur] + 1].second;
      const std::size_t next = local(a == nodes[prev] ? b : a);
      prev = cur;
      cur = next;
    }
    respace();
  };
  for (std::size_t i = 0; i < nodes.size(); ++i) {  // chains from nodes
    if (interior_node(i)) continue;
    for (std::size_t k = row[i]; k < row[i + 1]; ++k) {
      const std::size_t w = local(edges[k].second);
      if (interior_node(w) && !done[w]) walk(i, w);
    }
  }
  for (std::size_t i = 0; i < nodes.size(); ++i) {  // closed loops of interior vertices only
    if (!interior_node(i) || done[i]) continue;
    done[i] = 1;
    walk(i, local(edges[row[i]].second));
  }
}

// Tangential relaxation of domain and interface nodes: each moves towards the mean of its
// neighbours within its tangent plane (normal from the area vectors of its triangles), which
// evens out the triangles, above all along re-spaced curves, without changing the shape to first
// order. Jacobi steps over fixed chunks.
// `next` is a work buffer (reused: no fresh memory per call).
void relax_tangentially(std::vector<Vec3>& points, const SurfaceMesh& mesh, const Csr& all,
                        const Csr& tris, int iterations, double factor, int threads,
                        std::vector<Vec3>& next) {
  const std::int64_t n = static_cast<std::int64_t>(points.size());
  next.resize(points.size());
  for (int it = 0; it < iterations; ++it) {
    parallel_for_chunks(0, n, 8192, threads, [&](std::int64_t b, std::int64_t e, std::int64_t) {
      for (std::int64_t v = b; v < e; ++v) {
        const NodeClass c = mesh.node_classes[v];
        next[v] = points[v];
        if (c != NodeClass::kDomain && c != NodeClass::kInterface) continue;
        const std::int64_t lo = all.offsets[v], hi = all.offsets[v + 1];
        if (lo == hi) continue;
        Vec3 normal{0, 0, 0};
        for (std::int64_t k = tris.offsets[v]; k < tris.offsets[v + 1]; ++k) {
          // The triangle's (unnormalised) normal, computed here: storing it per triangle and
          // gathering it again costs more memory traffic than the cross product.
          const auto& tr = mesh.triangles[tris.ids[k]];
          const Vec3 &p = points[tr[0]], &q = points[tr[1]], &r = points[tr[2]];
          const double ux = q[0] - p[0], uy = q[1] - p[1], uz = q[2] - p[2];
          const double vx = r[0] - p[0], vy = r[1] - p[1], vz = r[2] - p[2];
          normal[0] += uy * vz - uz * vy;
          normal[1] += uz * vx - ux * vz;
          normal[2] += ux * vy - uy * vx;
        }
        const double nl = std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
        if (!(nl > 0)) continue;
        for (double& x : normal) x /= nl;
        Vec3 d{0, 0, 0};
        for (std::int64_t k = lo; k < hi; ++k)
          for (int a = 0; a < 3; ++a) d[a] += points[all.ids[k]][a];
        const double inv = 1.0 / static_cast<double>(hi - lo);
        for (int a = 0; a < 3; ++a) d[a] = d[a] * inv - points[v][a];
        const double dn = d[0] * normal[0] + d[1] * normal[1] + d[2] * normal[2];
        for (int a = 0; a < 3; ++a) next[v][a] = points[v][a] + factor * (d[a] - dn * normal[a]);
      }
    });
    points.swap(next);
  }
}

// What both windowed-sinc runs (the strong filter and the guard's gentle one) share: the
// adjacency, built once, and the work buffers, allocated once.
struct SincSetup {
  const Csr* tris = nullptr;         // vertex -> triangles (the caller's)
  Csr nb;                             // sinc_neighbors
  std::vector<std::int32_t> moving;   // vertices with neighbours; the others stay
  SincBuffers buf;
  std::vector<Vec3> relax_next;
};

void sinc_setup(const SurfaceMesh& mesh, const Csr& all, const Csr& tris, bool contacts_follow_curves, SincSetup& s) {
  s.tris = &tris;
  s.nb = sinc_neighbors(mesh, all, tris, contacts_follow_curves);
  const std::int64_t n = static_cast<std::int64_t>(mesh.points.size());
  s.moving.clear();
  for (std::int64_t v = 0; v < n; ++v)
    if (s.nb.offsets[v + 1] > s.nb.offsets[v]) s.moving.push_back(static_cast<std::int32_t>(v));
}

// What follows the filter: the curves respaced and the patches relaxed tangentially, on `points`
// (positions of mesh's vertices; mesh gives the triangles and node classes).
void finish_sinc(std::vector<Vec3>& points, const SurfaceMesh& mesh, const Csr& all, int threads, SincSetup& s) {
  respace_curves(points, mesh.node_classes, s.nb);
  relax_tangentially(points, mesh, all, *s.tris, 10, 0.5, threads, s.relax_next);
}

void lambda_mu(SurfaceMesh& mesh, const Csr& all, const SmoothOptions& options,
               const ProgressCallback& progress) {
  const Csr nb = admissible_neighbors(mesh, all, options.contacts_follow_curves);
  const std::int64_t n = static_cast<std::int64_t>(mesh.points.size());
  std::vector<Vec3> next(mesh.points.size());
  auto step = [&](double factor) {
    const std::vector<Vec3>& cur = mesh.points;
    parallel_for_chunks(0, n, 8192, options.threads, [&](std::int64_t b, std::int64_t e, std::int64_t) {
      for (std::int64_t v = b; v < e; ++v) {
        const Vec3& p = cur[v];
        if (nb.offsets[v] == nb.offsets[v + 1]) {
          next[v] = p;
          continue;
        }
        const Vec3 m = neighbour_mean(cur, nb, static_cast<std::int32_t>(v));
        next[v] = {p[0] + factor * (m[0] - p[0]), p[1] + factor * (m[1] - p[1]),
                   p[2] + factor * (m[2] - p[2])};
      }
    });
    mesh.points.swap(next);
  };
  for (int it = 0; it < options.iterations; ++it) {
    step(options.lambda);
    if (options.method == SmoothMethod::kTaubin) step(options.mu);
    if (progress) progress(static_cast<double>(it + 1) / options.iterations);
  }
}

// Length of displacement d (mm) in voxels: its components along the image axes divided by the
// spacing.
double voxel_length(const Vec3& d, const SmoothOptions& o) {
  const auto& m = o.voxel_direction;
  double sum = 0;
  for (int a = 0; a < 3; ++a) {
    const double along = (m[a] * d[0] + m[3 + a] * d[1] + m[6 + a] * d[2]) / o.voxel_spacing[a];
    sum += along * along;
  }
  return std::sqrt(sum);
}

// Blend weights in [0, 1] for moving from `from` towards `to`: 0 while a vertex is at most
// guard_start_voxels from it, 1 from guard_end_voxels on; then spread over two rings
// (each pass takes the larger of a vertex's weight and its neighbours' mean).
std::vector<double> guard_weights(const std::vector<Vec3>& from, const std::vector<Vec3>& to,
                                  const Csr& all, const SmoothOptions& o, bool* any) {
  const std::size_t n = from.size();
  std::vector<double> w(n, 0.0);
  *any = false;
  const double span = std::max(o.guard_end_voxels - o.guard_start_voxels, 1e-9);
  const std::int64_t count = static_cast<std::int64_t>(n);
  parallel_for_chunks(0, count, 16384, o.threads, [&](std::int64_t b, std::int64_t e, std::int64_t) {
    for (std::int64_t v = b; v < e; ++v) {
      const Vec3 d{from[v][0] - to[v][0], from[v][1] - to[v][1], from[v][2] - to[v][2]};
      w[v] = std::clamp((voxel_length(d, o) - o.guard_start_voxels) / span, 0.0, 1.0);
    }
  });
  *any = std::any_of(w.begin(), w.end(), [](double x) { return x > 0; });
  if (!*any) return w;
  std::vector<double> next(n);
  for (int pass = 0; pass < 2; ++pass) {
    parallel_for_chunks(0, count, 16384, o.threads, [&](std::int64_t b, std::int64_t e, std::int64_t) {
      for (std::int64_t v = b; v < e; ++v) {
        const std::int64_t lo = all.offsets[v], hi = all.offsets[v + 1];
        double mean = 0;
        for (std::int64_t k = lo; k < hi; ++k) mean += w[all.ids[k]];
        next[v] = hi > lo ? std::max(w[v], mean / static_cast<double>(hi - lo)) : w[v];
      }
    });
    w.swap(next);
  }
  return w;
}

void blend(std::vector<Vec3>& x, const std::vector<Vec3>& towards, const std::vector<double>& w) {
  for (std::size_t v = 0; v < x.size(); ++v)
    for (int a = 0; a < 3; ++a) x[v][a] += w[v] * (towards[v][a] - x[v][a]);
}

void blend_small_pieces_to_raw(SurfaceMesh& mesh, const std::vector<Vec3>& raw,
                               const SideComponents& pieces, const std::vector<double>& raw_volume,
                               const SmoothOptions& o) {
  const double voxel = o.voxel_spacing[0] * o.voxel_spacing[1] * o.voxel_spacing[2];
  std::vector<double> piece_w(static_cast<std::size_t>(pieces.count()), 0.0);
  bool any = false;
  for (std::int32_t p = 0; p < pieces.count(); ++p) {
    if (pieces.piece_label[p] == 0) continue;
    const double voxels = std::abs(raw_volume[p]) / voxel;
    piece_w[p] = voxels < 8 ? 0.5 : voxels < 27 ? 0.5 * (27 - voxels) / 19 : 0.0;
    if (piece_w[p] > 0) any = true;
  }
  if (!any) return;
  std::vector<double> w(mesh.points.size(), 0.0);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const double wt = std::max(piece_w[pieces.piece_of_side[2 * t]], piece_w[pieces.piece_of_side[2 * t + 1]]);
    if (wt == 0) continue;
    for (std::int32_t v : mesh.triangles[t])
      if (o.contacts_follow_curves || mesh.node_classes[v] != NodeClass::kFrozen) w[v] = std::max(w[v], wt);
  }
  blend(mesh.points, raw, w);
}

// Keeps every vertex inside the image box (SmoothOptions::image_lo/hi) along the image axes.
void clamp_to_image(std::vector<Vec3>& points, const SmoothOptions& o) {
  const auto& d = o.voxel_direction;
  for (Vec3& p : points)
    for (int a = 0; a < 3; ++a) {
      const double u = d[a] * p[0] + d[3 + a] * p[1] + d[6 + a] * p[2];
      const double c = std::clamp(u, o.image_lo[a], o.image_hi[a]);
      if (c == u) continue;
      for (int r = 0; r < 3; ++r) p[r] += d[3 * r + a] * (c - u);
    }
}

}  // namespace

void SmoothOptions::set_voxel_frame(const LabelVolume& volume) {
  voxel_spacing = volume.spacing;
  voxel_direction = volume.direction;
  for (int a = 0; a < 3; ++a) {
    const double o = voxel_direction[a] * volume.origin[0] + voxel_direction[3 + a] * volume.origin[1] +
                     voxel_direction[6 + a] * volume.origin[2];
    const double x0 = o - 0.5 * volume.spacing[a];
    const double x1 = o + (static_cast<double>(volume.dims[a]) - 0.5) * volume.spacing[a];
    image_lo[a] = std::min(x0, x1);
    image_hi[a] = std::max(x0, x1);
  }
}

Status smooth_surface(SurfaceMesh& mesh, const SmoothOptions& options, const ProgressCallback& progress) {
  if (options.method == SmoothMethod::kNone || options.iterations <= 0) return Status::Ok();
  if (mesh.node_classes.size() != mesh.points.size()) {
    return InvalidArgument("smooth_surface: the mesh has no node classes");
  }
  for (const StartOffset& o : options.start_offsets) {
    if (o.node < 0 || static_cast<std::size_t>(o.node) >= mesh.points.size())
      return InvalidArgument("smooth_surface: a start offset names a node outside the mesh");
  }
  if (options.method == SmoothMethod::kWindowedSinc) {
    if (!(options.pass_band > 0 && options.pass_band < 2))
      return InvalidArgument("smooth_surface: pass band must be in (0, 2)");
  } else {
    if (!(options.lambda > 0 && options.lambda < 1)) {
      return InvalidArgument("smooth_surface: lambda must be in (0, 1)");
    }
    if (options.method == SmoothMethod::kTaubin && !(options.mu < -options.lambda)) {
      return InvalidArgument("smooth_surface: Taubin needs mu < -lambda");
    }
  }
  const bool guard = options.method == SmoothMethod::kWindowedSinc && options.feature_guard;
  const std::vector<Vec3> raw = guard ? mesh.points : std::vector<Vec3>{};
  SmoothOptions frame = options;  // the voxel frame the guard measures in
  if (guard && !(options.voxel_spacing[0] > 0 && options.voxel_spacing[1] > 0 && options.voxel_spacing[2] > 0)) {
    // Unknown voxel frame: isotropic voxels of twice the median edge of the raw surface (its
    // edges are half a voxel along the axes and 0.71 across faces).
    std::vector<double> edges;
    edges.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles) {
      const Vec3 &p = mesh.points[t[0]], &q = mesh.points[t[1]];
      edges.push_back(std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2])));
    }
    double voxel = 1.0;
    if (!edges.empty()) {
      std::nth_element(edges.begin(), edges.begin() + static_cast<std::ptrdiff_t>(edges.size() / 2), edges.end());
      voxel = std::max(2.0 * edges[edges.size() / 2], 1e-12);
    }
    frame.voxel_spacing = {voxel, voxel, voxel};
    frame.voxel_direction = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  }
  const Csr tris = vertex_triangles(mesh);
  SideComponents pieces;
  std::vector<double> target;
  if (options.preserve_volume) {
    pieces = side_components(mesh, tris);
    target = piece_volumes(mesh, pieces);
  }
  const Csr all = vertex_neighbors(mesh, tris);
  // The filters start from the raw positions moved by start_offsets (after the volume targets
  // and the raw copy were taken from the lattice positions).
  for (const StartOffset& o : options.start_offsets) {
    Vec3& p = mesh.points[static_cast<std::size_t>(o.node)];
    for (int a = 0; a < 3; ++a) p[a] += o.offset[a];
  }
  if (options.method == SmoothMethod::kWindowedSinc) {
    SincSetup setup;
    sinc_setup(mesh, all, tris, options.contacts_follow_curves, setup);
    // The strong filter and, for the guard, the gentle one, from one Chebyshev sequence.
    std::vector<std::vector<double>> coefs{sinc_coefficients(std::max(options.iterations, 1), options.pass_band)};
    std::vector<std::vector<Vec3>*> outs{&mesh.points};
    std::vector<Vec3> gentle;
    if (guard) {
      gentle = mesh.points;
      coefs.push_back(sinc_coefficients(std::max(options.guard_iterations, 1), options.guard_pass_band));
      outs.push_back(&gentle);
    }
    sinc_filter(setup.moving, setup.nb, coefs, outs, options.threads, setup.buf);
    finish_sinc(mesh.points, mesh, all, options.threads, setup);
    if (guard) {
      // Where the strong filter departs from the gentle one by over guard_start_voxels it is
      // flattening a small structure: blend towards the gentle result there, and towards the raw
      // positions where even the gentle one moves that far.
      finish_sinc(gentle, mesh, all, options.threads, setup);
      bool any = false;
      const std::vector<double> w = guard_weights(mesh.points, gentle, all, frame, &any);
      if (any) blend(mesh.points, gentle, w);
      // Pieces of a few voxels are all high frequency even for the gentle filter, which shrinks
      // them towards a point, where no normal is left for the volume correction to inflate them
      // along: blend them back halfway to their raw positions (under 8 voxels), tapering off by
      // 27 voxels.
      if (options.preserve_volume) blend_small_pieces_to_raw(mesh, raw, pieces, target, frame);
    }
    if (progress) progress(1.0);
  } else {
    lambda_mu(mesh, all, options, progress);
  }
  const bool clamp = options.image_lo[0] < options.image_hi[0] && options.image_lo[1] < options.image_hi[1] &&
                     options.image_lo[2] < options.image_hi[2];
  if (clamp) clamp_to_image(mesh.points, options);
  if (options.preserve_volume) {
    VolumeCorrectionOptions vc;
    vc.rounds = options.volume_iterations;
    vc.threads = options.threads;
    correct_piece_volumes(mesh, pieces, target, tris, vc);
    if (clamp) {
      // Clamped again, and corrected once more for what the clamp took.
      clamp_to_image(mesh.points, options);
      vc.rounds = 2;
      correct_piece_volumes(mesh, pieces, target, tris, vc);
      clamp_to_image(mesh.points, options);
    }
  }
  return Status::Ok();
}

}  // namespace labelmesh::core
