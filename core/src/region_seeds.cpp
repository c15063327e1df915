// Region seeds of a labelled non-manifold surface.
//
// Passes:
// 1. Cells and wedges. Each triangle t has two sides ("cells"): 2t behind it (labels[t][0]) and
//    2t+1 in front (labels[t][1]). Around every edge the incident triangles are sorted by their
//    angle about the edge; two consecutive triangles bound one wedge of space, so the sides of
//    the two triangles that face that wedge lie in the same volumetric component (union-find).
//    Which side faces the wedge of increasing angle is combinatorial: the front side when the
//    triangle runs along the edge in its canonical direction (low id -> high id), else the back.
//    Regions that touch only through an edge or a vertex thus stay apart. Every cell of one
//    cell-component must carry the same label, else the surface is open or mislabelled. This is
//    core::side_components (its pieces are the cell-components), shared with the smoothing's
//    volume correction and the simplifier.
// 2. Signed volume of each cell-component (divergence theorem, + for back sides, - for front
//    sides). A positive one is the outer boundary of a bounded component; a negative one is the
//    outer side of an island shell, i.e. an inner boundary of the component that encloses it
//    (or part of the unbounded outside).
// 3. A seed point per cell-component: the centroid of one of its largest triangles, moved along
//    the normal toward the component's side by delta; accepted when no other triangle is within
//    delta of the point (then the open segment from the centroid to the point crosses nothing,
//    so the point is strictly inside the component). Smaller deltas and further triangles are
//    tried when that fails (sharp wedges, one-voxel-thin parts).
// 4. Nesting: from the seed of each negative cell-component not yet resolved, a ray is walked
//    through the surface (uniform grid, DDA, crossings in order). Between two consecutive
//    crossings the ray stays in one volumetric component, so the side it leaves and the side it
//    reaches next are united; after the last crossing it is in the unbounded outside. The walk
//    stops once the start's set holds a positive cell-component or the outside; an ambiguous
//    crossing (near an edge, or two at once) ends it and the next generic direction is tried.
// Output: one seed per set with a positive cell-component (its seed, label and summed volume),
// plus one seed for the outside, placed beyond the bounding box.
#include "labelmesh/core/region_seeds.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <queue>
#include <string>

#include "labelmesh/core/side_components.h"
#include "labelmesh/core/uniform_grid.h"

namespace labelmesh::core {

namespace {

using Index = std::int64_t;

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec3 mul(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }

class DisjointSets {
 public:
  explicit DisjointSets(Index n) : parent_(static_cast<std::size_t>(n)) {
    std::iota(parent_.begin(), parent_.end(), Index{0});
  }
  Index find(Index x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(Index a, Index b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a > b) std::swap(a, b);  // keep the smaller id as root: deterministic
    parent_[b] = a;
  }

 private:
  std::vector<Index> parent_;
};

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return add(a, mul(ab, d1 / (d1 - d3)));
  const Vec3 cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return add(a, mul(ac, d2 / (d2 - d6)));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return add(b, mul(sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))));
  const double denom = 1.0 / (va + vb + vc);
  return add(a, add(mul(ab, vb * denom), mul(ac, vc * denom)));
}

// The triangles in a uniform grid (core/uniform_grid.h) over their bounding box, padded, for
// point-neighbourhood queries and ray casting.
class TriangleGrid {
 public:
  TriangleGrid(const SurfaceMesh& mesh) : mesh_(mesh) {
    lo_ = hi_ = mesh.points.empty() ? Vec3{0, 0, 0} : mesh.points[0];
    for (const auto& p : mesh.points)
      for (int a = 0; a < 3; ++a) {
        lo_[a] = std::min(lo_[a], p[a]);
        hi_[a] = std::max(hi_[a], p[a]);
      }
    const Vec3 extent = sub(hi_, lo_);
    const double diag = std::max(norm(extent), 1e-12);
    // Pad so that nothing sits on the grid's outer faces and every seed point (at most a
    // quarter of a triangle's inradius off the surface) lies inside the grid.
    for (int a = 0; a < 3; ++a) {
      lo_[a] -= 0.1 * diag;
      hi_[a] += 0.1 * diag;
    }
    const Vec3 e = sub(hi_, lo_);
    diag_ = norm(e);
    stamp_.assign(mesh.triangles.size(), 0u);
    const double t = static_cast<double>(std::max<std::size_t>(mesh.triangles.size(), 1));
    // About 2 cells per triangle over the padded box. Boxes are widened by a hair so that a
    // triangle on a cell face is found from both cells.
    const double widen = 1e-12 * diag_;
    grid_.build(static_cast<std::int64_t>(mesh.triangles.size()), lo_, hi_, std::cbrt(e[0] * e[1] * e[2] / (2.0 * t)),
                [&](std::int64_t tri) {
                  const auto& v = mesh_.triangles[static_cast<std::size_t>(tri)];
                  Box3 b;
                  for (int a = 0; a < 3; ++a) {
                    b.lo[a] = std::min({mesh_.points[v[0]][a], mesh_.points[v[1]][a], mesh_.points[v[2]][a]}) - widen;
                    b.hi[a] = std::max({mesh_.points[v[0]][a], mesh_.points[v[1]][a], mesh_.points[v[2]][a]}) + widen;
                  }
                  return b;
                },
                0);
  }

  const Vec3& lo() const { return lo_; }
  const Vec3& hi() const { return hi_; }

  // Calls f(triangle) for every triangle registered in a cell that overlaps the box [a, b]
  // (a triangle may be reported more than once).
  template <class F>
  void for_each_near(const Vec3& a, const Vec3& b, F&& f) const {
    grid_.for_each_in_box(a, b, f);
  }

  enum class Walk { kEscaped, kStopped, kAmbiguous };

  // Visits the triangles crossed by the ray origin + t * dir, t > 0, in order of t (the grid's
  // walk), calling on_hit(triangle, front) where front tells that the ray arrives on the
  // triangle's front side; on_hit returns false to stop the walk. Returns kAmbiguous (and stops)
  // at a crossing near a triangle's edge or two crossings at nearly the same t, where the order
  // of sides is not reliable; kEscaped after the last crossing.
  template <class F>
  Walk walk(const Vec3& origin, const Vec3& dir, F&& on_hit) const {
    struct Crossing {
      double t;
      std::int32_t triangle;
      bool front, near_edge;
      bool operator>(const Crossing& o) const { return t > o.t; }
    };
    std::priority_queue<Crossing, std::vector<Crossing>, std::greater<Crossing>> pending;
    if (++stamp_counter_ == 0) {
      std::fill(stamp_.begin(), stamp_.end(), 0u);
      stamp_counter_ = 1;
    }
    const double edge_tol = 1e-9;
    const double t_tol = 1e-10 * diag_;
    double last_t = -std::numeric_limits<double>::infinity();
    Walk result = Walk::kEscaped;
    grid_.walk(origin, dir, [&](const std::int32_t* first, const std::int32_t* last, double t_exit) {
      for (const std::int32_t* q = first; q != last; ++q) {
        const std::int32_t tri = *q;
        if (stamp_[tri] == stamp_counter_) continue;
        stamp_[tri] = stamp_counter_;
        const auto& v = mesh_.triangles[tri];
        const Vec3& p0 = mesh_.points[v[0]];
        const Vec3 e1 = sub(mesh_.points[v[1]], p0), e2 = sub(mesh_.points[v[2]], p0);
        const Vec3 pv = cross(dir, e2);
        const double det = dot(e1, pv);
        if (std::abs(det) <= 1e-14 * norm(e1) * norm(e2)) continue;  // parallel to the plane
        const double inv = 1.0 / det;
        const Vec3 tv = sub(origin, p0);
        const double u = dot(tv, pv) * inv;
        if (u < -edge_tol || u > 1 + edge_tol) continue;
        const Vec3 qv = cross(tv, e1);
        const double w = dot(dir, qv) * inv;
        if (w < -edge_tol || u + w > 1 + edge_tol) continue;
        const double t = dot(e2, qv) * inv;
        if (t <= 0) continue;
        // det = dir . (e2 x e1) = -dir . normal: positive when arriving on the front side.
        pending.push({t, tri, det > 0, u < edge_tol || w < edge_tol || u + w > 1 - edge_tol});
      }
      while (!pending.empty() && pending.top().t <= t_exit) {
        const Crossing x = pending.top();
        pending.pop();
        if (x.near_edge || x.t - last_t <= t_tol || (!pending.empty() && pending.top().t - x.t <= t_tol)) {
          result = Walk::kAmbiguous;
          return false;
        }
        last_t = x.t;
        if (!on_hit(x.triangle, x.front)) {
          result = Walk::kStopped;
          return false;
        }
      }
      return true;
    });
    return result;
  }

 private:
  const SurfaceMesh& mesh_;
  Vec3 lo_, hi_;
  UniformGrid grid_;
  double diag_ = 1;
  mutable std::vector<std::uint32_t> stamp_;  // per triangle: last walk that tested it
  mutable std::uint32_t stamp_counter_ = 0;
};

Label cell_label(const SurfaceMesh& mesh, Index cell) { return mesh.labels[cell / 2][cell % 2]; }

}  // namespace

StatusOr<std::vector<RegionSeed>> find_region_seeds(const SurfaceMesh& mesh) {
  const Index nt = static_cast<Index>(mesh.triangles.size());
  if (mesh.labels.size() != mesh.triangles.size())
    return InvalidInput("find_region_seeds: labels size " + std::to_string(mesh.labels.size()) +
                        " != triangles " + std::to_string(mesh.triangles.size()));
  const Index np = static_cast<Index>(mesh.points.size());
  for (Index t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k)
      if (mesh.triangles[t][k] < 0 || mesh.triangles[t][k] >= np)
        return InvalidInput("find_region_seeds: triangle " + std::to_string(t) +
                            " has a vertex id out of range");
  std::vector<RegionSeed> seeds;
  if (nt == 0) return seeds;

  // Per-triangle geometry.
  std::vector<Vec3> unit_normal(nt);
  std::vector<double> area(nt), inradius(nt);
  for (Index t = 0; t < nt; ++t) {
    const auto& v = mesh.triangles[t];
    const Vec3 &a = mesh.points[v[0]], &b = mesh.points[v[1]], &c = mesh.points[v[2]];
    const Vec3 n = cross(sub(b, a), sub(c, a));
    const double len = norm(n);
    area[t] = 0.5 * len;
    unit_normal[t] = len > 0 ? mul(n, 1.0 / len) : Vec3{0, 0, 0};
    const double perimeter = norm(sub(b, a)) + norm(sub(c, b)) + norm(sub(a, c));
    inradius[t] = perimeter > 0 ? 2.0 * area[t] / perimeter : 0.0;
  }

  // Pass 1: wedges around edges: the cell-components are the side components
  // (core/side_components.h), numbered in order of their first cell.
  const SideComponents pieces = side_components(mesh);
  if (pieces.mixed_side >= 0)
    return InvalidInput(
        "find_region_seeds: labels " + std::to_string(pieces.mixed_with) + " and " +
        std::to_string(cell_label(mesh, pieces.mixed_side)) + " meet in one component without a surface "
        "between them (at triangle " + std::to_string(pieces.mixed_side / 2) +
        "); the surface is open or inconsistently labelled");
  std::vector<Index> comp_of(2 * nt);
  for (Index c = 0; c < 2 * nt; ++c) comp_of[c] = pieces.piece_of_side[c];
  const std::vector<Label>& comp_label = pieces.piece_label;
  std::vector<double> comp_volume(comp_label.size(), 0.0);
  const TriangleGrid grid(mesh);
  const Vec3 centre = mul(add(grid.lo(), grid.hi()), 0.5);
  for (Index c = 0; c < 2 * nt; ++c) {
    const auto& v = mesh.triangles[c / 2];
    const double vol6 = dot(sub(mesh.points[v[0]], centre),
                            cross(sub(mesh.points[v[1]], centre), sub(mesh.points[v[2]], centre)));
    comp_volume[comp_of[c]] += (c % 2 == 0 ? vol6 : -vol6) / 6.0;
  }
  const Index nc = static_cast<Index>(comp_label.size());

  // Cells of each component, largest triangle first (CSR by counting sort).
  std::vector<Index> by_area(nt);
  std::iota(by_area.begin(), by_area.end(), Index{0});
  std::stable_sort(by_area.begin(), by_area.end(),
                   [&](Index x, Index y) { return area[x] > area[y]; });
  std::vector<Index> comp_offsets(nc + 1, 0), comp_cells(2 * nt);
  for (Index c = 0; c < 2 * nt; ++c) ++comp_offsets[comp_of[c] + 1];
  for (Index i = 0; i < nc; ++i) comp_offsets[i + 1] += comp_offsets[i];
  {
    std::vector<Index> fill(comp_offsets.begin(), comp_offsets.end() - 1);
    for (Index t : by_area)
      for (Index side = 0; side < 2; ++side) comp_cells[fill[comp_of[2 * t + side]]++] = 2 * t + side;
  }

  // Pass 3: seed points.
  std::vector<Vec3> comp_seed(nc);
  for (Index comp = 0; comp < nc; ++comp) {
    bool placed = false;
    const Index first = comp_offsets[comp], last = std::min(comp_offsets[comp + 1], first + 64);
    for (Index q = first; q < last && !placed; ++q) {
      const Index cell = comp_cells[q];
      const Index t = cell / 2;
      if (area[t] <= 0) continue;
      const auto& v = mesh.triangles[t];
      const Vec3 centroid = mul(add(add(mesh.points[v[0]], mesh.points[v[1]]), mesh.points[v[2]]),
                                1.0 / 3.0);
      const Vec3 toward = cell % 2 == 1 ? unit_normal[t] : mul(unit_normal[t], -1.0);
      for (double delta : {0.25 * inradius[t], 1e-3 * std::sqrt(area[t]), 1e-5 * std::sqrt(area[t])}) {
        const Vec3 p = add(centroid, mul(toward, delta));
        bool clear = true;
        const Vec3 r{delta, delta, delta};
        grid.for_each_near(sub(p, r), add(p, r), [&](std::int32_t other) {
          if (!clear || other == t) return;
          const auto& w = mesh.triangles[other];
          const Vec3 cp = closest_point_on_triangle(p, mesh.points[w[0]], mesh.points[w[1]],
                                                    mesh.points[w[2]]);
          const Vec3 dv = sub(p, cp);
          if (dot(dv, dv) <= delta * delta * (1 + 1e-6)) clear = false;
        });
        if (clear) {
          comp_seed[comp] = p;
          placed = true;
          break;
        }
      }
    }
    if (!placed)
      return InvalidInput("find_region_seeds: could not place a seed in a component of label " +
                          std::to_string(comp_label[comp]) +
                          " (its triangles are degenerate or folded onto others)");
  }

  // Pass 4: nesting of negative cell-components. Node nc stands for the unbounded outside.
  DisjointSets volumes(nc + 1);
  static const Vec3 kDirections[] = {
      {0.8017, 0.4519, 0.3913},   {-0.6131, 0.7243, -0.3157}, {0.2879, -0.5311, 0.7969},
      {-0.4637, -0.6983, -0.5453}, {0.9127, -0.2711, -0.3057}, {-0.3251, 0.1879, 0.9268},
      {0.1533, 0.9602, -0.2334},  {-0.8813, -0.1447, 0.4499}, {0.5521, 0.2617, -0.7917},
      {-0.2069, -0.9431, 0.2603}, {0.3761, -0.8133, -0.4441}, {-0.7377, 0.5627, 0.3731}};
  // resolved[root]: the set holds a positive cell-component or the outside.
  std::vector<char> resolved(nc + 1, 0);
  for (Index comp = 0; comp < nc; ++comp) resolved[comp] = comp_volume[comp] >= 0;
  resolved[nc] = 1;
  auto unite = [&](Index a, Index b) {
    const char flag = resolved[volumes.find(a)] | resolved[volumes.find(b)];
    volumes.unite(a, b);
    resolved[volumes.find(a)] = flag;
  };
  for (Index comp = 0; comp < nc; ++comp) {
    if (resolved[volumes.find(comp)]) continue;
    for (const Vec3& d : kDirections) {
      const Vec3 dir = mul(d, 1.0 / norm(d));
      // Between two consecutive crossings the ray stays in one volumetric component: the side
      // it leaves and the side it reaches next belong together.
      Index current = comp;
      const TriangleGrid::Walk result =
          grid.walk(comp_seed[comp], dir, [&](std::int32_t tri, bool front) {
            unite(current, comp_of[2 * Index{tri} + (front ? 1 : 0)]);
            current = comp_of[2 * Index{tri} + (front ? 0 : 1)];
            return !resolved[volumes.find(comp)];
          });
      if (result == TriangleGrid::Walk::kEscaped) unite(current, nc);
      if (resolved[volumes.find(comp)]) break;
    }
    if (!resolved[volumes.find(comp)])
      return InvalidInput("find_region_seeds: could not find the component enclosing a shell of "
                          "label " + std::to_string(comp_label[comp]));
  }

  // Sets: check labels, sum volumes, emit one seed per bounded set.
  std::vector<Index> positive_of(nc + 1, -1);
  std::vector<double> set_volume(nc + 1, 0.0);
  std::vector<Label> set_label(nc + 1, 0);
  std::vector<char> set_seen(nc + 1, 0);
  const Index outer_root = volumes.find(nc);
  for (Index comp = 0; comp < nc; ++comp) {
    const Index r = volumes.find(comp);
    if (!set_seen[r]) {
      set_seen[r] = 1;
      set_label[r] = comp_label[comp];
    }
    if (set_label[r] != comp_label[comp] || (r == outer_root && comp_label[comp] != 0))
      return InvalidInput("find_region_seeds: a shell of label " + std::to_string(comp_label[comp]) +
                          " lies in a component of label " +
                          std::to_string(r == outer_root ? 0 : set_label[r]) +
                          "; the surface is open or inconsistently labelled");
    set_volume[r] += comp_volume[comp];
    if (comp_volume[comp] >= 0) {
      if (r == outer_root || positive_of[r] >= 0)
        return InternalError("find_region_seeds: inconsistent nesting of shells");
      positive_of[r] = comp;
    }
  }
  for (Index comp = 0; comp < nc; ++comp) {
    const Index r = volumes.find(comp);
    if (r == outer_root || positive_of[r] != comp) continue;
    RegionSeed seed;
    seed.point = comp_seed[comp];
    seed.label = comp_label[comp];
    seed.volume = set_volume[r];
    seeds.push_back(seed);
  }
  for (Index comp = 0; comp < nc; ++comp) {
    const Index r = volumes.find(comp);
    if (r != outer_root && positive_of[r] < 0)
      return InternalError("find_region_seeds: a set of shells has no outer boundary");
  }
  RegionSeed outside;
  const Vec3 extent = sub(grid.hi(), grid.lo());
  outside.point = add(grid.hi(), mul(extent, 0.5));
  for (int a = 0; a < 3; ++a) outside.point[a] += 1.0;
  outside.label = 0;
  outside.outer = true;
  outside.volume = 0;
  seeds.push_back(outside);
  return seeds;
}

}  // namespace labelmesh::core
