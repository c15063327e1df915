// Surface extraction after Reitinger, Bornik and Beichel, "Constructing Smooth Non-Manifold Meshes
// of Multi-Labeled Volumetric Datasets", WSCG 2005, section 3.
//
// A cell is the 2x2x2 block of voxels (i..i+1, j..j+1, k..k+1); the image is padded with one layer
// of background, so cells run from -1 to dims-1 along each axis and labels on the image border get
// closed regions.
//
// Pass 1 (Algorithm 1) scans all cells, slab by slab (one slab = one k), in parallel, and lists
// the non-homogeneous ones per slab.
// Pass 2 (Algorithm 2, "simplex generation") visits the listed cells in slab order. Each cell is
// split into 8 sub-cells at its mid-point, face mid-points and edge mid-points; for each of the 12
// interfaces between two sub-cells whose voxels carry different labels, two triangles are emitted.
// Those interfaces are the quarters of the voxel faces between differently labelled voxels, so the
// surface is exactly the boundary of each label's union of voxels: the enclosed volume of a label
// equals its voxel count times the voxel volume.
//
// Positions are kept in doubled index coordinates (integers: 2 * index, voxel centres even), so a
// vertex is found again exactly. Vertices are unique: three planes of vertex ids (for doubled z =
// 2k, 2k+1, 2k+2) are kept in a ring and reused, so memory beyond the volume grows with a slice and
// with the surface, not with the voxel count.
//
// Node classes (section 3.2.2) follow from the voxels around a vertex: a voxel-face centre (the
// paper's border-point) touches 2 voxels, a voxel-edge mid-point (2D centre-point) 4, a voxel corner
// (3D centre-point) 8. With S the set of distinct labels there: |S| = 2 gives domain (if 0 is in S)
// or interface, |S| >= 3 gives domain-junction (if 0 is in S) or junction. This is the paper's
// table, evaluated per vertex. A vertex is frozen when some label's voxels around it are not
// face-connected among themselves (a region pinched through an edge or corner), or when the
// triangles around it do not form one edge-connected fan (two regions touching only at that
// vertex): the 26-connected contacts of section 4.
#include "labelmesh/core/extract_surface.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <string>

#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/parallel.h"

namespace labelmesh::core {

namespace {

// connected8[mask]: the voxels in `mask` (bit = dx + 2 dy + 4 dz of a 2x2x2 block) form one
// face-connected set.
struct ConnectivityTable {
  std::array<bool, 256> connected{};
  ConnectivityTable() {
    for (int mask = 1; mask < 256; ++mask) {
      int first = 0;
      while (!(mask & (1 << first))) ++first;
      int reached = 1 << first, frontier = reached;
      while (frontier) {
        int next = 0;
        for (int b = 0; b < 8; ++b) {
          if (!(frontier & (1 << b))) continue;
          for (int axis = 0; axis < 3; ++axis) {
            const int n = b ^ (1 << axis);
            if ((mask & (1 << n)) && !(reached & (1 << n))) next |= 1 << n;
          }
        }
        reached |= next;
        frontier = next;
      }
      connected[mask] = reached == mask;
    }
  }
};

const ConnectivityTable& connectivity() {
  static const ConnectivityTable table;
  return table;
}

class Extractor {
 public:
  Extractor(const LabelVolume& v, SurfaceMesh& out) : v_(v), out_(out) {
    nx_ = v.dims[0];
    ny_ = v.dims[1];
    nz_ = v.dims[2];
    // Doubled coordinates of vertices run from -2 to 2*dims; shift by 2.
    pw_ = 2 * nx_ + 3;
    ph_ = 2 * ny_ + 3;
    for (auto& plane : planes_) plane.assign(static_cast<std::size_t>(pw_ * ph_), -1);
  }

  Label at(std::int64_t i, std::int64_t j, std::int64_t k) const { return v_.at(i, j, k); }

  // Algorithm 1 for one slab: the non-homogeneous cells (i, j) of cell layer k, as i + 1 + (j + 1) * (nx + 1).
  void scan_slab(std::int64_t k, std::vector<std::int32_t>& cells) const {
    cells.clear();
    const bool k_inside = k >= 0 && k + 1 < nz_;
    for (std::int64_t j = -1; j < ny_; ++j) {
      const bool j_inside = j >= 0 && j + 1 < ny_;
      for (std::int64_t i = -1; i < nx_; ++i) {
        bool mixed;
        if (k_inside && j_inside && i >= 0 && i + 1 < nx_) {
          const Label* p = &v_.labels[v_.index(i, j, k)];
          const std::int64_t sy = nx_, sz = nx_ * ny_;
          const Label l = p[0];
          mixed = p[1] != l || p[sy] != l || p[sy + 1] != l || p[sz] != l || p[sz + 1] != l ||
                  p[sz + sy] != l || p[sz + sy + 1] != l;
        } else {
          const Label l = at(i, j, k);
          mixed = at(i + 1, j, k) != l || at(i, j + 1, k) != l || at(i + 1, j + 1, k) != l ||
                  at(i, j, k + 1) != l || at(i + 1, j, k + 1) != l || at(i, j + 1, k + 1) != l ||
                  at(i + 1, j + 1, k + 1) != l;
        }
        if (mixed) cells.push_back(static_cast<std::int32_t>((i + 1) + (j + 1) * (nx_ + 1)));
      }
    }
  }

  // Clears the vertex-id plane that will next hold doubled z = z2.
  void recycle_plane(std::int64_t z2) {
    const int slot = static_cast<int>(((z2 % 3) + 3) % 3);
    for (std::int64_t idx : touched_[slot]) planes_[slot][idx] = -1;
    touched_[slot].clear();
  }

  // Algorithm 2 for one cell.
  void generate(std::int64_t i, std::int64_t j, std::int64_t k) {
    Label l[2][2][2];  // [dz][dy][dx]
    for (int dz = 0; dz < 2; ++dz)
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) l[dz][dy][dx] = at(i + dx, j + dy, k + dz);
    const std::int64_t base[3] = {2 * i, 2 * j, 2 * k};
    // The 12 sub-cell interfaces: for each axis, the 4 pairs of corners that differ along it.
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      for (int du = 0; du < 2; ++du) {
        for (int dw = 0; dw < 2; ++dw) {
          int lo[3], hi[3];
          lo[axis] = 0;
          hi[axis] = 1;
          lo[u] = hi[u] = du;
          lo[w] = hi[w] = dw;
          const Label a = l[lo[2]][lo[1]][lo[0]];
          const Label b = l[hi[2]][hi[1]][hi[0]];
          if (a == b) continue;
          // Quad on the plane axis = base+1; the corner voxel at offset d covers doubled
          // coordinates [base + d, base + d + 1] along u and w. F is the voxel-face centre
          // (even, even), C the cell mid-point (odd, odd).
          std::int64_t f[3], c[3], e1[3], e2[3];
          f[axis] = c[axis] = e1[axis] = e2[axis] = base[axis] + 1;
          f[u] = base[u] + 2 * du;
          f[w] = base[w] + 2 * dw;
          c[u] = base[u] + 1;
          c[w] = base[w] + 1;
          e1[u] = c[u];
          e1[w] = f[w];
          e2[u] = f[u];
          e2[w] = c[w];
          // Label pair by convention; the normal points into pair[1].
          LabelPair pair;
          int normal_sign;  // +1: normal along +axis
          if (a == 0) {
            pair = {b, 0};
            normal_sign = -1;
          } else if (b == 0) {
            pair = {a, 0};
            normal_sign = +1;
          } else if (a < b) {
            pair = {a, b};
            normal_sign = +1;
          } else {
            pair = {b, a};
            normal_sign = -1;
          }
          const std::int32_t vf = vertex(f), vc = vertex(c), v1 = vertex(e1), v2 = vertex(e2);
          // Orientation of (F, E1, C) about +axis: sign of the axis component of (E1-F) x (C-F).
          const std::int64_t d1u = e1[u] - f[u], d1w = e1[w] - f[w];
          const std::int64_t d2u = c[u] - f[u], d2w = c[w] - f[w];
          const std::int64_t cross_axis = d1u * d2w - d1w * d2u;  // u x w = axis
          const bool keep = (cross_axis > 0) == (normal_sign > 0);
          if (keep) {
            emit(vf, v1, vc, pair);
            emit(vf, vc, v2, pair);
          } else {
            emit(vf, vc, v1, pair);
            emit(vf, v2, vc, pair);
          }
        }
      }
    }
  }

 private:
  void emit(std::int32_t a, std::int32_t b, std::int32_t c, const LabelPair& pair) {
    out_.triangles.push_back({a, b, c});
    out_.labels.push_back(pair);
  }

  std::int32_t vertex(const std::int64_t p[3]) {
    const int slot = static_cast<int>(((p[2] % 3) + 3) % 3);
    const std::int64_t idx = (p[0] + 2) + (p[1] + 2) * pw_;
    std::int32_t& id = planes_[slot][static_cast<std::size_t>(idx)];
    if (id >= 0) return id;
    id = static_cast<std::int32_t>(out_.points.size());
    touched_[slot].push_back(idx);
    out_.points.push_back(v_.index_to_physical(p[0] * 0.5, p[1] * 0.5, p[2] * 0.5));
    out_.node_classes.push_back(classify(p));
    return id;
  }

  NodeClass classify(const std::int64_t p[3]) const {
    // The voxels around the vertex, as a 2x2x2 block; along an axis where the coordinate is
    // even both halves are the same voxel, which keeps face-connectivity right.
    Label block[8];
    for (int b = 0; b < 8; ++b) {
      std::int64_t idx[3];
      for (int a = 0; a < 3; ++a) {
        const int bit = (b >> a) & 1;
        idx[a] = (p[a] & 1) ? (p[a] - 1) / 2 + bit : p[a] / 2;
      }
      block[b] = at(idx[0], idx[1], idx[2]);
    }
    int distinct = 0;
    bool has_zero = false, frozen = false;
    for (int b = 0; b < 8; ++b) {
      bool seen = false;
      for (int c = 0; c < b; ++c) seen = seen || block[c] == block[b];
      if (seen) continue;
      ++distinct;
      if (block[b] == 0) has_zero = true;
      int mask = 0;
      for (int c = b; c < 8; ++c) mask |= (block[c] == block[b]) << c;
      if (!connectivity().connected[mask]) frozen = true;
    }
    // A voxel corner on a voxel edge along which regions touch only diagonally is frozen with the
    // edge's mid-point, so the whole contact edge stays put.
    if (!frozen && (p[0] & 1) && (p[1] & 1) && (p[2] & 1)) {
      for (int axis = 0; axis < 3 && !frozen; ++axis) {
        const int u = (axis + 1) % 3, w = (axis + 2) % 3;
        for (int side = -1; side <= 1 && !frozen; side += 2) {
          std::int64_t idx[3];
          idx[axis] = (p[axis] + side) / 2;  // the voxel layer on that side (p odd, so exact)
          Label r[4];
          const int ring[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
          for (int q = 0; q < 4; ++q) {
            idx[u] = (p[u] - 1) / 2 + ring[q][0];
            idx[w] = (p[w] - 1) / 2 + ring[q][1];
            r[q] = at(idx[0], idx[1], idx[2]);
          }
          frozen = (r[0] == r[2] && r[1] != r[0] && r[3] != r[0]) ||
                   (r[1] == r[3] && r[0] != r[1] && r[2] != r[1]);
        }
      }
    }
    if (frozen) return NodeClass::kFrozen;
    if (distinct <= 2) return has_zero ? NodeClass::kDomain : NodeClass::kInterface;
    return has_zero ? NodeClass::kDomainJunction : NodeClass::kJunction;
  }

  const LabelVolume& v_;
  SurfaceMesh& out_;
  std::int64_t nx_, ny_, nz_, pw_, ph_;
  std::array<std::vector<std::int32_t>, 3> planes_;
  std::array<std::vector<std::int64_t>, 3> touched_;
};

// Freezes every vertex whose incident triangles fall apart into several fans (connected through
// edges at the vertex): regions that touch only in that vertex.
void freeze_pinched_vertices(SurfaceMesh& mesh) {
  const Csr vt = vertex_triangles(mesh);
  std::vector<std::int32_t> parent, other;
  for (std::size_t v = 0; v < vt.size(); ++v) {
    const std::int64_t lo = vt.offsets[v], n = vt.offsets[v + 1] - lo;
    if (mesh.node_classes[v] == NodeClass::kFrozen || n < 2) continue;
    parent.resize(static_cast<std::size_t>(n));
    for (std::int64_t i = 0; i < n; ++i) parent[i] = static_cast<std::int32_t>(i);
    auto find = [&](std::int32_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    // other[2i], other[2i+1]: the two other vertices of incident triangle i.
    other.resize(static_cast<std::size_t>(2 * n));
    for (std::int64_t i = 0; i < n; ++i) {
      const Triangle& t = mesh.triangles[vt.ids[lo + i]];
      int o = 0;
      for (int k = 0; k < 3; ++k)
        if (t[k] != static_cast<std::int32_t>(v)) other[2 * i + o++] = t[k];
    }
    int components = static_cast<int>(n);
    for (std::int64_t i = 0; i < n; ++i) {
      for (std::int64_t j = i + 1; j < n; ++j) {
        const bool share = other[2 * i] == other[2 * j] || other[2 * i] == other[2 * j + 1] ||
                           other[2 * i + 1] == other[2 * j] || other[2 * i + 1] == other[2 * j + 1];
        if (!share) continue;
        const std::int32_t a = find(static_cast<std::int32_t>(i)), b = find(static_cast<std::int32_t>(j));
        if (a != b) {
          parent[a] = b;
          --components;
        }
      }
    }
    if (components > 1) mesh.node_classes[v] = NodeClass::kFrozen;
  }
}

}  // namespace

StatusOr<SurfaceMesh> extract_surface(const LabelVolume& volume, const ExtractOptions& options,
                                      const ProgressCallback& progress) {
  for (int a = 0; a < 3; ++a) {
    if (volume.dims[a] < 1) return InvalidInput("extract_surface: the volume is empty");
    if (!(volume.spacing[a] > 0)) return InvalidInput("extract_surface: spacing must be positive");
  }
  if (volume.labels.size() != volume.voxel_count()) {
    return InvalidInput("extract_surface: label buffer size does not match the dimensions");
  }
  if (2 * volume.dims[0] + 3 > (1 << 30) / std::max<std::int64_t>(1, 2 * volume.dims[1] + 3)) {
    return InvalidInput("extract_surface: the image slice is too large");
  }
  SurfaceMesh mesh;
  Extractor ex(volume, mesh);
  const std::int64_t slabs = volume.dims[2] + 1;  // cell layers k = -1 .. nz-1
  const std::int64_t nx1 = volume.dims[0] + 1;
  // Slabs are scanned in batches (parallel) and generated in order (sequential), so the list of
  // cells never holds more than a batch of slabs.
  const int threads = resolve_threads(options.threads);
  const std::int64_t batch = std::max<std::int64_t>(8, 4 * threads);
  std::vector<std::vector<std::int32_t>> cells(static_cast<std::size_t>(batch));
  for (std::int64_t first = 0; first < slabs; first += batch) {
    const std::int64_t last = std::min(slabs, first + batch);
    parallel_for_chunks(first, last, 1, threads, [&](std::int64_t s, std::int64_t, std::int64_t) {
      ex.scan_slab(s - 1, cells[static_cast<std::size_t>(s - first)]);
    });
    for (std::int64_t s = first; s < last; ++s) {
      const std::int64_t k = s - 1;
      // Cell layer k uses doubled z 2k .. 2k+2; 2k+1 and 2k+2 are new to it.
      ex.recycle_plane(2 * k + 1);
      ex.recycle_plane(2 * k + 2);
      for (std::int32_t c : cells[static_cast<std::size_t>(s - first)]) {
        ex.generate(c % nx1 - 1, c / nx1 - 1, k);
      }
      if (progress) progress(static_cast<double>(s + 1) / static_cast<double>(slabs));
    }
  }
  freeze_pinched_vertices(mesh);
  // A left-handed direction matrix mirrors the image: flip every triangle so normals still point
  // into labels[1].
  if (volume.direction_determinant() < 0) {
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  }
  return mesh;
}

}  // namespace labelmesh::core
