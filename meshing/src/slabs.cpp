// Slabs of a surface along one axis (see slabs.h).
#include "slabs.h"

#include <algorithm>
#include <utility>

namespace labelmesh::meshing::detail {

int longest_axis(const SurfaceMesh& mesh) {
  Vec3 lo = mesh.points.empty() ? Vec3{0, 0, 0} : mesh.points[0], hi = lo;
  for (const Vec3& p : mesh.points) {
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min(lo[i], p[i]);
      hi[i] = std::max(hi[i], p[i]);
    }
  }
  int axis = 0;
  for (int i = 1; i < 3; ++i)
    if (hi[i] - lo[i] > hi[axis] - lo[axis]) axis = i;
  return axis;
}

std::vector<double> quantile_cuts(const SurfaceMesh& mesh, int axis, std::int64_t blocks) {
  const auto nt = static_cast<std::int64_t>(mesh.triangles.size());
  std::vector<double> c(static_cast<std::size_t>(nt)), cuts;
  for (std::int64_t t = 0; t < nt; ++t) {
    const Triangle& tr = mesh.triangles[t];
    c[t] = (mesh.points[tr[0]][axis] + mesh.points[tr[1]][axis] + mesh.points[tr[2]][axis]) / 3.0;
  }
  for (std::int64_t j = 1; j < blocks && nt > 0; ++j) {
    auto q = c.begin() + static_cast<std::ptrdiff_t>(j * nt / blocks);
    std::nth_element(c.begin(), q, c.end());
    cuts.push_back(*q);
  }
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  return cuts;
}

std::int32_t Slabs::slab_of(double x) const {
  return static_cast<std::int32_t>(std::upper_bound(cuts.begin(), cuts.end(), x) - cuts.begin());
}

Slabs make_slabs(const SurfaceMesh& mesh, int axis, std::vector<double> cuts) {
  Slabs s;
  s.axis = axis;
  s.cuts = std::move(cuts);
  const auto np = static_cast<std::int64_t>(mesh.points.size());
  const auto nt = static_cast<std::int64_t>(mesh.triangles.size());
  const std::int64_t slabs = s.count();
  s.slab.resize(static_cast<std::size_t>(np));
  for (std::int64_t v = 0; v < np; ++v) s.slab[v] = s.slab_of(mesh.points[v][axis]);
  s.crossing.assign(static_cast<std::size_t>(np), 0);
  for (const Triangle& t : mesh.triangles) {
    if (s.slab[t[0]] != s.slab[t[1]] || s.slab[t[0]] != s.slab[t[2]]) {
      for (std::int32_t v : t) s.crossing[v] = 1;
    }
  }
  const std::vector<double>& c = s.cuts;
  auto range = [&](const Triangle& tr) {
    double a = mesh.points[tr[0]][axis], b = a;
    for (int k = 1; k < 3; ++k) {
      a = std::min(a, mesh.points[tr[k]][axis]);
      b = std::max(b, mesh.points[tr[k]][axis]);
    }
    // Slab j = [cuts[j-1], cuts[j]] (closed) overlaps [a, b] for j_lo <= j <= j_hi.
    const auto j_lo = std::lower_bound(c.begin(), c.end(), a) - c.begin();
    const auto j_hi = std::upper_bound(c.begin(), c.end(), b) - c.begin();
    return std::pair<std::int64_t, std::int64_t>{j_lo, j_hi};
  };
  s.bucket_begin.assign(static_cast<std::size_t>(slabs) + 1, 0);
  for (const Triangle& tr : mesh.triangles) {
    const auto [j0, j1] = range(tr);
    for (std::int64_t j = j0; j <= j1; ++j) ++s.bucket_begin[static_cast<std::size_t>(j) + 1];
  }
  for (std::int64_t j = 0; j < slabs; ++j) s.bucket_begin[j + 1] += s.bucket_begin[j];
  s.bucket.resize(static_cast<std::size_t>(s.bucket_begin[slabs]));
  std::vector<std::int64_t> fill(s.bucket_begin.begin(), s.bucket_begin.end() - 1);
  for (std::int64_t t = 0; t < nt; ++t) {
    const auto [j0, j1] = range(mesh.triangles[t]);
    for (std::int64_t j = j0; j <= j1; ++j) s.bucket[fill[j]++] = static_cast<std::int32_t>(t);
  }
  return s;
}

Slabs slabs_of(const SurfaceMesh& mesh, std::int64_t block_triangles) {
  const auto nt = static_cast<std::int64_t>(mesh.triangles.size());
  const int axis = longest_axis(mesh);
  return make_slabs(mesh, axis, quantile_cuts(mesh, axis, (nt + block_triangles - 1) / block_triangles));
}

void extract_block(const SurfaceMesh& mesh, const Slabs& slabs, std::int64_t j, std::vector<std::int32_t>& local,
                   SurfaceMesh& sub, std::vector<std::int32_t>& point_ids) {
  for (std::int64_t k = slabs.bucket_begin[j]; k < slabs.bucket_begin[j + 1]; ++k) {
    const std::int32_t t = slabs.bucket[k];
    const Triangle& tr = mesh.triangles[t];
    Triangle lt;
    for (int c = 0; c < 3; ++c) {
      std::int32_t& id = local[tr[c]];
      if (id < 0) {
        id = static_cast<std::int32_t>(sub.points.size());
        sub.points.push_back(mesh.points[tr[c]]);
        point_ids.push_back(tr[c]);
      }
      lt[c] = id;
    }
    sub.triangles.push_back(lt);
    sub.labels.push_back(mesh.labels[t]);
  }
  for (const std::int32_t g : point_ids) local[g] = -1;
}

}  // namespace labelmesh::meshing::detail
