// Measures and adjacency of a labelled surface. Volumes use the divergence theorem about a
// reference point near the surface (its bounding-box centre), which keeps round-off small for
// images far from the origin.
#include "labelmesh/core/mesh_measures.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "labelmesh/core/parallel.h"

namespace labelmesh::core {

namespace {

Vec3 bbox_centre(const std::vector<Vec3>& points) {
  if (points.empty()) return {0, 0, 0};
  Vec3 lo = points[0], hi = points[0];
  for (const auto& p : points) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }
  return {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2};
}

}  // namespace

std::map<Label, double> enclosed_volume_per_label(const SurfaceMesh& mesh) {
  const Vec3 c = bbox_centre(mesh.points);
  std::map<Label, double> volume;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3& p = mesh.points[tri[0]];
    const Vec3& q = mesh.points[tri[1]];
    const Vec3& r = mesh.points[tri[2]];
    const double ax = p[0] - c[0], ay = p[1] - c[1], az = p[2] - c[2];
    const double bx = q[0] - c[0], by = q[1] - c[1], bz = q[2] - c[2];
    const double cx = r[0] - c[0], cy = r[1] - c[1], cz = r[2] - c[2];
    const double v = (ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)) / 6.0;
    const LabelPair& lp = mesh.labels[t];
    if (lp[0] != 0) volume[lp[0]] += v;
    if (lp[1] != 0) volume[lp[1]] -= v;
  }
  return volume;
}

namespace {

// One more open edge of label_of(entry) for each run of equal entries of odd length in the
// sorted `entries` (an edge a label's triangles hold an odd number of times).
template <class Entry, class LabelOf>
void count_odd_runs(const std::vector<Entry>& entries, LabelOf&& label_of, std::map<Label, std::int64_t>& open) {
  for (std::size_t i = 0; i < entries.size();) {
    std::size_t j = i + 1;
    while (j < entries.size() && entries[j] == entries[i]) ++j;
    if ((j - i) % 2 == 1) ++open[label_of(entries[i])];
    i = j;
  }
}

// open_edges_per_label for any vertex ids: every (label, edge) of every triangle, sorted.
std::map<Label, std::int64_t> open_edges_by_sorting(const SurfaceMesh& mesh) {
  struct Entry {
    Label label;
    std::int32_t a, b;
    bool operator<(const Entry& o) const {
      if (label != o.label) return label < o.label;
      if (a != o.a) return a < o.a;
      return b < o.b;
    }
    bool operator==(const Entry& o) const { return label == o.label && a == o.a && b == o.b; }
  };
  std::vector<Entry> entries;
  entries.reserve(mesh.triangles.size() * 6);
  std::map<Label, std::int64_t> open;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    for (Label l : mesh.labels[t]) {
      if (l == 0) continue;
      open[l];  // list every label
      for (int e = 0; e < 3; ++e) {
        std::int32_t a = tri[e], b = tri[(e + 1) % 3];
        if (a > b) std::swap(a, b);
        entries.push_back({l, a, b});
      }
    }
  }
  std::sort(entries.begin(), entries.end());
  count_odd_runs(entries, [](const Entry& e) { return e.label; }, open);
  return open;
}

}  // namespace

// Vertex by vertex: the edges (a, b) with a < b are counted in a's star, which holds every
// triangle on them, so only one star's entries are sorted at a time (the sort of all 6 entries
// per triangle took seconds on atlas-sized surfaces).
std::map<Label, std::int64_t> open_edges_per_label(const SurfaceMesh& mesh) {
  const auto np = static_cast<std::int64_t>(mesh.points.size());
  for (const Triangle& t : mesh.triangles) {
    for (std::int32_t v : t) {
      if (v < 0 || v >= np) return open_edges_by_sorting(mesh);
    }
  }
  std::map<Label, std::int64_t> open;
  {
    std::set<Label> labels;
    for (const LabelPair& lp : mesh.labels)
      for (Label l : lp)
        if (l != 0) labels.insert(l);
    for (Label l : labels) open[l] = 0;
  }
  const Csr stars = vertex_triangles(mesh);
  constexpr std::int64_t kChunk = 1 << 14;
  std::vector<std::map<Label, std::int64_t>> found(static_cast<std::size_t>((np + kChunk - 1) / kChunk));
  parallel_for_chunks(0, np, kChunk, 0, [&](std::int64_t v0, std::int64_t v1, std::int64_t c) {
    std::vector<std::pair<std::int32_t, Label>> entries;  // (b, label) for edges (a, b), a < b
    std::map<Label, std::int64_t>& out = found[static_cast<std::size_t>(c)];
    for (std::int64_t a = v0; a < v1; ++a) {
      entries.clear();
      std::int32_t previous = -1;
      for (std::int64_t k = stars.offsets[a]; k < stars.offsets[a + 1]; ++k) {
        const std::int32_t t = stars.ids[k];
        if (t == previous) continue;  // a triangle with a repeated corner is listed per corner
        previous = t;
        const Triangle& tri = mesh.triangles[t];
        for (int e = 0; e < 3; ++e) {
          const std::int32_t u = std::min(tri[e], tri[(e + 1) % 3]), w = std::max(tri[e], tri[(e + 1) % 3]);
          if (u != a) continue;
          for (Label l : mesh.labels[t])
            if (l != 0) entries.push_back({w, l});
        }
      }
      std::sort(entries.begin(), entries.end());
      count_odd_runs(entries, [](const std::pair<std::int32_t, Label>& e) { return e.second; }, out);
    }
  });
  for (const auto& f : found)
    for (const auto& [l, n] : f) open[l] += n;
  return open;
}

std::map<LabelPair, std::int64_t> triangles_per_label_pair(const SurfaceMesh& mesh) {
  std::map<LabelPair, std::int64_t> count;
  for (const auto& lp : mesh.labels) ++count[lp];
  return count;
}

Csr vertex_triangles(const SurfaceMesh& mesh) {
  // A counting sort of the triangle corners by vertex; filled in triangle order, so every row is
  // ascending (a triangle with a repeated vertex appears once per corner).
  const std::size_t n = mesh.points.size();
  Csr csr;
  csr.offsets.assign(n + 1, 0);
  for (const auto& tri : mesh.triangles)
    for (std::int32_t v : tri) ++csr.offsets[v + 1];
  for (std::size_t i = 0; i < n; ++i) csr.offsets[i + 1] += csr.offsets[i];
  csr.ids.resize(static_cast<std::size_t>(csr.offsets[n]));
  std::vector<std::int64_t> fill(csr.offsets.begin(), csr.offsets.end() - 1);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::int32_t v : mesh.triangles[t]) csr.ids[fill[v]++] = static_cast<std::int32_t>(t);
  return csr;
}

Csr vertex_neighbors(const SurfaceMesh& mesh) { return vertex_neighbors(mesh, vertex_triangles(mesh)); }

Csr vertex_neighbors(const SurfaceMesh& mesh, const Csr& tris) {
  // The neighbours of v are the other two corners of each of its triangles (v itself, for a
  // triangle that holds v twice), sorted and made unique. Two parallel passes over fixed chunks
  // of vertices: one counts each row, one fills it, so no edge list is ever stored.
  const std::int64_t n = static_cast<std::int64_t>(mesh.points.size());
  Csr csr;
  csr.offsets.assign(static_cast<std::size_t>(n + 1), 0);
  constexpr std::int64_t kChunk = 16384;
  auto row = [&](std::int64_t v, std::vector<std::int32_t>& out) {
    out.clear();
    for (std::int64_t k = tris.offsets[v]; k < tris.offsets[v + 1]; ++k) {
      const auto& t = mesh.triangles[tris.ids[k]];
      for (int c = 0; c < 3; ++c)
        if (t[c] == v) {
          out.push_back(t[(c + 1) % 3]);
          out.push_back(t[(c + 2) % 3]);
        }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  };
  parallel_for_chunks(0, n, kChunk, 0, [&](std::int64_t b, std::int64_t e, std::int64_t) {
    std::vector<std::int32_t> out;
    for (std::int64_t v = b; v < e; ++v) {
      row(v, out);
      csr.offsets[v + 1] = static_cast<std::int64_t>(out.size());
    }
  });
  for (std::int64_t i = 0; i < n; ++i) csr.offsets[i + 1] += csr.offsets[i];
  csr.ids.resize(static_cast<std::size_t>(csr.offsets[n]));
  parallel_for_chunks(0, n, kChunk, 0, [&](std::int64_t b, std::int64_t e, std::int64_t) {
    std::vector<std::int32_t> out;
    for (std::int64_t v = b; v < e; ++v) {
      row(v, out);
      std::copy(out.begin(), out.end(), csr.ids.begin() + csr.offsets[v]);
    }
  });
  return csr;
}

std::vector<Label> surface_labels(const SurfaceMesh& mesh) {
  std::set<Label> labels;
  for (const auto& lp : mesh.labels) {
    if (lp[0] != 0) labels.insert(lp[0]);
    if (lp[1] != 0) labels.insert(lp[1]);
  }
  return {labels.begin(), labels.end()};
}

std::array<std::int64_t, 5> node_class_counts(const SurfaceMesh& mesh) {
  std::array<std::int64_t, 5> counts{0, 0, 0, 0, 0};
  for (NodeClass c : mesh.node_classes) ++counts[static_cast<int>(c)];
  return counts;
}

}  // namespace labelmesh::core
