// Per-piece volume correction (see the header). To first order, moving node v (between pieces P
// behind and Q in front) by d along its unit normal changes V_P by w_v d and V_Q by -w_v d, with
// w_v = |area vector of v's triangles| / 3. With d = c_P - c_Q this is a weighted graph Laplacian
// in the pieces: (A c)_P = sum_Q W_PQ (c_P - c_Q), W_PQ = sum of w_v over the nodes between P and
// Q. A is assembled once per round (one pass over the nodes, then a sort of the piece pairs), so
// each conjugate-gradient iteration costs O(pieces + touching pairs), not O(nodes).
// Background pieces are held at c = 0; pieces that touch no background through movable nodes are
// still determined through their neighbours, and a tiny diagonal shift keeps A definite where a
// group of pieces has no movable contact with any fixed piece.
// The solver is a hand-written Jacobi-preconditioned CG on the assembled sparse matrix: core/ uses
// the standard library only, and the system is small (one unknown per piece).
#include "labelmesh/core/volume_correction.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/parallel.h"

namespace labelmesh::core {

namespace {

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

Vec3 bbox_centre(const SurfaceMesh& mesh) {
  if (mesh.points.empty()) return {0, 0, 0};
  Vec3 lo = mesh.points[0], hi = mesh.points[0];
  for (const auto& p : mesh.points)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  return {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2};
}

}  // namespace

namespace {

// piece_volumes with the per-triangle volumes computed in parallel into `six` (a reused buffer),
// then summed in triangle order (the same sums for any thread count).
void piece_volumes_into(const SurfaceMesh& mesh, const SideComponents& pieces, int threads,
                        std::vector<double>& six, std::vector<double>& vol) {
  const std::int64_t nt = static_cast<std::int64_t>(mesh.triangles.size());
  vol.assign(static_cast<std::size_t>(pieces.count()), 0.0);
  six.resize(static_cast<std::size_t>(nt));
  const Vec3 c = bbox_centre(mesh);  // relative to a nearby point, for accuracy
  parallel_for_chunks(0, nt, 65536, threads, [&](std::int64_t b, std::int64_t e, std::int64_t) {
    for (std::int64_t t = b; t < e; ++t) {
      const auto& v = mesh.triangles[t];
      six[t] = dot(sub(mesh.points[v[0]], c), cross(sub(mesh.points[v[1]], c), sub(mesh.points[v[2]], c))) / 6.0;
    }
  });
  for (std::int64_t t = 0; t < nt; ++t) {
    vol[pieces.piece_of_side[2 * t]] += six[t];
    vol[pieces.piece_of_side[2 * t + 1]] -= six[t];
  }
}

}  // namespace

std::vector<double> piece_volumes(const SurfaceMesh& mesh, const SideComponents& pieces) {
  std::vector<double> six, vol;
  piece_volumes_into(mesh, pieces, 0, six, vol);
  return vol;
}

double correct_piece_volumes(SurfaceMesh& mesh, const SideComponents& pieces,
                             const std::vector<double>& target,
                             const VolumeCorrectionOptions& options) {
  return correct_piece_volumes(mesh, pieces, target, vertex_triangles(mesh), options);
}

double correct_piece_volumes(SurfaceMesh& mesh, const SideComponents& pieces,
                             const std::vector<double>& target, const Csr& tris,
                             const VolumeCorrectionOptions& options) {
  const std::int64_t n = static_cast<std::int64_t>(mesh.points.size());
  const std::int32_t np = pieces.count();
  auto worst_error = [&](const std::vector<double>& have) {
    double worst = 0;
    for (std::int32_t p = 0; p < np; ++p) {
      if (pieces.piece_label[p] == 0 || target[p] == 0) continue;
      worst = std::max(worst, std::abs(have[p] - target[p]) / std::abs(target[p]));
    }
    return worst;
  };
  if (np == 0 || n == 0) return 0.0;
  std::vector<double> six, have;
  piece_volumes_into(mesh, pieces, options.threads, six, have);
  double worst = worst_error(have);
  if (!(options.rounds > 0 && worst > options.tolerance)) return worst;  // nothing to correct
  constexpr std::int64_t kChunk = 16384;
  // The two pieces of each node, from its triangles; -1 when they disagree (junctions) or the
  // node is not a domain or interface node.
  std::vector<std::int32_t> piece_a(n, -1), piece_b(n, -1);
  parallel_for_chunks(0, n, kChunk, options.threads, [&](std::int64_t b, std::int64_t e, std::int64_t) {
    for (std::int64_t v = b; v < e; ++v) {
      const NodeClass c = mesh.node_classes.empty() ? NodeClass::kDomain : mesh.node_classes[v];
      if (c != NodeClass::kDomain && c != NodeClass::kInterface) continue;
      std::int32_t pa = -1, pb = -1;
      bool same = true;
      for (std::int64_t k = tris.offsets[v]; k < tris.offsets[v + 1] && same; ++k) {
        const std::int64_t t = tris.ids[k];
        const std::int32_t a = pieces.piece_of_side[2 * t], b2 = pieces.piece_of_side[2 * t + 1];
        if (pa < 0) {
          pa = a;
          pb = b2;
        } else if (pa != a || pb != b2) {
          same = false;
        }
      }
      if (same && pa >= 0) {
        piece_a[v] = pa;
        piece_b[v] = pb;
      }
    }
  });
  double edge_sum = 0;  // serial: a sum in chunks would change the cap in its last bits
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const Vec3 d = sub(mesh.points[t[k]], mesh.points[t[(k + 1) % 3]]);
      edge_sum += std::sqrt(dot(d, d));
    }
  const double cap = options.max_step_edges * edge_sum /
                     static_cast<double>(std::max<std::size_t>(1, 3 * mesh.triangles.size()));
  std::vector<char> fixed(np, 0);
  for (std::int32_t p = 0; p < np; ++p) fixed[p] = pieces.piece_label[p] == 0;

  // The graph of touching pieces is the same every round: the distinct pairs (a, b), a < b, of
  // the movable nodes, in key order a * np + b. Only the weights change. The nodes are sorted by
  // pair once (std::sort on the key alone, as the assembly always did, so each pair's weights are
  // summed in the same order as before); a round re-sorts only if a node's weight is zero, which
  // drops it from its pair as it always did.
  struct Entry { std::int32_t a, b; double w; };
  std::vector<Entry> edges;
  std::vector<std::pair<std::int64_t, std::int32_t>> by_pair;  // (key, node), sorted by key
  std::vector<std::int32_t> ends;                               // by_pair index where each pair ends
  auto sort_pairs = [&](const std::vector<double>* weights) {
    by_pair.clear();
    for (std::int64_t v = 0; v < n; ++v) {
      if (piece_a[v] < 0 || (weights && (*weights)[v] == 0)) continue;
      const std::int32_t a = std::min(piece_a[v], piece_b[v]), b = std::max(piece_a[v], piece_b[v]);
      if (a != b) by_pair.emplace_back(std::int64_t{a} * np + b, static_cast<std::int32_t>(v));
    }
    std::sort(by_pair.begin(), by_pair.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    edges.clear();
    ends.clear();
    for (std::size_t i = 0; i < by_pair.size(); ++i) {
      if (i == 0 || by_pair[i].first != by_pair[i - 1].first)
        edges.push_back({static_cast<std::int32_t>(by_pair[i].first / np),
                         static_cast<std::int32_t>(by_pair[i].first % np), 0.0});
      if (i + 1 == by_pair.size() || by_pair[i + 1].first != by_pair[i].first) ends.push_back(static_cast<std::int32_t>(i + 1));
    }
  };
  sort_pairs(nullptr);
  bool all_weighted = true;  // every node of by_pair had a non-zero weight in the last round

  std::vector<Vec3> area(n);
  std::vector<double> w(n);
  for (int round = 0; round < options.rounds && worst > options.tolerance; ++round) {
    // Each movable node's area vector (its triangles' in ascending order) and weight.
    parallel_for_chunks(0, n, kChunk, options.threads, [&](std::int64_t b, std::int64_t e, std::int64_t) {
      for (std::int64_t v = b; v < e; ++v) {
        w[v] = 0;
        if (piece_a[v] < 0) continue;
        Vec3 sum{0, 0, 0};
        for (std::int64_t k = tris.offsets[v]; k < tris.offsets[v + 1]; ++k) {
          const auto& t = mesh.triangles[tris.ids[k]];
          const Vec3 c = cross(sub(mesh.points[t[1]], mesh.points[t[0]]), sub(mesh.points[t[2]], mesh.points[t[0]]));
          for (int a = 0; a < 3; ++a) sum[a] += c[a] / 2;
        }
        area[v] = sum;
        w[v] = std::sqrt(dot(sum, sum)) / 3;
      }
    });
    // Assemble W_PQ over touching pieces.
    bool zero = false;
    for (const auto& [key, v] : by_pair) zero = zero || w[v] == 0;
    if (zero || !all_weighted) sort_pairs(&w);
    all_weighted = !zero;
    for (std::size_t e = 0, i = 0; e < edges.size(); ++e) {
      double sum = 0;
      for (; i < static_cast<std::size_t>(ends[e]); ++i) sum += w[by_pair[i].second];
      edges[e].w = sum;
    }
    std::vector<double> diag(np, 0.0);
    for (const auto& e : edges) {
      diag[e.a] += e.w;
      diag[e.b] += e.w;
    }
    double max_diag = 0;
    for (double d : diag) max_diag = std::max(max_diag, d);
    const double shift = 1e-12 * std::max(max_diag, 1e-300);
    // y = A x on the free pieces (fixed pieces have x = 0 and y = 0).
    auto apply = [&](const std::vector<double>& x, std::vector<double>& y) {
      for (std::int32_t p = 0; p < np; ++p) y[p] = fixed[p] ? 0.0 : (diag[p] + shift) * x[p];
      for (const auto& e : edges) {
        if (!fixed[e.a]) y[e.a] -= e.w * x[e.b];
        if (!fixed[e.b]) y[e.b] -= e.w * x[e.a];
      }
    };
    std::vector<double> rhs(np, 0.0);
    for (std::int32_t p = 0; p < np; ++p) rhs[p] = fixed[p] ? 0.0 : target[p] - have[p];
    std::vector<double> x(np, 0.0), r = rhs, z(np), p(np), ap(np);
    auto precondition = [&](const std::vector<double>& in, std::vector<double>& out) {
      for (std::int32_t i = 0; i < np; ++i) out[i] = fixed[i] ? 0.0 : in[i] / (diag[i] + shift);
    };
    precondition(r, z);
    p = z;
    double rz = 0, rr0 = 0;
    for (std::int32_t i = 0; i < np; ++i) {
      rz += r[i] * z[i];
      rr0 += r[i] * r[i];
    }
    for (int it = 0; it < 10 * np + 50; ++it) {
      double rr = 0;
      for (double e : r) rr += e * e;
      if (!(rr > 1e-28 * rr0)) break;
      apply(p, ap);
      double pap = 0;
      for (std::int32_t i = 0; i < np; ++i) pap += p[i] * ap[i];
      if (!(pap > 0)) break;
      const double alpha = rz / pap;
      for (std::int32_t i = 0; i < np; ++i) {
        x[i] += alpha * p[i];
        r[i] -= alpha * ap[i];
      }
      precondition(r, z);
      double rz_new = 0;
      for (std::int32_t i = 0; i < np; ++i) rz_new += r[i] * z[i];
      const double beta = rz_new / rz;
      rz = rz_new;
      for (std::int32_t i = 0; i < np; ++i) p[i] = z[i] + beta * p[i];
    }
    parallel_for_chunks(0, n, kChunk, options.threads, [&](std::int64_t b, std::int64_t e, std::int64_t) {
      for (std::int64_t v = b; v < e; ++v) {
        if (w[v] == 0) continue;
        const double d = std::clamp(x[piece_a[v]] - x[piece_b[v]], -cap, cap);
        const double len = 3 * w[v];
        for (int a = 0; a < 3; ++a) mesh.points[v][a] += d * area[v][a] / len;
      }
    });
    piece_volumes_into(mesh, pieces, options.threads, six, have);
    worst = worst_error(have);
  }
  return worst;
}

}  // namespace labelmesh::core
