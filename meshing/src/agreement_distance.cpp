// Surface distance between a label's mesh and its voxel boundary, both ways.
//
// The voxel boundary of a label is the set of grid faces between one of its voxels and a voxel
// of another label (or the outside of the image), built from the input volume itself; each face
// is a rectangle in physical space (corners from LabelVolume::index_to_physical's affine map).
// Mesh -> voxels: every vertex used by the label's triangles (once) and every triangle's
// centroid is a sample; its distance to the nearest boundary face (closest point on the
// rectangle: exact for orthogonal image axes, the usual case) is found through a uniform grid
// (core/uniform_grid.h, the grid of the Hausdorff distance too). Voxels -> mesh: every face
// centre to the nearest triangle of the label (closest point on a triangle, Ericson, Real-Time
// Collision Detection, 5.1.5).
// Queries run in fixed chunks through core::parallel_for_chunks and are stored per sample, so the
// statistics do not depend on the thread count.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "agreement_internal.h"
#include "labelmesh/core/parallel.h"
#include "labelmesh/core/uniform_grid.h"
#include "triangle_distance.h"

namespace labelmesh::meshing::detail {

namespace {

using core::Box3;
using core::box_distance2;
using core::UniformGrid;

inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// A grid over `boxes` (not empty), cells about `cell_size`, and the squared distance from p to
// the nearest of its items: sq_dist(item, p) gives an item's, measured only where its box is
// nearer than the best so far.
struct BoxesGrid {
  const std::vector<Box3>& boxes;
  UniformGrid grid;
  BoxesGrid(const std::vector<Box3>& b, double cell_size, int threads) : boxes(b) {
    Vec3 lo = boxes[0].lo, hi = boxes[0].hi;
    for (const Box3& r : boxes) {
      for (int i = 0; i < 3; ++i) {
        lo[i] = std::min(lo[i], r.lo[i]);
        hi[i] = std::max(hi[i], r.hi[i]);
      }
    }
    grid.build(static_cast<std::int64_t>(boxes.size()), lo, hi, cell_size,
               [&](std::int64_t k) { return boxes[static_cast<std::size_t>(k)]; }, threads);
  }
  template <class SqDist>
  double closest(const Vec3& p, SqDist&& sq_dist) const {
    std::int32_t nearest = -1;
    return grid.closest(
        p, std::numeric_limits<double>::infinity(),
        [&](std::int32_t t, double best) {
          const Box3& r = boxes[static_cast<std::size_t>(t)];
          if (box_distance2(p, r.lo, r.hi) >= best) return std::numeric_limits<double>::infinity();
          return sq_dist(t, p);
        },
        &nearest);
  }
};


// Nearest-rank percentile of values (reordered).
double percentile(std::vector<double>& values, double q) {
  if (values.empty()) return std::numeric_limits<double>::infinity();
  auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
  rank = std::clamp<std::size_t>(rank, 1, values.size()) - 1;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(rank), values.end());
  return values[rank];
}

DistanceStats stats(std::vector<double>& d) {
  DistanceStats s;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (d.empty()) return {kInf, kInf, kInf};
  s.mean = std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size());
  s.max = *std::max_element(d.begin(), d.end());
  s.hd95 = percentile(d, 0.95);
  return s;
}

template <class Query>
std::vector<double> run_queries(std::int64_t n, int threads, Query&& query) {
  std::vector<double> out(static_cast<std::size_t>(n));
  core::parallel_for_chunks(0, n, 2048, threads, [&](std::int64_t b, std::int64_t e, std::int64_t) {
    for (std::int64_t i = b; i < e; ++i) out[static_cast<std::size_t>(i)] = std::sqrt(query(i));
  });
  return out;
}

}  // namespace

void label_distances(const LabelVolume& volume, const std::vector<VoxelFace>& faces, const SurfaceMesh& mesh,
                     const std::vector<std::int32_t>& triangles, int threads, LabelAgreement& out) {
  // Affine map of continuous indices: x = origin + m * idx, m = direction * diag(spacing).
  std::array<Vec3, 3> col;
  for (int a = 0; a < 3; ++a) {
    for (int r = 0; r < 3; ++r) col[a][r] = volume.direction[r * 3 + a] * volume.spacing[a];
  }
  auto centre = [&](const VoxelFace& f) {
    double idx[3] = {static_cast<double>(f.i), static_cast<double>(f.j), static_cast<double>(f.k)};
    idx[f.axis] += 0.5;
    return volume.index_to_physical(idx[0], idx[1], idx[2]);
  };
  // Half-edge vectors of a face normal to `axis`, and their squared lengths.
  std::array<std::array<Vec3, 2>, 3> half;
  std::array<std::array<double, 2>, 3> half2;
  for (int a = 0; a < 3; ++a) {
    for (int s = 0; s < 2; ++s) {
      const Vec3& c = col[(a + 1 + s) % 3];
      half[a][s] = {0.5 * c[0], 0.5 * c[1], 0.5 * c[2]};
      half2[a][s] = dot(half[a][s], half[a][s]);
    }
  }
  out.boundary_faces = static_cast<std::int64_t>(faces.size());

  // Faces: centres and boxes.
  std::vector<Vec3> face_centre(faces.size());
  std::vector<Box3> face_box(faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const Vec3 c = centre(faces[f]);
    face_centre[f] = c;
    const auto& h = half[faces[f].axis];
    for (int r = 0; r < 3; ++r) {
      const double e = std::abs(h[0][r]) + std::abs(h[1][r]);
      face_box[f].lo[r] = c[r] - e;
      face_box[f].hi[r] = c[r] + e;
    }
  }
  // Triangles: boxes, and the samples (used vertices once, then centroids).
  std::vector<Box3> tri_box(triangles.size());
  std::vector<std::int32_t> used;
  used.reserve(triangles.size() * 3);
  double edge_sum = 0;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const Triangle& tri = mesh.triangles[static_cast<std::size_t>(triangles[t])];
    const Vec3 &a = mesh.points[tri[0]], &b = mesh.points[tri[1]], &c = mesh.points[tri[2]];
    for (int r = 0; r < 3; ++r) {
      tri_box[t].lo[r] = std::min({a[r], b[r], c[r]});
      tri_box[t].hi[r] = std::max({a[r], b[r], c[r]});
    }
    edge_sum += std::sqrt(dot(sub(b, a), sub(b, a)));
    for (int k = 0; k < 3; ++k) used.push_back(tri[k]);
  }
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  const auto nv = static_cast<std::int64_t>(used.size());
  const std::int64_t samples = nv + static_cast<std::int64_t>(triangles.size());
  out.mesh_samples = samples;

  std::vector<double> m2v, v2m;
  if (!faces.empty() && samples > 0) {
    const double spacing = std::max({volume.spacing[0], volume.spacing[1], volume.spacing[2]});
    const BoxesGrid face_grid(face_box, 1.5 * spacing, threads);
    m2v = run_queries(samples, threads, [&](std::int64_t i) {
      Vec3 p;
      if (i < nv) {
        p = mesh.points[static_cast<std::size_t>(used[static_cast<std::size_t>(i)])];
      } else {
        const Triangle& tri = mesh.triangles[static_cast<std::size_t>(triangles[static_cast<std::size_t>(i - nv)])];
        const Vec3 &a = mesh.points[tri[0]], &b = mesh.points[tri[1]], &c = mesh.points[tri[2]];
        p = {(a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3, (a[2] + b[2] + c[2]) / 3};
      }
      return face_grid.closest(p, [&](std::int32_t f, const Vec3& q) {
        const Vec3 d = sub(q, face_centre[f]);
        const auto& h = half[faces[f].axis];
        const auto& h2 = half2[faces[f].axis];
        const double s = std::clamp(dot(d, h[0]) / h2[0], -1.0, 1.0);
        const double t = std::clamp(dot(d, h[1]) / h2[1], -1.0, 1.0);
        const Vec3 e{d[0] - s * h[0][0] - t * h[1][0], d[1] - s * h[0][1] - t * h[1][1], d[2] - s * h[0][2] - t * h[1][2]};
        return dot(e, e);
      });
    });
    const BoxesGrid tri_grid(tri_box, 1.5 * edge_sum / static_cast<double>(triangles.size()), threads);
    v2m = run_queries(static_cast<std::int64_t>(faces.size()), threads, [&](std::int64_t i) {
      return tri_grid.closest(face_centre[static_cast<std::size_t>(i)], [&](std::int32_t t, const Vec3& q) {
        const Triangle& tri = mesh.triangles[static_cast<std::size_t>(triangles[static_cast<std::size_t>(t)])];
        return squared_distance_to_triangle(q, mesh.points[tri[0]], mesh.points[tri[1]], mesh.points[tri[2]]);
      });
    });
  }
  out.mesh_to_voxels = stats(m2v);
  out.voxels_to_mesh = stats(v2m);
  if (m2v.empty() || v2m.empty()) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    out.distance = {kInf, kInf, kInf};
    return;
  }
  const double sum = out.mesh_to_voxels.mean * static_cast<double>(m2v.size()) +
                     out.voxels_to_mesh.mean * static_cast<double>(v2m.size());
  out.distance.mean = sum / static_cast<double>(m2v.size() + v2m.size());
  out.distance.hd95 = std::max(out.mesh_to_voxels.hd95, out.voxels_to_mesh.hd95);
  out.distance.max = std::max(out.mesh_to_voxels.max, out.voxels_to_mesh.max);
}

BoundaryFaces voxel_boundary_faces(const LabelVolume& v) {
  BoundaryFaces out;
  {
    std::vector<Label> seen;
    Label last = 0;
    for (Label l : v.labels) {
      if (l != 0 && l != last) {
        seen.push_back(l);
        last = l;
        if (seen.size() > 4096) {
          std::sort(seen.begin(), seen.end());
          seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
        }
      }
    }
    std::sort(seen.begin(), seen.end());
    seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
    out.labels = seen;
  }
  out.faces.resize(out.labels.size());
  Label cached = 0;
  std::size_t cached_index = 0;
  auto slot = [&](Label l) -> std::vector<VoxelFace>& {
    if (l != cached) {
      cached = l;
      cached_index = static_cast<std::size_t>(std::lower_bound(out.labels.begin(), out.labels.end(), l) - out.labels.begin());
    }
    return out.faces[cached_index];
  };
  const std::int64_t nx = v.dims[0], ny = v.dims[1], nz = v.dims[2];
  for (int axis = 0; axis < 3; ++axis) {
    for (std::int64_t k = (axis == 2 ? -1 : 0); k < nz; ++k)
      for (std::int64_t j = (axis == 1 ? -1 : 0); j < ny; ++j)
        for (std::int64_t i = (axis == 0 ? -1 : 0); i < nx; ++i) {
          const Label a = v.at(i, j, k);
          const Label b = v.at(i + (axis == 0), j + (axis == 1), k + (axis == 2));
          if (a == b) continue;
          const VoxelFace f{static_cast<std::int32_t>(i), static_cast<std::int32_t>(j), static_cast<std::int32_t>(k), axis};
          if (a != 0) slot(a).push_back(f);
          if (b != 0) slot(b).push_back(f);
        }
  }
  return out;
}

}  // namespace labelmesh::meshing::detail
