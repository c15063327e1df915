#include "labelmesh/meshing/simplify.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <numeric>
#include <set>
#include <tuple>
#include <vector>

#include "labelmesh/core/analytic_phantoms.h"
#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/phantom.h"
#include "labelmesh/core/region_seeds.h"
#include "labelmesh/core/smooth.h"
#include "labelmesh/meshing/repair.h"
#include "labelmesh/meshing/distance.h"
#include "labelmesh/meshing/edge_split.h"
#include "labelmesh/meshing/validate.h"

namespace labelmesh {
namespace {

using meshing::SimplifyOptions;
using meshing::simplify_surface;

// ---------------------------------------------------------------------------------------------
// Synthetic volumes.

LabelVolume make_volume(int nx, int ny, int nz, double spacing = 1.0) {
  LabelVolume v;
  v.dims = {nx, ny, nz};
  v.spacing = {spacing, spacing, spacing};
  v.origin = {3.0, -2.0, 1.5};
  v.labels.assign(v.voxel_count(), 0);
  return v;
}

// A ball of label 2 with a ball of label 1 inside (nested shells).
LabelVolume nested_balls(int n = 24) {
  LabelVolume v = make_volume(n, n, n);
  const double c = (n - 1) / 2.0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double r = std::sqrt((i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c));
        v.labels[v.index(i, j, k)] = r < 0.3 * n ? 1 : (r < 0.45 * n ? 2 : 0);
      }
  return v;
}

// A cube split into octants with labels 1..8: eight labels meet at its centre.
LabelVolume eight_octants(int n = 20, int margin = 2) {
  LabelVolume v = make_volume(n, n, n);
  const int lo = margin, hi = n - margin, mid = n / 2;
  for (int k = lo; k < hi; ++k)
    for (int j = lo; j < hi; ++j)
      for (int i = lo; i < hi; ++i)
        v.labels[v.index(i, j, k)] = 1 + (i >= mid) + 2 * (j >= mid) + 4 * (k >= mid);
  return v;
}

// A box of label 1 (x < mid) and 2 (x >= mid), crossed by a one-voxel thin sheet of label 3
// (constant y) through both halves.
LabelVolume thin_sheet(int n = 20) {
  LabelVolume v = make_volume(n, n, n);
  for (int k = 2; k < n - 2; ++k)
    for (int j = 2; j < n - 2; ++j)
      for (int i = 2; i < n - 2; ++i)
        v.labels[v.index(i, j, k)] = (j == n / 2) ? 3 : (i < n / 2 ? 1 : 2);
  return v;
}

SurfaceMesh extract(const LabelVolume& v, bool smooth) {
  auto r = core::extract_surface(v);
  EXPECT_TRUE(r.ok()) << r.status().message();
  SurfaceMesh m = std::move(r).value();
  if (smooth) {
    // Smoothed and repaired as the pipeline does.
    const std::vector<Vec3> raw = m.points;
    core::SmoothOptions so;
    EXPECT_TRUE(core::smooth_surface(m, so).ok());
    auto repaired = meshing::repair_self_intersections(m, raw);
    EXPECT_TRUE(repaired.ok()) << repaired.status().message();
  }
  return m;
}

// ---------------------------------------------------------------------------------------------
// Independent checks (written without the simplifier's data structures).

using EdgeKey = std::pair<std::int32_t, std::int32_t>;

std::map<EdgeKey, std::vector<std::int32_t>> edge_triangles(const SurfaceMesh& m) {
  std::map<EdgeKey, std::vector<std::int32_t>> e;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    for (int c = 0; c < 3; ++c) {
      std::int32_t a = m.triangles[t][c], b = m.triangles[t][(c + 1) % 3];
      if (a > b) std::swap(a, b);
      e[{a, b}].push_back(static_cast<std::int32_t>(t));
    }
  }
  return e;
}

// Positions of the vertices that must never move: kFrozen ones and the meeting points of junction
// curves (vertices with a number of junction edges other than 0 and 2). A junction edge is one
// whose triangles carry more than one distinct label pair.
std::vector<Vec3> fixed_positions(const SurfaceMesh& m) {
  std::vector<int> junction_degree(m.points.size(), 0);
  for (const auto& [e, tris] : edge_triangles(m)) {
    std::set<LabelPair> pairs;
    for (auto t : tris) pairs.insert(m.labels[t]);
    if (pairs.size() > 1) {
      ++junction_degree[e.first];
      ++junction_degree[e.second];
    }
  }
  std::vector<Vec3> out;
  for (std::size_t v = 0; v < m.points.size(); ++v) {
    const bool frozen = !m.node_classes.empty() && m.node_classes[v] == NodeClass::kFrozen;
    if (frozen || (junction_degree[v] != 0 && junction_degree[v] != 2)) out.push_back(m.points[v]);
  }
  return out;
}

// Interface patches: connected components of triangles of one label pair (through edges), with
// their Euler characteristic V - E + F, as a sorted list of (pair, euler).
std::vector<std::tuple<LabelPair, std::int64_t>> patches(const SurfaceMesh& m) {
  const std::size_t n = m.triangles.size();
  std::vector<std::int32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::int32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  const auto edges = edge_triangles(m);
  for (const auto& [e, tris] : edges) {
    for (std::size_t i = 0; i < tris.size(); ++i)
      for (std::size_t j = i + 1; j < tris.size(); ++j)
        if (m.labels[tris[i]] == m.labels[tris[j]]) parent[find(tris[i])] = find(tris[j]);
  }
  std::map<std::int32_t, std::set<std::int32_t>> verts;
  std::map<std::int32_t, std::set<EdgeKey>> es;
  std::map<std::int32_t, std::int64_t> faces;
  for (std::size_t t = 0; t < n; ++t) {
    const std::int32_t root = find(static_cast<std::int32_t>(t));
    ++faces[root];
    for (int c = 0; c < 3; ++c) {
      std::int32_t a = m.triangles[t][c], b = m.triangles[t][(c + 1) % 3];
      verts[root].insert(a);
      es[root].insert({std::min(a, b), std::max(a, b)});
    }
  }
  std::vector<std::tuple<LabelPair, std::int64_t>> out;
  for (const auto& [root, f] : faces) {
    out.emplace_back(m.labels[root], static_cast<std::int64_t>(verts[root].size()) -
                                          static_cast<std::int64_t>(es[root].size()) + f);
  }
  std::sort(out.begin(), out.end());
  return out;
}

double min_angle_deg(const SurfaceMesh& m) {
  double worst = 180;
  for (const auto& t : m.triangles) {
    for (int c = 0; c < 3; ++c) {
      const Vec3& p = m.points[t[c]];
      const Vec3& q = m.points[t[(c + 1) % 3]];
      const Vec3& r = m.points[t[(c + 2) % 3]];
      const Vec3 a{q[0] - p[0], q[1] - p[1], q[2] - p[2]}, b{r[0] - p[0], r[1] - p[1], r[2] - p[2]};
      const double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
      const double la = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
      const double lb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
      worst = std::min(worst, std::acos(std::clamp(d / (la * lb), -1.0, 1.0)) * 180 / M_PI);
    }
  }
  return worst;
}

// The node class a vertex should have given the labels of its triangles (kFrozen kept as is).
std::vector<NodeClass> derived_classes(const SurfaceMesh& m) {
  std::vector<std::set<Label>> labels(m.points.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (auto v : m.triangles[t]) labels[v].insert({m.labels[t][0], m.labels[t][1]});
  std::vector<NodeClass> out(m.points.size());
  for (std::size_t v = 0; v < m.points.size(); ++v) {
    const bool bg = labels[v].count(0) > 0;
    if (m.node_classes[v] == NodeClass::kFrozen)
      out[v] = NodeClass::kFrozen;
    else if (labels[v].size() <= 2)
      out[v] = bg ? NodeClass::kDomain : NodeClass::kInterface;
    else
      out[v] = bg ? NodeClass::kDomainJunction : NodeClass::kJunction;
  }
  return out;
}

struct Tolerances {
  double volume_rel = 0.03;  // per-label enclosed volume, relative
  double hausdorff = 0;      // mm; 0 = not checked
};

// Simplifies a copy of `before` and checks every invariant; returns the result.
SurfaceMesh simplify_and_check(const SurfaceMesh& before, const SimplifyOptions& options,
                               const Tolerances& tol) {
  SurfaceMesh after = before;
  auto rep = simplify_surface(after, options);
  EXPECT_TRUE(rep.ok()) << rep.status().message();
  if (!rep.ok()) return after;
  EXPECT_EQ(rep->triangles_before, static_cast<std::int64_t>(before.triangles.size()));
  if (std::getenv("LABELMESH_SIMPLIFY_VERBOSE")) {
    std::printf("triangles %lld -> %lld, collapses %lld, rejected topology %lld geometry %lld, "
                "min angle %.2f, max error %.4g\n",
                (long long)rep->triangles_before, (long long)rep->triangles_after,
                (long long)rep->collapses, (long long)rep->rejected_topology,
                (long long)rep->rejected_geometry, rep->min_angle_deg_after,
                rep->max_collapse_error);
  }
  EXPECT_EQ(rep->triangles_after, static_cast<std::int64_t>(after.triangles.size()));
  EXPECT_LT(after.triangles.size(), before.triangles.size());
  EXPECT_EQ(after.labels.size(), after.triangles.size());
  EXPECT_EQ(after.node_classes.size(), after.points.size());

  // Compacted: every point used.
  std::vector<char> used(after.points.size(), 0);
  for (const auto& t : after.triangles)
    for (auto v : t) used[v] = 1;
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0) << "unused points";

  // Every region closed and consistently oriented.
  for (const auto& [label, open] : core::open_edges_per_label(after))
    EXPECT_EQ(open, 0) << "label " << label << " is open";
  // Every label pair still present, none new.
  std::set<LabelPair> pairs_before, pairs_after;
  for (const auto& [p, n] : core::triangles_per_label_pair(before)) pairs_before.insert(p);
  for (const auto& [p, n] : core::triangles_per_label_pair(after)) pairs_after.insert(p);
  EXPECT_EQ(pairs_before, pairs_after);
  // Every interface patch kept with its topology.
  EXPECT_EQ(patches(before), patches(after));
  // Volumes.
  const auto vb = core::enclosed_volume_per_label(before);
  const auto va = core::enclosed_volume_per_label(after);
  for (const auto& [label, vol] : vb) {
    EXPECT_TRUE(va.count(label)) << "label " << label << " vanished";
    if (!va.count(label)) continue;
    EXPECT_NEAR(va.at(label), vol, tol.volume_rel * std::abs(vol)) << "label " << label;
  }
  // No self-intersection, no degenerate triangle.
  EXPECT_TRUE(meshing::find_self_intersections(after, 1).empty()) << "self-intersections";
  EXPECT_TRUE(meshing::find_degenerate_triangles(after).empty());
  // Minimum angle guard (the input's own worst angle is allowed if it was already below).
  const double guard = std::min(options.min_angle_deg, min_angle_deg(before));
  EXPECT_GE(min_angle_deg(after), guard - 1e-9);
  EXPECT_NEAR(rep->min_angle_deg_after, min_angle_deg(after), 1e-6);
  // Fixed vertices kept at their positions.
  std::set<Vec3> positions(after.points.begin(), after.points.end());
  for (const auto& p : fixed_positions(before)) {
    EXPECT_TRUE(positions.count(p)) << "fixed vertex at " << p[0] << " " << p[1] << " " << p[2]
                                    << " moved or removed";
  }
  // Node classes still match the labels around each vertex.
  const auto derived = derived_classes(after);
  std::int64_t wrong = 0;
  for (std::size_t v = 0; v < after.points.size(); ++v) wrong += derived[v] != after.node_classes[v];
  EXPECT_EQ(wrong, 0) << "vertices whose node class no longer fits their triangles";
  if (tol.hausdorff > 0) {
    const auto h = meshing::hausdorff_distance(before, after);
    EXPECT_LT(h.symmetric, tol.hausdorff);
  }
  return after;
}

// ---------------------------------------------------------------------------------------------
// Hand-made surfaces.

// Octahedron subdivided `levels` times and projected on the sphere of radius `r`, label {1, 0}.
SurfaceMesh octa_sphere(int levels, double r) {
  SurfaceMesh m;
  m.points = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  m.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                 {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int l = 0; l < levels; ++l) {
    std::map<EdgeKey, std::int32_t> mid;
    auto midpoint = [&](std::int32_t a, std::int32_t b) {
      const EdgeKey k{std::min(a, b), std::max(a, b)};
      auto it = mid.find(k);
      if (it != mid.end()) return it->second;
      const Vec3& p = m.points[a];
      const Vec3& q = m.points[b];
      m.points.push_back({(p[0] + q[0]) / 2, (p[1] + q[1]) / 2, (p[2] + q[2]) / 2});
      return mid[k] = static_cast<std::int32_t>(m.points.size() - 1);
    };
    std::vector<Triangle> next;
    for (const auto& t : m.triangles) {
      const auto a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      next.push_back({t[0], a, c});
      next.push_back({a, t[1], b});
      next.push_back({c, b, t[2]});
      next.push_back({a, b, c});
    }
    m.triangles = std::move(next);
  }
  for (auto& p : m.points) {
    const double l = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    for (auto& x : p) x *= r / l;
  }
  m.labels.assign(m.triangles.size(), LabelPair{1, 0});
  m.node_classes.assign(m.points.size(), NodeClass::kDomain);
  return m;
}

TEST(Simplify, SpecksKeepTheSignOfTheirVolume) {
  // A noisy two-label block (one-voxel specks of each label in the other, some touching each
  // other diagonally) simplified hard: no speck may turn inside out. An inverted speck is closed,
  // consistently oriented and intersection-free, so only its volume tells: region seeds (which
  // TetGen needs) then find it nested in the wrong label.
  LabelVolume vol;
  vol.dims = {20, 20, 20};
  vol.spacing = {2, 2, 3};
  vol.labels.assign(20 * 20 * 20, 0);
  std::uint32_t state = 3;  // fails without the simplifier's small-piece guard
  auto next = [&] { return state = state * 1664525u + 1013904223u; };
  for (int z = 2; z < 18; ++z)
    for (int y = 2; y < 18; ++y)
      for (int x = 2; x < 18; ++x) {
        Label l = x < 10 ? 2 : 3;
        if (next() % 9 == 0) l = 5 - l;  // a speck of the other label
        vol.labels[x + 20 * (y + 20 * z)] = l;
      }
  const SurfaceMesh before = extract(vol, true);
  ASSERT_TRUE(core::find_region_seeds(before).ok());
  SimplifyOptions o;
  o.target_ratio = 0.02;
  SurfaceMesh after = before;
  auto rep = simplify_surface(after, o);
  ASSERT_TRUE(rep.ok()) << rep.status().message();
  EXPECT_LT(after.triangles.size(), before.triangles.size() / 2);
  auto seeds = core::find_region_seeds(after);
  EXPECT_TRUE(seeds.ok()) << seeds.status().message();
  // Every closed piece of each label keeps the sign of its volume: per label, the enclosed
  // volume stays positive and within a fifth of what it was.
  const auto vb = core::enclosed_volume_per_label(before), va = core::enclosed_volume_per_label(after);
  for (const auto& [label, v] : vb) {
    ASSERT_TRUE(va.count(label));
    EXPECT_NEAR(va.at(label), v, 0.2 * v) << "label " << label;
  }
}

TEST(Simplify, OctaSphereReachesTargetAndStaysClose) {
  const SurfaceMesh before = octa_sphere(5, 10.0);  // 8192 triangles
  SimplifyOptions o;
  o.target_ratio = 0.1;
  Tolerances tol;
  tol.volume_rel = 0.03;
  tol.hausdorff = 0.5;
  const SurfaceMesh after = simplify_and_check(before, o, tol);
  EXPECT_LE(after.triangles.size(), before.triangles.size() / 10);
  EXPECT_GT(after.triangles.size(), before.triangles.size() / 20);
}

TEST(Simplify, TargetTrianglesAndRatioStricterWins) {
  const SurfaceMesh before = octa_sphere(4, 5.0);  // 2048 triangles
  SurfaceMesh a = before;
  SimplifyOptions o;
  o.target_ratio = 0.5;
  o.target_triangles = 300;
  auto r = simplify_surface(a, o);
  ASSERT_TRUE(r.ok());
  EXPECT_LE(r->triangles_after, 300);
  EXPECT_GE(r->triangles_after, 290);
  EXPECT_EQ(r->triangles_after, static_cast<std::int64_t>(a.triangles.size()));
  EXPECT_GT(r->collapses, 0);
}

TEST(Simplify, MaxErrorBoundsTheDeviation) {
  const SurfaceMesh before = octa_sphere(5, 10.0);
  SurfaceMesh a = before;
  SimplifyOptions o;
  o.target_ratio = 0.01;
  o.max_error = 0.02;
  auto r = simplify_surface(a, o);
  ASSERT_TRUE(r.ok());
  EXPECT_LE(r->max_collapse_error, 0.02);
  // The error bound stops it well before the target, and the surface stays within a few bounds.
  EXPECT_GT(r->triangles_after, static_cast<std::int64_t>(before.triangles.size() / 100));
  EXPECT_LT(r->triangles_after, static_cast<std::int64_t>(before.triangles.size()));
  EXPECT_LT(meshing::hausdorff_distance(before, a).symmetric, 0.2);
}

// max_error bounds an RMS: far below the triangle target a collapse can take off a narrow bump
// whose few planes weigh little. max_deviation keeps every input vertex within the bound of the
// result, in one piece and in slabs (the original points are carried into the last run).
TEST(Simplify, MaxDeviationKeepsEveryInputVertexClose) {
  const LabelVolume vol = core::make_liver_phantom(48);
  const SurfaceMesh before = extract(vol, true);
  const double bound = 0.3 * vol.spacing[0];
  meshing::HausdorffOptions vertices;
  vertices.sample_triangles = false;
  SimplifyOptions o;
  o.target_ratio = 0.02;
  o.max_error = 0;
  SurfaceMesh free_run = before;
  ASSERT_TRUE(simplify_surface(free_run, o).ok());
  const double unguarded = meshing::hausdorff_distance(before, free_run, vertices).a_to_b;
  EXPECT_GT(unguarded, 1.5 * bound) << "the case must need the guard";
  for (const std::int64_t blocks : {std::int64_t{0}, std::int64_t{6000}}) {
    SimplifyOptions g = o;
    g.max_deviation = bound;
    g.block_triangles = blocks;
    Tolerances tol;
    tol.volume_rel = 0.06;  // at 2% of the triangles the vessel (label 9) loses 5% (the pipeline restores it after)
    const SurfaceMesh after = simplify_and_check(before, g, tol);
    SurfaceMesh again = before;
    auto r = simplify_surface(again, g);
    ASSERT_TRUE(r.ok());
    EXPECT_GT(r->rejected_deviation, 0);
    if (blocks > 0) EXPECT_GT(r->blocks, 1);
    const double d = meshing::hausdorff_distance(before, after, vertices).a_to_b;
    EXPECT_LE(d, bound * (1 + 1e-9)) << "blocks " << blocks;
    std::printf("input vertices to the result: %.3f mm unguarded, %.3f mm with a bound of %.3f mm (%zu -> %zu triangles)\n",
                unguarded, d, bound, before.triangles.size(), after.triangles.size());
  }
}

TEST(Simplify, RejectsBadInputAndOptions) {
  SurfaceMesh m = octa_sphere(1, 1.0);
  SimplifyOptions o;
  o.target_ratio = 1.5;
  EXPECT_EQ(simplify_surface(m, o).status().code(), StatusCode::kInvalidArgument);
  o = SimplifyOptions{};
  o.min_angle_deg = 70;
  EXPECT_EQ(simplify_surface(m, o).status().code(), StatusCode::kInvalidArgument);
  SurfaceMesh bad = m;
  bad.labels.pop_back();
  EXPECT_EQ(simplify_surface(bad, SimplifyOptions{}).status().code(), StatusCode::kInvalidInput);
  bad = m;
  bad.triangles[0][1] = 1000;
  EXPECT_EQ(simplify_surface(bad, SimplifyOptions{}).status().code(), StatusCode::kInvalidInput);
}

TEST(Simplify, DeterministicAndReportsProgress) {
  const SurfaceMesh before = extract(nested_balls(16), true);
  SurfaceMesh a = before, b = before;
  std::vector<double> fractions;
  auto ra = simplify_surface(a, SimplifyOptions{}, [&](double f) { fractions.push_back(f); });
  auto rb = simplify_surface(b, SimplifyOptions{});
  ASSERT_TRUE(ra.ok() && rb.ok());
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.labels, b.labels);
  ASSERT_FALSE(fractions.empty());
  EXPECT_EQ(fractions.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
}

TEST(Simplify, FrozenVerticesNeverMove) {
  SurfaceMesh before = octa_sphere(4, 5.0);
  // Freeze every 7th vertex.
  for (std::size_t v = 0; v < before.points.size(); v += 7) before.node_classes[v] = NodeClass::kFrozen;
  SimplifyOptions o;
  o.target_ratio = 0.2;
  simplify_and_check(before, o, Tolerances{});
}

// ---------------------------------------------------------------------------------------------
// Extracted surfaces.

TEST(Simplify, NestedShellsHard) {
  const SurfaceMesh before = extract(nested_balls(24), true);
  SimplifyOptions o;
  o.target_ratio = 0.02;
  Tolerances tol;
  tol.volume_rel = 0.04;
  simplify_and_check(before, o, tol);
}

TEST(Simplify, NestedShellsRatio10PercentWithinOneVoxel) {
  const SurfaceMesh before = extract(nested_balls(24), true);
  SimplifyOptions o;
  o.target_ratio = 0.1;
  Tolerances tol;
  tol.volume_rel = 0.02;
  tol.hausdorff = 1.0;  // voxel size
  const SurfaceMesh after = simplify_and_check(before, o, tol);
  EXPECT_LE(after.triangles.size(), before.triangles.size() / 10 + 1);
}

// A one-voxel-thin spherical shell (26^3 grid), smoothed, and options that simplify it hard: its
// inner and outer surfaces are a voxel apart, so collapses keep running into each other.
SurfaceMesh thin_shell() {
  const int n = 26;
  LabelVolume v = make_volume(n, n, n);
  const double c = (n - 1) / 2.0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double r = std::sqrt((i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c));
        v.labels[v.index(i, j, k)] = (r > 10 && r < 11.2) ? 1 : 0;
      }
  return extract(v, true);
}
SimplifyOptions thin_shell_options() {
  SimplifyOptions o;
  o.target_ratio = 0.01;
  o.max_normal_change_deg = 170;
  o.min_angle_deg = 0;
  return o;
}

// A one-voxel-thin spherical shell: its inner and outer surfaces are a voxel apart, so hard
// simplification keeps running into the intersection guard.
TEST(Simplify, ThinShellNeedsTheIntersectionGuard) {
  const SurfaceMesh before = thin_shell();
  SimplifyOptions o = thin_shell_options();
  SurfaceMesh checked = before;
  auto r = simplify_surface(checked, o);
  ASSERT_TRUE(r.ok());
  EXPECT_GT(r->rejected_intersection, 0);
  EXPECT_TRUE(meshing::find_self_intersections(checked, 1).empty());
  for (const auto& [label, open] : core::open_edges_per_label(checked)) EXPECT_EQ(open, 0);
  // The same run without the guard does produce intersections (so the check above can fail).
  SurfaceMesh unchecked = before;
  o.check_self_intersections = false;
  ASSERT_TRUE(simplify_surface(unchecked, o).ok());
  EXPECT_FALSE(meshing::find_self_intersections(unchecked, 1).empty());
}

// In blocks, the probe blocks run first without the per-collapse search and are checked as a
// whole afterwards; on the thin shell that check finds crossings, those blocks run again with
// the search and so do all the others, so the result is as free of them as in one piece.
TEST(Simplify, ThinShellInBlocksIsSearchedAgainWhereTheBlockCheckFindsCrossings) {
  const SurfaceMesh before = thin_shell();
  SimplifyOptions o = thin_shell_options();
  o.block_triangles = static_cast<std::int64_t>(before.triangles.size()) / 4;
  SurfaceMesh mesh = before;
  auto r = simplify_surface(mesh, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_GE(r->blocks, 4);
  EXPECT_GT(r->blocks_searched_again, 0);
  EXPECT_LT(r->blocks_searched_again, r->blocks + 1);
  EXPECT_TRUE(meshing::find_self_intersections(mesh, 1).empty());
  for (const auto& [label, open] : core::open_edges_per_label(mesh)) EXPECT_EQ(open, 0);
}

// A thin shell at one end of a long volume and a solid ball at the other: only the blocks over
// the shell have close sheets. Their first results cross themselves, and they run again
// searching only around those crossings (zones); that suffices, so no block searches everywhere
// and the ball's blocks never search. The last run searches everywhere, as some block crossed.
// The result is as free of crossings as in one piece, and the same on 1 and 2 threads.
TEST(Simplify, BlocksThatCrossRunAgainSearchingOnlyAroundTheirCrossings) {
  LabelVolume v = make_volume(64, 26, 26);
  for (int k = 0; k < 26; ++k)
    for (int j = 0; j < 26; ++j)
      for (int i = 0; i < 64; ++i) {
        auto r = [&](double cx) { return std::sqrt((i - cx) * (i - cx) + (j - 12.5) * (j - 12.5) + (k - 12.5) * (k - 12.5)); };
        v.labels[v.index(i, j, k)] = (r(12.5) > 10 && r(12.5) < 11.2) || r(50.5) < 10 ? 1 : 0;
      }
  const SurfaceMesh before = extract(v, true);
  SimplifyOptions o = thin_shell_options();
  o.max_normal_change_deg = 60;  // the ball's blocks fold without it
  o.block_triangles = static_cast<std::int64_t>(before.triangles.size()) / 6;
  std::vector<Vec3> first;
  for (const int threads : {1, 2}) {
    SCOPED_TRACE(testing::Message() << threads << " threads");
    o.threads = threads;
    SurfaceMesh mesh = before;
    auto r = simplify_surface(mesh, o);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_GE(r->blocks, 6);
    EXPECT_GE(r->blocks_searched_again, 1);
    EXPECT_LT(r->blocks_searched_again, r->blocks);
    EXPECT_EQ(r->full_search_runs, 1);  // the last run
    EXPECT_GT(r->search_zones, 0);
    EXPECT_GT(r->rejected_intersection, 0);
    EXPECT_TRUE(meshing::find_self_intersections(mesh, 1).empty());
    for (const auto& [label, open] : core::open_edges_per_label(mesh)) EXPECT_EQ(open, 0);
    if (first.empty()) first = mesh.points;
    else EXPECT_EQ(mesh.points, first);
  }
  // Without the search anywhere the same run crosses itself (so the check above can fail).
  SurfaceMesh unchecked = before;
  o.check_self_intersections = false;
  ASSERT_TRUE(simplify_surface(unchecked, o).ok());
  EXPECT_FALSE(meshing::find_self_intersections(unchecked, 1).empty());
}

// Where no sheets are close (the liver phantom's segments touch, with no gaps), the probe blocks
// pass their check, so every block, of both passes, and the last run go without the per-collapse
// search; the result is still free of crossings.
TEST(Simplify, BlocksWithoutCloseSheetsSkipThePerCollapseSearch) {
  const SurfaceMesh before = extract(core::make_liver_phantom(48), true);
  SimplifyOptions o;  // the pipeline's bounds, in voxels of 200 / 48 mm
  const double voxel = 200.0 / 48;
  o.target_ratio = 0.1;
  o.max_error = 0.5 * voxel;
  o.max_deviation = 0.35 * voxel;
  o.min_angle_deg = 20;
  o.block_triangles = static_cast<std::int64_t>(before.triangles.size()) / 8;
  SurfaceMesh mesh = before;
  auto r = simplify_surface(mesh, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_GE(r->blocks, 8);
  EXPECT_GE(r->blocks_second_pass, 2);
  EXPECT_EQ(r->blocks_searched_again, 0);
  EXPECT_EQ(r->last_run_searched_again, 0);
  EXPECT_EQ(r->rejected_intersection, 0);
  EXPECT_TRUE(meshing::find_self_intersections(mesh, 1).empty());
  for (const auto& [label, open] : core::open_edges_per_label(mesh)) EXPECT_EQ(open, 0);
}

// When no block had to search, the runs after the first pass (the second pass' blocks, the last
// run) go without the search too, and each is checked as a whole. On the thin shell at 35%, the
// first pass' blocks (which stop at 70%) pass their checks:
// - without the second pass, the last run's result crosses itself: it is run again with the
//   search; at 18% it passes, and no search ran anywhere (none refused a collapse);
// - with it, a second pass' block crosses itself and runs again with the search, and so does the
//   last run from the start.
// Every result is as free of crossings as in one piece.
TEST(Simplify, ThinShellsLaterRunsAreSearchedAgainWhereTheirChecksFindCrossings) {
  const SurfaceMesh before = thin_shell();
  for (const bool second_pass : {false, true}) {
    for (const double ratio : {0.35, 0.18}) {
      if (second_pass && ratio < 0.3) continue;
      SCOPED_TRACE(testing::Message() << "ratio " << ratio << ", second pass " << second_pass);
      SimplifyOptions o = thin_shell_options();
      o.target_ratio = ratio;
      o.block_triangles = static_cast<std::int64_t>(before.triangles.size()) / 4;
      o.second_pass = second_pass;
      SurfaceMesh mesh = before;
      auto r = simplify_surface(mesh, o);
      ASSERT_TRUE(r.ok()) << r.status().message();
      EXPECT_GE(r->blocks, 4);
      EXPECT_EQ(r->blocks_searched_again - r->second_pass_searched_again, 0);  // the first pass
      if (second_pass) {
        EXPECT_GE(r->blocks_second_pass, 2);
        EXPECT_GE(r->second_pass_searched_again, 1);
        EXPECT_EQ(r->last_run_searched_again, 0);
        EXPECT_GT(r->rejected_intersection, 0);
      } else if (ratio > 0.3) {
        EXPECT_EQ(r->blocks_second_pass, 0);
        EXPECT_EQ(r->last_run_searched_again, 1);
        EXPECT_GT(r->rejected_intersection, 0);
      } else {
        EXPECT_EQ(r->last_run_searched_again, 0);
        EXPECT_EQ(r->rejected_intersection, 0);
      }
      EXPECT_LE(mesh.triangles.size(), static_cast<std::size_t>(ratio * double(before.triangles.size())) + 1);
      EXPECT_TRUE(meshing::find_self_intersections(mesh, 1).empty());
      for (const auto& [label, open] : core::open_edges_per_label(mesh)) EXPECT_EQ(open, 0);
    }
  }
}

TEST(Simplify, EightLabelsMeetingInOnePointHard) {
  const SurfaceMesh before = extract(eight_octants(20), true);
  SimplifyOptions o;
  o.target_ratio = 0.02;
  const SurfaceMesh after = simplify_and_check(before, o, Tolerances{});
  // All 8 labels keep closed, positive volumes.
  EXPECT_EQ(core::surface_labels(after).size(), 8u);
}

// The raw (unsmoothed) surface of boxes: plane faces, so collapses inside the faces and along
// the straight junction lines cost nothing and keep volume and shape exactly.
TEST(Simplify, EightLabelsRawSurface) {
  const SurfaceMesh before = extract(eight_octants(16), false);
  SimplifyOptions o;
  o.target_ratio = 0.05;
  Tolerances tol;
  tol.volume_rel = 1e-9;
  tol.hausdorff = 1e-9;
  simplify_and_check(before, o, tol);
}

// With crease detection the box corners and edges are kept, so even 2 % keeps volumes and shape
// exactly.
TEST(Simplify, EightLabelsRawSurfaceWithCreasesHard) {
  const SurfaceMesh before = extract(eight_octants(16), false);
  SimplifyOptions o;
  o.target_ratio = 0.02;
  o.crease_angle_deg = 45;
  Tolerances tol;
  tol.volume_rel = 1e-9;
  tol.hausdorff = 1e-9;
  const SurfaceMesh after = simplify_and_check(before, o, tol);
  // The 8 corners of the big cube are kept.
  std::set<Vec3> positions(after.points.begin(), after.points.end());
  const double lo = 2 - 0.5, hi = 14 - 0.5;  // voxel faces of the labelled block, in index units
  for (int c = 0; c < 8; ++c) {
    const Vec3 corner{3.0 + ((c & 1) ? hi : lo), -2.0 + ((c & 2) ? hi : lo),
                      1.5 + ((c & 4) ? hi : lo)};
    EXPECT_TRUE(positions.count(corner)) << "corner " << c;
  }
}

// Beyond that it has to cut box corners (vertices where three faces of one region meet are not
// junctions); the guards still hold.
TEST(Simplify, EightLabelsRawSurfaceHard) {
  const SurfaceMesh before = extract(eight_octants(16), false);
  SimplifyOptions o;
  o.target_ratio = 0.02;
  Tolerances tol;
  tol.volume_rel = 0.25;
  simplify_and_check(before, o, tol);
}

TEST(Simplify, ThinSheetAcrossTwoLabelsHard) {
  const SurfaceMesh before = extract(thin_sheet(20), true);
  SimplifyOptions o;
  o.target_ratio = 0.02;
  Tolerances tol;
  // The windowed-sinc smoothed sheet is round at its rim; at 2% of the triangles it loses 5.2%
  // (it lost under 5% of the flatter Taubin-smoothed one).
  tol.volume_rel = 0.06;
  simplify_and_check(before, o, tol);
}

TEST(Simplify, LiverPhantomHard) {
  // 81000 triangles, 9 labels; at 2 % the thin vessel keeps too few triangles to hold its
  // volume, so the ratio is 4 % here.
  const SurfaceMesh before = extract(core::make_liver_phantom(64), true);
  SimplifyOptions o;
  o.target_ratio = 0.04;
  Tolerances tol;
  tol.volume_rel = 0.04;
  simplify_and_check(before, o, tol);
}

TEST(Simplify, LiverPhantomRatio10PercentWithinOneVoxel) {
  const LabelVolume vol = core::make_liver_phantom(40);
  const SurfaceMesh before = extract(vol, true);
  SimplifyOptions o;
  o.target_ratio = 0.1;
  Tolerances tol;
  tol.volume_rel = 0.03;
  tol.hausdorff = vol.spacing[0];
  simplify_and_check(before, o, tol);
}

// ---------------------------------------------------------------------------------------------
// Block-wise simplification (SimplifyOptions::block_triangles; simplify/blocks.h).

TEST(SimplifyBlocks, LiverPhantomInSlabsKeepsEveryGuarantee) {
  // 81000 triangles in 9 slabs: every guarantee of the one-piece run (closed regions, label pairs,
  // patches, volumes, no self-intersection, angle guard, fixed vertices, node classes) holds, and
  // the result stays as close to the input as the one-piece run's.
  const SurfaceMesh before = extract(core::make_liver_phantom(64), true);
  SimplifyOptions o;
  o.target_ratio = 0.1;
  o.block_triangles = 9000;
  Tolerances tol;
  tol.volume_rel = 0.03;
  tol.hausdorff = 1.0;
  SurfaceMesh blocked = before;
  auto rb = simplify_surface(blocked, o);
  ASSERT_TRUE(rb.ok()) << rb.status().message();
  EXPECT_GE(rb->blocks, 8);
  EXPECT_GE(rb->blocks_second_pass, 2);  // the second pass, cut between the first's slabs, too
  const SurfaceMesh checked = simplify_and_check(before, o, tol);
  EXPECT_EQ(checked.triangles, blocked.triangles);
  // The target is met as in one piece (the last run sees the whole surface; a collapse removes up
  // to two triangles, or more where several patches share the edge).
  const auto target = static_cast<std::int64_t>(std::floor(0.1 * double(before.triangles.size())));
  EXPECT_LE(rb->triangles_after, target);
  EXPECT_GE(rb->triangles_after, target - 4);
  SurfaceMesh whole = before;
  SimplifyOptions one = o;
  one.block_triangles = 0;
  auto rw = simplify_surface(whole, one);
  ASSERT_TRUE(rw.ok());
  EXPECT_EQ(rw->blocks, 1);
  const double h_blocked = meshing::hausdorff_distance(before, blocked).symmetric;
  const double h_whole = meshing::hausdorff_distance(before, whole).symmetric;
  std::printf("Hausdorff to the input: in slabs %.3f mm, in one piece %.3f mm\n", h_blocked, h_whole);
  EXPECT_LT(h_blocked, 1.5 * h_whole + 0.05) << "blocked " << h_blocked << " mm, whole " << h_whole << " mm";
}

TEST(SimplifyBlocks, NestedShellsAndEightLabelsInSlabs) {
  // Slab cuts through thin shells and through the point where eight labels meet.
  SimplifyOptions o;
  o.target_ratio = 0.1;
  o.block_triangles = 3000;
  Tolerances tol;
  tol.volume_rel = 0.03;
  tol.hausdorff = 1.0;
  simplify_and_check(extract(nested_balls(24), true), o, tol);
  simplify_and_check(extract(eight_octants(20), true), o, tol);
  simplify_and_check(extract(thin_sheet(20), true), o, tol);
}

TEST(SimplifyBlocks, SameResultForAnyThreadCount) {
  const SurfaceMesh before = extract(core::make_liver_phantom(40), true);
  SimplifyOptions o;
  o.block_triangles = 4000;
  std::vector<SurfaceMesh> out;
  for (int threads : {1, 2, 5}) {
    SurfaceMesh m = before;
    o.threads = threads;
    auto r = simplify_surface(m, o);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_GT(r->blocks, 1);
    EXPECT_GE(r->blocks_second_pass, 2);
    out.push_back(std::move(m));
  }
  for (std::size_t i = 1; i < out.size(); ++i) {
    EXPECT_EQ(out[i].points, out[0].points);
    EXPECT_EQ(out[i].triangles, out[0].triangles);
    EXPECT_EQ(out[i].labels, out[0].labels);
    EXPECT_EQ(out[i].node_classes, out[0].node_classes);
  }
}

TEST(SimplifyBlocks, MaxErrorHoldsAcrossTheSeams) {
  // The last run measures against the original planes (quadrics carried over from the blocks),
  // so the error bound holds for the whole run, not per phase.
  const SurfaceMesh before = octa_sphere(6, 10.0);  // 32768 triangles
  SurfaceMesh a = before;
  SimplifyOptions o;
  o.target_ratio = 0.01;
  o.max_error = 0.02;
  o.block_triangles = 4000;
  auto r = simplify_surface(a, o);
  ASSERT_TRUE(r.ok());
  EXPECT_GT(r->blocks, 1);
  EXPECT_LE(r->max_collapse_error, 0.02);
  EXPECT_LT(meshing::hausdorff_distance(before, a).symmetric, 0.2);
  EXPECT_LT(r->triangles_after, static_cast<std::int64_t>(before.triangles.size()));
}

// ---------------------------------------------------------------------------------------------
// Sizing (meshing/sizing.h): long edges split, short ones collapsed, per label.

double edge_length(const SurfaceMesh& m, std::int32_t a, std::int32_t b) {
  const Vec3 &p = m.points[a], &q = m.points[b];
  return std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
}

// Median length of the edges of the triangles for which `select(pair)` holds.
template <class Select>
double median_edge(const SurfaceMesh& m, Select select) {
  std::vector<double> len;
  for (const auto& [e, tris] : edge_triangles(m)) {
    bool any = false;
    for (auto t : tris) any = any || select(m.labels[t]);
    if (any) len.push_back(edge_length(m, e.first, e.second));
  }
  EXPECT_FALSE(len.empty());
  if (len.empty()) return 0;
  std::nth_element(len.begin(), len.begin() + len.size() / 2, len.end());
  return len[len.size() / 2];
}

std::map<LabelPair, double> area_per_pair(const SurfaceMesh& m) {
  std::map<LabelPair, double> out;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const Vec3 &a = m.points[m.triangles[t][0]], &b = m.points[m.triangles[t][1]], &c = m.points[m.triangles[t][2]];
    const Vec3 u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const Vec3 n{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    out[m.labels[t]] += 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  }
  return out;
}

// `after` is `before` only sampled more finely (edge splits): closed regions, the same patches,
// volumes and areas per label pair, no intersection or degenerate triangle, every fixed point
// kept, and node classes that fit their triangles.
void expect_same_surface_sampled_finer(const SurfaceMesh& before, const SurfaceMesh& after) {
  for (const auto& [label, open] : core::open_edges_per_label(after)) EXPECT_EQ(open, 0) << "label " << label;
  EXPECT_EQ(patches(before), patches(after));
  const auto vb = core::enclosed_volume_per_label(before), va = core::enclosed_volume_per_label(after);
  for (const auto& [label, vol] : vb) EXPECT_NEAR(va.at(label), vol, 1e-9 * std::abs(vol)) << "label " << label;
  const auto ab = area_per_pair(before), aa = area_per_pair(after);
  for (const auto& [pair, area] : ab) EXPECT_NEAR(aa.at(pair), area, 1e-9 * area);
  EXPECT_TRUE(meshing::find_self_intersections(after, 1).empty());
  EXPECT_TRUE(meshing::find_degenerate_triangles(after).empty());
  std::set<Vec3> positions(after.points.begin(), after.points.end());
  for (const auto& p : fixed_positions(before)) EXPECT_TRUE(positions.count(p));
  const auto derived = derived_classes(after);
  std::int64_t wrong = 0;
  for (std::size_t v = 0; v < after.points.size(); ++v) wrong += derived[v] != after.node_classes[v];
  EXPECT_EQ(wrong, 0) << "new points whose node class does not fit their triangles";
}

// Splits a copy of `before` to `sizing` and checks that nothing but the sampling changed.
SurfaceMesh split_and_check(const SurfaceMesh& before, const meshing::EdgeSizing& sizing) {
  SurfaceMesh after = before;
  meshing::EdgeSplitOptions o;
  o.sizing = sizing;
  auto r = meshing::split_long_edges(after, o);
  EXPECT_TRUE(r.ok()) << r.status().message();
  if (!r.ok()) return after;
  EXPECT_GT(r->splits, 0);
  EXPECT_EQ(r->long_edges_left, 0);
  EXPECT_EQ(after.points.size(), before.points.size() + static_cast<std::size_t>(r->splits));
  EXPECT_EQ(after.labels.size(), after.triangles.size());
  EXPECT_EQ(after.node_classes.size(), after.points.size());
  // No edge longer than 4/3 of its target (the smaller target of its end points' labels).
  std::vector<double> target(after.points.size(), 0);
  for (std::size_t t = 0; t < after.triangles.size(); ++t)
    for (Label l : after.labels[t]) {
      if (l == 0) continue;
      const double s = sizing.for_label(l);
      for (auto v : after.triangles[t])
        if (s > 0) target[v] = target[v] > 0 ? std::min(target[v], s) : s;
    }
  for (const auto& [e, tris] : edge_triangles(after)) {
    const double a = target[e.first], b = target[e.second];
    const double t = a > 0 && b > 0 ? std::min(a, b) : std::max(a, b);
    if (t > 0) EXPECT_LE(edge_length(after, e.first, e.second), 4.0 / 3.0 * t + 1e-9);
  }
  expect_same_surface_sampled_finer(before, after);
  return after;
}

TEST(SplitLongEdges, RawAndSmoothedSurfacesKeepTheirShapeVolumesAndClasses) {
  // Eight labels meeting in one point (raw voxel faces: junction curves and the 8-label corner
  // split like any edge), nested shells and a one-voxel sheet (smoothed).
  meshing::EdgeSizing fine;
  fine.edge_length = 0.3;
  split_and_check(extract(eight_octants(12), false), fine);
  split_and_check(extract(nested_balls(16), true), fine);
  // Per label: only the sheet (label 3) and where it meets the others is refined.
  meshing::EdgeSizing sheet;
  sheet.per_label[3] = 0.25;
  const SurfaceMesh before = extract(thin_sheet(14), true);
  const SurfaceMesh after = split_and_check(before, sheet);
  // Triangles with no corner on label 3 are untouched (old points keep their ids).
  std::vector<char> near_sheet(before.points.size(), 0);
  for (std::size_t t = 0; t < before.triangles.size(); ++t)
    if (before.labels[t][0] == 3 || before.labels[t][1] == 3)
      for (auto v : before.triangles[t]) near_sheet[v] = 1;
  std::set<std::pair<Triangle, LabelPair>> kept;
  for (std::size_t t = 0; t < after.triangles.size(); ++t) kept.insert({after.triangles[t], after.labels[t]});
  std::int64_t away = 0;
  for (std::size_t t = 0; t < before.triangles.size(); ++t) {
    const Triangle& tr = before.triangles[t];
    if (near_sheet[tr[0]] || near_sheet[tr[1]] || near_sheet[tr[2]]) continue;
    ++away;
    EXPECT_TRUE(kept.count({tr, before.labels[t]})) << "triangle " << t << " away from the sheet changed";
  }
  EXPECT_GT(away, 100);
  EXPECT_LE(median_edge(after, [](const LabelPair& p) { return p[0] == 3 || p[1] == 3; }), 0.25 * 4.0 / 3.0);
}

// meshing::split_edges: listed edges, some sharing triangles, some on junction curves, are all
// split, pairs that are not edges are ignored, and the surface keeps its shape, volumes, patches
// and classes.
TEST(SplitEdges, SplitsEveryListedEdgeAndNothingElse) {
  for (const SurfaceMesh& before : {extract(eight_octants(10), true), extract(nested_balls(14), true)}) {
    std::vector<std::array<std::int32_t, 2>> list;
    std::set<std::pair<std::int32_t, std::int32_t>> listed;
    std::size_t k = 0;
    for (const auto& [e, tris] : edge_triangles(before)) {
      if (k++ % 5 != 0 && tris.size() < 3) continue;  // every fifth edge and every junction edge
      list.push_back({e.second, e.first});            // either order
      listed.insert(e);
    }
    list.push_back({0, static_cast<std::int32_t>(before.points.size() - 1)});  // not an edge (almost surely)
    const bool not_edge = !edge_triangles(before).count({0, static_cast<std::int32_t>(before.points.size() - 1)});
    SurfaceMesh after = before;
    auto r = meshing::split_edges(after, list);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_EQ(static_cast<std::size_t>(*r), listed.size() + (not_edge ? 0 : 1));
    EXPECT_EQ(after.points.size(), before.points.size() + static_cast<std::size_t>(*r));
    const auto edges_after = edge_triangles(after);
    for (const auto& e : listed) EXPECT_FALSE(edges_after.count(e)) << e.first << "-" << e.second << " still an edge";
    expect_same_surface_sampled_finer(before, after);
  }
  SurfaceMesh m = extract(eight_octants(8), false);
  EXPECT_FALSE(meshing::split_edges(m, {{3, 3}}).ok());
  m.labels.pop_back();
  EXPECT_FALSE(meshing::split_edges(m, {{0, 1}}).ok());
}

TEST(SplitLongEdges, RejectsBadOptions) {
  SurfaceMesh m = extract(eight_octants(8), false);
  meshing::EdgeSplitOptions o;
  o.sizing.edge_length = -1;
  EXPECT_FALSE(meshing::split_long_edges(m, o).ok());
  o.sizing.edge_length = 1;
  o.long_factor = 1;
  EXPECT_FALSE(meshing::split_long_edges(m, o).ok());
  o.long_factor = 4.0 / 3.0;
  o.sizing.per_label[2] = 0;
  EXPECT_FALSE(meshing::split_long_edges(m, o).ok());
  o.sizing.per_label.clear();
  SurfaceMesh repeated = m;
  repeated.triangles[0][1] = repeated.triangles[0][0];
  EXPECT_FALSE(meshing::split_long_edges(repeated, o).ok());
  m.labels.pop_back();
  EXPECT_FALSE(meshing::split_long_edges(m, o).ok());
}

TEST(SimplifySizing, EdgesFollowTheTargetPerLabel) {
  // Liver phantom, 5 mm voxels: 10 mm edges everywhere but in the vessel (label 9), 5 mm there.
  // Every guarantee of the ratio-driven run holds; each label's median edge is within 30% of its
  // target (the bound).
  const LabelVolume vol = core::make_liver_phantom(40);
  const SurfaceMesh before = extract(vol, true);
  SimplifyOptions o;
  o.sizing.edge_length = 10;
  o.sizing.per_label[9] = 5;
  o.max_error = 0.5 * vol.spacing[0];
  Tolerances tol;
  tol.volume_rel = 0.03;
  tol.hausdorff = vol.spacing[0];
  for (std::int64_t blocks : {std::int64_t{0}, std::int64_t{6000}}) {
    o.block_triangles = blocks;
    const SurfaceMesh after = simplify_and_check(before, o, tol);
    const double vessel = median_edge(after, [](const LabelPair& p) { return p[0] == 9 || p[1] == 9; });
    const double rest = median_edge(after, [](const LabelPair& p) { return p[0] != 9 && p[1] != 9; });
    EXPECT_NEAR(vessel, 5.0, 0.3 * 5.0) << "blocks " << blocks;
    EXPECT_NEAR(rest, 10.0, 0.3 * 10.0) << "blocks " << blocks;
    // No collapse made an edge longer than 4/3 of its target where it had a choice: the longest
    // edges stay near that bound (the input's edges are all far shorter).
    double longest = 0;
    for (const auto& [e, tris] : edge_triangles(after)) longest = std::max(longest, edge_length(after, e.first, e.second));
    EXPECT_LE(longest, 4.0 / 3.0 * 10.0 + 1e-9);
  }
}

TEST(SimplifySizing, ThinLabelsKeepSeveralElementsAcross) {
  // A tube of radius 3 voxels (1 mm) beside nothing else, asked for 10 mm edges: its thickness
  // 4 V / A is its diameter, so it gets a third of that, and keeps that size after simplification
  // instead of being flattened; an explicit length of its own is left alone.
  const core::AnalyticPhantom tube = core::make_tube_phantom(48, 3.0);
  const SurfaceMesh before = extract(tube.volume, true);
  meshing::EdgeSizing asked;
  asked.edge_length = 10;
  std::map<Label, double> thickness;
  const meshing::EdgeSizing capped = meshing::cap_by_thickness(before, asked, 3, 0, &thickness);
  ASSERT_TRUE(thickness.count(1));
  EXPECT_NEAR(thickness.at(1), 6.0, 0.15 * 6.0);  // capsule caps make it a little less than 2 r
  ASSERT_TRUE(capped.per_label.count(1));
  EXPECT_NEAR(capped.per_label.at(1), thickness.at(1) / 3, 1e-12);
  SimplifyOptions o;
  o.sizing = capped;
  o.max_error = 0.25;
  Tolerances tol;
  tol.volume_rel = 0.02;
  const SurfaceMesh after = simplify_and_check(before, o, tol);
  EXPECT_NEAR(median_edge(after, [](const LabelPair&) { return true; }), capped.per_label.at(1), 0.3 * capped.per_label.at(1));
  // Explicit per-label lengths win; no cap without a global length or with elements_across 0.
  meshing::EdgeSizing own = asked;
  own.per_label[1] = 7;
  EXPECT_EQ(meshing::cap_by_thickness(before, own, 3).per_label.at(1), 7);
  EXPECT_TRUE(meshing::cap_by_thickness(before, asked, 0).per_label.empty());
  meshing::EdgeSizing coarse;
  coarse.edge_length = 1;  // already fine enough: no cap
  EXPECT_TRUE(meshing::cap_by_thickness(before, coarse, 3).per_label.empty());
  EXPECT_EQ(meshing::cap_by_thickness(before, asked, 3, 2.5).per_label.at(1), 2.5);  // the floor
  // Specks do not make a thick label thin: a 12-voxel-wide block of label 1 with 40 lone voxels
  // of label 1 around it keeps its thickness (volume-weighted median over its pieces).
  LabelVolume noisy = make_volume(32, 32, 32);
  for (int k = 10; k < 22; ++k)
    for (int j = 10; j < 22; ++j)
      for (int i = 10; i < 22; ++i) noisy.labels[noisy.index(i, j, k)] = 1;
  for (int s = 0; s < 40; ++s) noisy.labels[noisy.index(2 + (s % 8) * 3, 2 + (s / 8) * 3, 3)] = 1;
  std::map<Label, double> d;
  meshing::cap_by_thickness(extract(noisy, false), asked, 3, 0, &d);
  EXPECT_NEAR(d.at(1), 4.0 * 12 * 12 * 12 / (6.0 * 12 * 12), 1e-9);  // the block's 4 V / A = 8
}

TEST(SimplifySizing, RejectsBadSizing) {
  SurfaceMesh m = extract(eight_octants(8), false);
  SimplifyOptions o;
  o.sizing.edge_length = -2;
  EXPECT_FALSE(simplify_surface(m, o).ok());
  o.sizing.edge_length = 2;
  o.sizing.per_label[1] = -1;
  EXPECT_FALSE(simplify_surface(m, o).ok());
}

}  // namespace
}  // namespace labelmesh
