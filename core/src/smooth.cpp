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
// The admissible neighbour lists are built once; each step is a Jacobi update (read old, write new
// into a reused buffer), so the result does not depend on the thread count.
#include "labelmesh/core/smooth.h"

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
  for (int it = 0; it < options.iterations; ++it) {
    step(options.lambda);
    if (options.method == SmoothMethod::kTaubin) step(options.mu);
    if (progress) progress(static_cast<double>(it + 1) / options.iterations);
  }
  return Status::Ok();
}

}  // namespace labelmesh::core
