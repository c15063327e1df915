// Constrained Laplacian and Taubin smoothing, after Reitinger et al. 2005, section 4, with
// Taubin's lambda|mu scheme ("Curve and surface smoothing without shrinkage", ICCV 1995).
//
// Each step moves every vertex i by factor * (mean(x_j) - x_i) over its admissible neighbours j
// (uniform weights 1/N, equation 2 of the paper). Admissible by node class:
//   domain, interface          -> every neighbour
//   domain-junction            -> domain-junction and domain neighbours
//   junction                   -> junction and domain-junction neighbours
//   frozen                     -> never moves (26-connected contacts would grow spikes)
// The constraint keeps junction curves on themselves and domain-junction curves on the outer
// surface, so no ridges form where interfaces meet (Figure 7 of the paper).
// Volume correction (preserve_volume): Taubin smoothing still changes the volume of thin and
// strongly curved labels by a few percent. Each label L gets an offset c_L (c_0 = 0 for the
// background); a domain or interface node between labels a (behind) and b (in front) moves by
// (c_a - c_b) along its unit normal. To first order this changes V_L by
// sum over L's nodes of w_v (c_L - c_other), w_v = |area vector of v's triangles| / 3: a graph
// Laplacian in the labels, solved by conjugate gradients for the volume deficits, re-measured
// and repeated a few times. Offsets are capped at a quarter of the mean edge length.
// The admissible neighbour lists are built once; each step is a Jacobi update (read old, write new
// into a reused buffer), so the result does not depend on the thread count.
#include "labelmesh/core/smooth.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/parallel.h"

namespace labelmesh::core {

namespace {

bool admissible(NodeClass self, NodeClass other) {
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
      return false;
  }
  return false;
}

// One round-set of volume correction towards `target` (per label).
void correct_volumes(SurfaceMesh& mesh, const std::map<Label, double>& target, int rounds) {
  const std::int64_t n = static_cast<std::int64_t>(mesh.points.size());
  // Dense label indices; index 0 is the background.
  std::unordered_map<Label, int> index{{0, 0}};
  std::vector<Label> labels{0};
  for (const auto& [l, v] : target) {
    if (l == 0) continue;
    index.emplace(l, static_cast<int>(labels.size()));
    labels.push_back(l);
  }
  const int nl = static_cast<int>(labels.size());
  if (nl <= 1) return;
  // Per movable vertex: its label pair (as indices) from any incident triangle; vertices whose
  // triangles carry different pairs (junctions) are not moved.
  std::vector<std::int32_t> pair_a(n, -1), pair_b(n, -1);
  std::vector<bool> movable(n, false);
  for (std::int64_t v = 0; v < n; ++v) {
    const NodeClass c = mesh.node_classes[v];
    movable[v] = c == NodeClass::kDomain || c == NodeClass::kInterface;
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const int a = index.at(mesh.labels[t][0]), b = index.at(mesh.labels[t][1]);
    for (std::int32_t v : mesh.triangles[t]) {
      if (!movable[v]) continue;
      if (pair_a[v] < 0) {
        pair_a[v] = a;
        pair_b[v] = b;
      } else if (pair_a[v] != a || pair_b[v] != b) {
        movable[v] = false;
      }
    }
  }
  double edge_sum = 0;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const Vec3 &p = mesh.points[t[k]], &q = mesh.points[t[(k + 1) % 3]];
      edge_sum += std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
    }
  }
  const double cap = 0.25 * edge_sum / std::max<std::size_t>(1, 3 * mesh.triangles.size());
  std::vector<Vec3> area(n);
  std::vector<double> w(n);
  for (int round = 0; round < rounds; ++round) {
    const auto current = enclosed_volume_per_label(mesh);
    std::vector<double> rhs(nl, 0.0);
    double worst = 0;
    for (int i = 1; i < nl; ++i) {
      const double want = target.at(labels[i]);
      const double have = current.count(labels[i]) ? current.at(labels[i]) : 0.0;
      rhs[i] = want - have;
      if (want > 0) worst = std::max(worst, std::abs(rhs[i]) / want);
    }
    if (worst < 1e-6) return;
    std::fill(area.begin(), area.end(), Vec3{0, 0, 0});
    for (const auto& t : mesh.triangles) {
      const Vec3 &p = mesh.points[t[0]], &q = mesh.points[t[1]], &r = mesh.points[t[2]];
      const double ux = q[0] - p[0], uy = q[1] - p[1], uz = q[2] - p[2];
      const double vx = r[0] - p[0], vy = r[1] - p[1], vz = r[2] - p[2];
      const Vec3 c{(uy * vz - uz * vy) / 2, (uz * vx - ux * vz) / 2, (ux * vy - uy * vx) / 2};
      for (std::int32_t v : t)
        for (int a = 0; a < 3; ++a) area[v][a] += c[a];
    }
    for (std::int64_t v = 0; v < n; ++v) {
      w[v] = movable[v] ? std::sqrt(area[v][0] * area[v][0] + area[v][1] * area[v][1] + area[v][2] * area[v][2]) / 3 : 0.0;
    }
    // A x = rhs with (A x)_L = sum_{v in dL} w_v (x_L - x_other); x_0 = 0. Conjugate gradients,
    // with a tiny diagonal shift for label groups that never touch a movable background node.
    auto apply = [&](const std::vector<double>& x, std::vector<double>& y) {
      std::fill(y.begin(), y.end(), 0.0);
      for (std::int64_t v = 0; v < n; ++v) {
        if (w[v] == 0) continue;
        const int a = pair_a[v], b = pair_b[v];
        const double d = w[v] * (x[a] - x[b]);
        y[a] += d;
        y[b] -= d;
      }
      y[0] = 0;
      for (int i = 1; i < nl; ++i) y[i] += 1e-12 * x[i];
    };
    std::vector<double> x(nl, 0.0), r = rhs, p = rhs, ap(nl);
    double rr = 0;
    for (double e : r) rr += e * e;
    const double rr0 = rr;
    for (int it = 0; it < 4 * nl + 20 && rr > 1e-24 * rr0; ++it) {
      apply(p, ap);
      double pap = 0;
      for (int i = 0; i < nl; ++i) pap += p[i] * ap[i];
      if (!(pap > 0)) break;
      const double alpha = rr / pap;
      double rr_new = 0;
      for (int i = 0; i < nl; ++i) {
        x[i] += alpha * p[i];
        r[i] -= alpha * ap[i];
        rr_new += r[i] * r[i];
      }
      for (int i = 0; i < nl; ++i) p[i] = r[i] + (rr_new / rr) * p[i];
      rr = rr_new;
    }
    for (std::int64_t v = 0; v < n; ++v) {
      if (w[v] == 0) continue;
      const double len = 3 * w[v];
      double d = x[pair_a[v]] - x[pair_b[v]];
      d = std::clamp(d, -cap, cap);
      for (int a = 0; a < 3; ++a) mesh.points[v][a] += d * area[v][a] / len;
    }
  }
}

}  // namespace

Status smooth_surface(SurfaceMesh& mesh, const SmoothOptions& options, const ProgressCallback& progress) {
  if (options.method == SmoothMethod::kNone || options.iterations <= 0) return Status::Ok();
  if (mesh.node_classes.size() != mesh.points.size()) {
    return InvalidArgument("smooth_surface: the mesh has no node classes");
  }
  if (!(options.lambda > 0 && options.lambda < 1)) {
    return InvalidArgument("smooth_surface: lambda must be in (0, 1)");
  }
  if (options.method == SmoothMethod::kTaubin && !(options.mu < -options.lambda)) {
    return InvalidArgument("smooth_surface: Taubin needs mu < -lambda");
  }
  const Csr all = vertex_neighbors(mesh);
  const std::int64_t n = static_cast<std::int64_t>(mesh.points.size());
  // Admissible neighbours, compacted.
  Csr nb;
  nb.offsets.assign(static_cast<std::size_t>(n + 1), 0);
  nb.ids.reserve(all.ids.size());
  for (std::int64_t v = 0; v < n; ++v) {
    const NodeClass self = mesh.node_classes[v];
    for (std::int64_t e = all.offsets[v]; e < all.offsets[v + 1]; ++e) {
      const std::int32_t w = all.ids[e];
      if (admissible(self, mesh.node_classes[w])) nb.ids.push_back(w);
    }
    nb.offsets[v + 1] = static_cast<std::int64_t>(nb.ids.size());
  }

  std::vector<Vec3> next(mesh.points.size());
  const int threads = options.threads;
  auto step = [&](double factor) {
    const std::vector<Vec3>& cur = mesh.points;
    parallel_for_chunks(0, n, 8192, threads, [&](std::int64_t b, std::int64_t e, std::int64_t) {
      for (std::int64_t v = b; v < e; ++v) {
        const std::int64_t lo = nb.offsets[v], hi = nb.offsets[v + 1];
        const Vec3& p = cur[v];
        if (lo == hi) {
          next[v] = p;
          continue;
        }
        double sx = 0, sy = 0, sz = 0;
        for (std::int64_t k = lo; k < hi; ++k) {
          const Vec3& q = cur[nb.ids[k]];
          sx += q[0];
          sy += q[1];
          sz += q[2];
        }
        const double inv = 1.0 / static_cast<double>(hi - lo);
        next[v] = {p[0] + factor * (sx * inv - p[0]), p[1] + factor * (sy * inv - p[1]),
                   p[2] + factor * (sz * inv - p[2])};
      }
    });
    mesh.points.swap(next);
  };
  const std::map<Label, double> target = options.preserve_volume ? enclosed_volume_per_label(mesh)
                                                                 : std::map<Label, double>{};
  for (int it = 0; it < options.iterations; ++it) {
    step(options.lambda);
    if (options.method == SmoothMethod::kTaubin) step(options.mu);
    if (progress) progress(static_cast<double>(it + 1) / options.iterations);
  }
  if (options.preserve_volume) correct_volumes(mesh, target, options.volume_iterations);
  return Status::Ok();
}

}  // namespace labelmesh::core
