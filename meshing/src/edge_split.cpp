#include "labelmesh/meshing/edge_split.h"

#include <algorithm>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace labelmesh::meshing {
namespace {

struct EdgeRef {
  std::uint64_t key;  // (smaller vertex, larger vertex)
  std::int32_t tri;
  bool operator<(const EdgeRef& o) const { return key < o.key || (key == o.key && tri < o.tri); }
};

std::uint64_t edge_key(std::int32_t a, std::int32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

double length2(const Vec3& a, const Vec3& b) {
  const double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
  return x * x + y * y + z * z;
}

// Node class of a point inserted on an edge whose triangles are refs[b, e).
NodeClass split_class(const SurfaceMesh& mesh, const std::vector<EdgeRef>& refs, std::size_t b, std::size_t e,
                      std::int32_t u, std::int32_t v) {
  if (mesh.node_classes[u] == NodeClass::kFrozen && mesh.node_classes[v] == NodeClass::kFrozen) {
    return NodeClass::kFrozen;
  }
  bool background = false, several_pairs = e - b != 2;
  const LabelPair first = mesh.labels[refs[b].tri];
  for (std::size_t i = b; i < e; ++i) {
    const LabelPair& p = mesh.labels[refs[i].tri];
    background = background || p[0] == 0 || p[1] == 0;
    several_pairs = several_pairs || p != first;
  }
  if (several_pairs) return background ? NodeClass::kDomainJunction : NodeClass::kJunction;
  return background ? NodeClass::kDomain : NodeClass::kInterface;
}

// Checks shared by both entry points.
Status check_mesh(const SurfaceMesh& mesh, const char* who) {
  if (mesh.labels.size() != mesh.triangles.size()) {
    return InvalidArgument(std::string(who) + ": " + std::to_string(mesh.labels.size()) + " label pairs for " +
                           std::to_string(mesh.triangles.size()) + " triangles");
  }
  if (!mesh.node_classes.empty() && mesh.node_classes.size() != mesh.points.size()) {
    return InvalidArgument(std::string(who) + ": " + std::to_string(mesh.node_classes.size()) + " node classes for " +
                           std::to_string(mesh.points.size()) + " points");
  }
  const auto np = static_cast<std::int64_t>(mesh.points.size());
  for (const Triangle& t : mesh.triangles) {
    for (std::int32_t v : t) {
      if (v < 0 || v >= np) return InvalidArgument(std::string(who) + ": vertex id out of range");
    }
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      return InvalidArgument(std::string(who) + ": triangle with a repeated vertex");
    }
  }
  return Status::Ok();
}

// The edges of the mesh as sorted (edge, triangle) references.
void collect_refs(const SurfaceMesh& mesh, std::vector<EdgeRef>& refs) {
  refs.clear();
  refs.reserve(3 * mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Triangle& tr = mesh.triangles[t];
    for (int c = 0; c < 3; ++c) refs.push_back({edge_key(tr[c], tr[(c + 1) % 3]), static_cast<std::int32_t>(t)});
  }
  std::sort(refs.begin(), refs.end());
}

// Splits, in the order given, each chosen edge (first ref b of the edge in refs) whose triangles
// no earlier split of this call has touched; returns the number split.
StatusOr<std::int64_t> split_chosen(SurfaceMesh& mesh, const std::vector<EdgeRef>& refs,
                                    const std::vector<std::pair<double, std::size_t>>& chosen, std::vector<std::uint8_t>& touched) {
  constexpr auto kMaxId = static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max());
  const bool classes = !mesh.node_classes.empty();
  touched.assign(mesh.triangles.size(), 0);
  std::int64_t splits = 0;
  for (const auto& [priority, b] : chosen) {
    (void)priority;
    std::size_t e = b + 1;
    while (e < refs.size() && refs[e].key == refs[b].key) ++e;
    bool free = true;
    for (std::size_t i = b; i < e && free; ++i) free = !touched[refs[i].tri];
    if (!free) continue;
    if (mesh.points.size() + 1 > kMaxId || mesh.triangles.size() + (e - b) > kMaxId) {
      return InvalidInput("edge split: more than 2^31 - 1 points or triangles");
    }
    const auto u = static_cast<std::int32_t>(refs[b].key >> 32), v = static_cast<std::int32_t>(refs[b].key & 0xffffffffu);
    const auto m = static_cast<std::int32_t>(mesh.points.size());
    const Vec3 pu = mesh.points[u], pv = mesh.points[v];
    mesh.points.push_back({(pu[0] + pv[0]) / 2, (pu[1] + pv[1]) / 2, (pu[2] + pv[2]) / 2});
    if (classes) mesh.node_classes.push_back(split_class(mesh, refs, b, e, u, v));
    for (std::size_t i = b; i < e; ++i) {
      const std::int32_t t = refs[i].tri;
      touched[t] = 1;
      const Triangle tr = mesh.triangles[t];
      int c = 0;
      while (!((tr[c] == u && tr[(c + 1) % 3] == v) || (tr[c] == v && tr[(c + 1) % 3] == u))) ++c;
      const std::int32_t x = tr[c], y = tr[(c + 1) % 3], z = tr[(c + 2) % 3];
      mesh.triangles[t] = {x, m, z};
      mesh.triangles.push_back({m, y, z});
      mesh.labels.push_back(mesh.labels[t]);
    }
    ++splits;
  }
  return splits;
}

}  // namespace

StatusOr<EdgeSplitReport> split_long_edges(SurfaceMesh& mesh, const EdgeSplitOptions& options) {
  if (Status st = check_mesh(mesh, "split_long_edges"); !st.ok()) return st;
  if (!(options.long_factor > 1)) return InvalidArgument("split_long_edges: long_factor must be > 1");
  if (!(options.sizing.edge_length >= 0)) return InvalidArgument("split_long_edges: edge_length must be >= 0");
  for (const auto& [l, v] : options.sizing.per_label) {
    if (!(v > 0)) return InvalidArgument("split_long_edges: edge length of label " + std::to_string(l) + " must be > 0");
  }
  EdgeSplitReport report;
  if (!options.sizing.enabled()) return report;

  std::vector<EdgeRef> refs;
  std::vector<std::pair<double, std::size_t>> longs;  // (length^2, first ref of the edge)
  std::vector<std::uint8_t> touched;
  auto collect = [&](const std::vector<double>& size) {
    collect_refs(mesh, refs);
    longs.clear();
    for (std::size_t b = 0; b < refs.size();) {
      std::size_t e = b + 1;
      while (e < refs.size() && refs[e].key == refs[b].key) ++e;
      const auto u = static_cast<std::int32_t>(refs[b].key >> 32), v = static_cast<std::int32_t>(refs[b].key & 0xffffffffu);
      const double target = edge_target(size[u], size[v]) * options.long_factor;
      const double l2 = length2(mesh.points[u], mesh.points[v]);
      if (target > 0 && l2 > target * target) longs.push_back({l2, b});
      b = e;
    }
  };

  for (int round = 0; round < options.max_rounds; ++round) {
    const std::vector<double> size = point_edge_lengths(mesh, options.sizing);
    collect(size);
    if (longs.empty()) break;
    ++report.rounds;
    // Longest first; ties by position in the sorted edge list, so the result is deterministic.
    std::sort(longs.begin(), longs.end(), [](const auto& x, const auto& y) {
      return x.first > y.first || (x.first == y.first && x.second < y.second);
    });
    auto splits = split_chosen(mesh, refs, longs, touched);
    if (!splits.ok()) return splits.status();
    report.splits += *splits;
    if (*splits == 0) break;
  }
  collect(point_edge_lengths(mesh, options.sizing));
  report.long_edges_left = static_cast<std::int64_t>(longs.size());
  return report;
}

StatusOr<std::int64_t> split_edges(SurfaceMesh& mesh, const std::vector<std::array<std::int32_t, 2>>& edges) {
  if (Status st = check_mesh(mesh, "split_edges"); !st.ok()) return st;
  std::vector<std::uint64_t> wanted;
  wanted.reserve(edges.size());
  for (const auto& [a, b] : edges) {
    if (a == b) return InvalidArgument("split_edges: an edge with equal end points");
    wanted.push_back(edge_key(a, b));
  }
  std::sort(wanted.begin(), wanted.end());
  wanted.erase(std::unique(wanted.begin(), wanted.end()), wanted.end());
  std::vector<EdgeRef> refs;
  std::vector<std::pair<double, std::size_t>> chosen;
  std::vector<std::uint8_t> touched;
  std::int64_t total = 0;
  // Each round splits the listed edges whose triangles are still untouched; a listed edge stays
  // an edge until it is split itself, so the rounds end with every listed edge split.
  while (true) {
    collect_refs(mesh, refs);
    chosen.clear();
    for (std::size_t b = 0; b < refs.size();) {
      std::size_t e = b + 1;
      while (e < refs.size() && refs[e].key == refs[b].key) ++e;
      if (std::binary_search(wanted.begin(), wanted.end(), refs[b].key)) chosen.push_back({0.0, b});
      b = e;
    }
    if (chosen.empty()) break;
    auto splits = split_chosen(mesh, refs, chosen, touched);
    if (!splits.ok()) return splits.status();
    total += *splits;
    if (*splits == 0) break;
  }
  return total;
}

}  // namespace labelmesh::meshing
