// Connected components for the agreement report: the input's voxel components per label
// (breadth-first search, 6- or 26-connectivity, in scan order so the list is deterministic), each
// with the number of its voxel centres that the mesh region of the same label contains; and the
// connected pieces of each label's surface (union-find over its triangles, across edges that
// exactly two of them share).
#include <algorithm>
#include <numeric>
#include <vector>

#include "agreement_internal.h"

namespace labelmesh::meshing::detail {

std::vector<VoxelComponent> voxel_components(const LabelVolume& v, const std::vector<Label>& mesh_labels,
                                             int connectivity) {
  std::vector<std::array<std::int64_t, 3>> offsets;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int n = std::abs(dx) + std::abs(dy) + std::abs(dz);
        if (n == 0 || (connectivity == 6 && n != 1)) continue;
        offsets.push_back({dx, dy, dz});
      }
  const std::int64_t nx = v.dims[0], ny = v.dims[1], nz = v.dims[2];
  std::vector<std::uint8_t> done(v.voxel_count(), 0);
  std::vector<std::int64_t> queue;
  std::vector<VoxelComponent> out;
  for (std::int64_t k = 0; k < nz; ++k)
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i) {
        const std::size_t start = v.index(i, j, k);
        const Label l = v.labels[start];
        if (l == 0 || done[start]) continue;
        VoxelComponent c;
        c.label = l;
        c.lo = {i, j, k};
        c.hi = {i, j, k};
        queue.clear();
        queue.push_back(static_cast<std::int64_t>(start));
        done[start] = 1;
        for (std::size_t head = 0; head < queue.size(); ++head) {
          const std::int64_t id = queue[head];
          const std::int64_t x = id % nx, y = (id / nx) % ny, z = id / (nx * ny);
          ++c.voxels;
          if (mesh_labels[static_cast<std::size_t>(id)] == l) ++c.hit;
          c.index_sum[0] += static_cast<double>(x);
          c.index_sum[1] += static_cast<double>(y);
          c.index_sum[2] += static_cast<double>(z);
          const std::int64_t p[3] = {x, y, z};
          for (int a = 0; a < 3; ++a) {
            c.lo[a] = std::min(c.lo[a], p[a]);
            c.hi[a] = std::max(c.hi[a], p[a]);
          }
          for (const auto& o : offsets) {
            const std::int64_t X = x + o[0], Y = y + o[1], Z = z + o[2];
            if (X < 0 || Y < 0 || Z < 0 || X >= nx || Y >= ny || Z >= nz) continue;
            const std::size_t n = v.index(X, Y, Z);
            if (done[n] || v.labels[n] != l) continue;
            done[n] = 1;
            queue.push_back(static_cast<std::int64_t>(n));
          }
        }
        out.push_back(c);
      }
  return out;
}

std::map<Label, std::int64_t> surface_components(const SurfaceMesh& s) {
  std::map<Label, std::vector<std::int32_t>> by_label;  // triangles of each label
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const LabelPair& lp = s.labels[t];
    if (lp[0] != 0) by_label[lp[0]].push_back(static_cast<std::int32_t>(t));
    if (lp[1] != 0 && lp[1] != lp[0]) by_label[lp[1]].push_back(static_cast<std::int32_t>(t));
  }
  std::map<Label, std::int64_t> out;
  struct EdgeRef {
    std::int32_t a, b, local;
    bool operator<(const EdgeRef& o) const { return a != o.a ? a < o.a : (b != o.b ? b < o.b : local < o.local); }
  };
  for (const auto& [l, tris] : by_label) {
    // Triangles of the label are joined across edges that exactly two of them share: where
    // pieces touch along an edge (four triangles) or at a vertex they stay apart, as voxels that
    // are not 6-connected do.
    std::vector<EdgeRef> edges;
    edges.reserve(tris.size() * 3);
    for (std::size_t i = 0; i < tris.size(); ++i) {
      const Triangle& tri = s.triangles[static_cast<std::size_t>(tris[i])];
      for (int k = 0; k < 3; ++k) {
        const std::int32_t a = tri[k], b = tri[(k + 1) % 3];
        edges.push_back({std::min(a, b), std::max(a, b), static_cast<std::int32_t>(i)});
      }
    }
    std::sort(edges.begin(), edges.end());
    std::vector<std::int32_t> parent(tris.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](std::int32_t x) {
      while (parent[static_cast<std::size_t>(x)] != x) {
        parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
        x = parent[static_cast<std::size_t>(x)];
      }
      return x;
    };
    for (std::size_t i = 0; i < edges.size();) {
      std::size_t j = i + 1;
      while (j < edges.size() && edges[j].a == edges[i].a && edges[j].b == edges[i].b) ++j;
      if (j - i == 2) {
        const std::int32_t x = find(edges[i].local), y = find(edges[i + 1].local);
        if (x != y) parent[static_cast<std::size_t>(std::max(x, y))] = std::min(x, y);
      }
      i = j;
    }
    std::int64_t n = 0;
    for (std::size_t i = 0; i < tris.size(); ++i) {
      if (find(static_cast<std::int32_t>(i)) == static_cast<std::int32_t>(i)) ++n;
    }
    out[l] = n;
  }
  return out;
}

}  // namespace labelmesh::meshing::detail
