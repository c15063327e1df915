// Surface extraction after Reitinger, Bornik and Beichel, "Constructing Smooth Non-Manifold Meshes
// of Multi-Labeled Volumetric Datasets", WSCG 2005, section 3.
//
// A cell is the 2x2x2 block of voxels (i..i+1, j..j+1, k..k+1); the image is padded with one layer
// of background, so cells run from -1 to dims-1 along each axis and labels on the image border get
// closed regions.
//
// Each slab (one cell layer k) is processed on its own, in parallel: pass 1 (Algorithm 1) lists
// its non-homogeneous cells, and pass 2 (Algorithm 2, "simplex generation") visits them. Each cell
// is split into 8 sub-cells at its mid-point, face mid-points and edge mid-points; for each of the
// 12 interfaces between two sub-cells whose voxels carry different labels, two triangles are
// emitted. Those interfaces are the quarters of the voxel faces between differently labelled
// voxels, so the surface is exactly the boundary of each label's union of voxels: the enclosed
// volume of a label equals its voxel count times the voxel volume.
//
// Positions are kept in doubled index coordinates (integers: 2 * index, voxel centres even), so a
// vertex is found again exactly. Within a slab, vertices are made unique through three planes of
// vertex ids (doubled z = 2k, 2k+1, 2k+2) per worker. A serial merge then gives every vertex its
// global number at its first use in slab order, looking up the vertices of plane 2k in the top
// plane of slab k - 1, the only plane two slabs share. So the numbering is that of one sequential
// pass, for any thread count. The per-slab lists are about the size of the surface and are
// released as the output is filled.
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
#include <limits>
#include <memory>
#include <string>

#include <tbb/enumerable_thread_specific.h>

#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/parallel.h"
#include "face_connectivity.h"

namespace labelmesh::core {

namespace {

// What one cell layer (slab) k produces on its own: its distinct vertices in order of first use,
// each as its place in the vertex plane of doubled z = 2k + plane (plane 0, 1 or 2), and its
// triangles over those local numbers. Positions and classes follow from the place, so they are
// computed once a vertex has its global number.
struct SlabOut {
  std::vector<std::int32_t> cells;         // Algorithm 1: the slab's non-homogeneous cells
  std::vector<std::int32_t> vertex_index;  // (x + 2) + (y + 2) * plane width, doubled coordinates
  std::vector<std::uint8_t> vertex_plane;
  std::vector<Triangle> triangles;
  std::vector<LabelPair> labels;
  std::vector<std::int32_t> global;  // set by the merge: global vertex numbers
  std::int32_t first_new = 0;        // the global number of the slab's first new vertex
  std::int64_t first_triangle = 0;
};

// Runs Algorithms 1 and 2 on one slab at a time into a SlabOut. Its three vertex-id planes (for
// doubled z = 2k, 2k + 1, 2k + 2) are the worker's own and reset per slab, so slabs can be made
// in parallel by separate Extractors.
class Extractor {
 public:
  explicit Extractor(const LabelVolume& v) : v_(v) {
    nx_ = v.dims[0];
    ny_ = v.dims[1];
    nz_ = v.dims[2];
    // Doubled coordinates of vertices run from -2 to 2*dims; shift by 2.
    pw_ = 2 * nx_ + 3;
    ph_ = 2 * ny_ + 3;
    for (auto& plane : planes_) plane.assign(static_cast<std::size_t>(pw_ * ph_), -1);
  }

  // Algorithm 2 for every listed cell of slab k, into out (after out.cells is set).
  void generate_slab(std::int64_t k, SlabOut& out) {
    for (int r = 0; r < 3; ++r) {
      for (std::int64_t idx : touched_[r]) planes_[r][static_cast<std::size_t>(idx)] = -1;
      touched_[r].clear();
    }
    out_ = &out;
    k_ = k;
    const std::int64_t nx1 = nx_ + 1;
    for (std::int32_t c : out.cells) generate(c % nx1 - 1, c / nx1 - 1, k);
    out_ = nullptr;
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
    out_->triangles.push_back({a, b, c});
    out_->labels.push_back(pair);
  }

  // The slab-local number of the vertex at doubled coordinates p.
  std::int32_t vertex(const std::int64_t p[3]) {
    const int plane = static_cast<int>(p[2] - 2 * k_);
    const std::int64_t idx = (p[0] + 2) + (p[1] + 2) * pw_;
    std::int32_t& id = planes_[plane][static_cast<std::size_t>(idx)];
    if (id >= 0) return id;
    id = static_cast<std::int32_t>(out_->vertex_index.size());
    touched_[plane].push_back(idx);
    out_->vertex_index.push_back(static_cast<std::int32_t>(idx));
    out_->vertex_plane.push_back(static_cast<std::uint8_t>(plane));
    return id;
  }

 public:
  // Position and class of local vertex i of slab k.
  void place(const SlabOut& o, std::size_t i, std::int64_t k, Vec3* point, NodeClass* cls) const {
    const std::int64_t idx = o.vertex_index[i];
    const std::int64_t p[3] = {idx % pw_ - 2, idx / pw_ - 2, 2 * k + o.vertex_plane[i]};
    *point = v_.index_to_physical(p[0] * 0.5, p[1] * 0.5, p[2] * 0.5);
    *cls = classify(p);
  }

 private:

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
      if (!detail::face_connectivity().connected[mask]) frozen = true;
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
  SlabOut* out_ = nullptr;
  std::int64_t k_ = 0;
  std::int64_t nx_, ny_, nz_, pw_, ph_;
  std::array<std::vector<std::int32_t>, 3> planes_;
  std::array<std::vector<std::int64_t>, 3> touched_;
};

// Freezes every vertex whose incident triangles fall apart into several fans (connected through
// edges at the vertex): regions that touch only in that vertex.
void freeze_pinched_vertices(SurfaceMesh& mesh, int threads) {
  const Csr vt = vertex_triangles(mesh);
  // Each vertex is decided from its own fan alone (and writes only its own class): in parallel.
  const std::int64_t nv = static_cast<std::int64_t>(vt.size());
  parallel_for_chunks(0, nv, 16384, threads, [&](std::int64_t first, std::int64_t last, std::int64_t) {
    std::vector<std::int32_t> parent, other;
    for (std::int64_t v = first; v < last; ++v) {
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
  });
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
  const std::int64_t slabs = volume.dims[2] + 1;  // cell layers k = -1 .. nz-1
  // Every slab is scanned and generated on its own, in parallel, with slab-local vertex numbers.
  // A serial merge then numbers the vertices where the one-pass algorithm did: at their first use
  // in slab order. Only the plane of doubled z = 2k is shared, with slab k - 1 (its top plane),
  // so the merge looks that plane's vertices up in the previous slab's top plane and numbers the
  // others anew. Last, in parallel again, positions, classes and triangles are written into the
  // output, allocated once at its final size. The output is the same for every thread count, and
  // the same as one sequential pass.
  const int threads = resolve_threads(options.threads);
  std::vector<SlabOut> out(static_cast<std::size_t>(slabs));
  tbb::enumerable_thread_specific<std::unique_ptr<Extractor>> workers;
  auto worker = [&]() -> Extractor& {
    std::unique_ptr<Extractor>& w = workers.local();
    if (!w) w = std::make_unique<Extractor>(volume);
    return *w;
  };
  parallel_for_chunks(0, slabs, 1, threads, [&](std::int64_t s, std::int64_t, std::int64_t) {
    Extractor& w = worker();
    w.scan_slab(s - 1, out[static_cast<std::size_t>(s)].cells);
    w.generate_slab(s - 1, out[static_cast<std::size_t>(s)]);
  });
  const std::int64_t plane_size = (2 * volume.dims[0] + 3) * (2 * volume.dims[1] + 3);
  std::vector<std::int32_t> prev_top(static_cast<std::size_t>(plane_size), -1), next_top(prev_top.size(), -1);
  std::vector<std::int32_t> prev_touched, next_touched;
  std::int64_t vertices = 0, triangles = 0;
  for (std::int64_t s = 0; s < slabs; ++s) {
    SlabOut& o = out[static_cast<std::size_t>(s)];
    const std::size_t nv = o.vertex_index.size();
    if (vertices + static_cast<std::int64_t>(nv) > std::numeric_limits<std::int32_t>::max())
      return InvalidInput("extract_surface: over 2^31 vertices (vertex ids are 32-bit)");
    o.first_new = static_cast<std::int32_t>(vertices);
    o.first_triangle = triangles;
    o.global.resize(nv);
    for (std::size_t i = 0; i < nv; ++i) {
      const std::int32_t idx = o.vertex_index[i];
      std::int32_t g = o.vertex_plane[i] == 0 ? prev_top[static_cast<std::size_t>(idx)] : -1;
      if (g < 0) g = static_cast<std::int32_t>(vertices++);
      if (o.vertex_plane[i] == 2) {
        next_top[static_cast<std::size_t>(idx)] = g;
        next_touched.push_back(idx);
      }
      o.global[i] = g;
    }
    triangles += static_cast<std::int64_t>(o.triangles.size());
    for (std::int32_t idx : prev_touched) prev_top[static_cast<std::size_t>(idx)] = -1;
    prev_touched.clear();
    prev_top.swap(next_top);
    prev_touched.swap(next_touched);
    if (progress) progress(static_cast<double>(s + 1) / static_cast<double>(slabs));
  }
  if (triangles > std::numeric_limits<std::int32_t>::max())
    return InvalidInput("extract_surface: over 2^31 triangles (triangle ids are 32-bit)");
  mesh.points.resize(static_cast<std::size_t>(vertices));
  mesh.node_classes.resize(static_cast<std::size_t>(vertices));
  mesh.triangles.resize(static_cast<std::size_t>(triangles));
  mesh.labels.resize(static_cast<std::size_t>(triangles));
  parallel_for_chunks(0, slabs, 1, threads, [&](std::int64_t s, std::int64_t, std::int64_t) {
    SlabOut& o = out[static_cast<std::size_t>(s)];
    const Extractor& w = worker();
    for (std::size_t i = 0; i < o.global.size(); ++i) {
      const std::int32_t g = o.global[i];
      // A vertex is the slab's own when its number is new here (not from the slab below).
      if (g >= o.first_new) w.place(o, i, s - 1, &mesh.points[g], &mesh.node_classes[g]);
    }
    for (std::size_t t = 0; t < o.triangles.size(); ++t) {
      const Triangle& tr = o.triangles[t];
      mesh.triangles[o.first_triangle + t] = {o.global[tr[0]], o.global[tr[1]], o.global[tr[2]]};
    }
    std::copy(o.labels.begin(), o.labels.end(), mesh.labels.begin() + o.first_triangle);
    o = SlabOut{};  // release it
  });
  freeze_pinched_vertices(mesh, threads);
  // A left-handed direction matrix mirrors the image: flip every triangle so normals still point
  // into labels[1].
  if (volume.direction_determinant() < 0) {
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  }
  return mesh;
}

}  // namespace labelmesh::core
