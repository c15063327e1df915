// Tests of the two passes that mend what smoothing makes where four labels meet along a line:
// junction welding (meshing/junction_welding.h) and cap removal (meshing/cap_removal.h).
// On hand-built surfaces with known answers, and on the smoothed cut-ball phantom, whose three
// oblique planes cross in lines where four labels meet; and vertex separation (meshing/
// vertex_separation.h), which keeps TetGen from merging vertices smoothing laid together.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "labelmesh/core/analytic_phantoms.h"
#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/smooth.h"
#include "labelmesh/meshing/cap_removal.h"
#include "labelmesh/meshing/junction_welding.h"
#include "labelmesh/meshing/validate.h"
#include "labelmesh/meshing/vertex_separation.h"

namespace labelmesh::meshing {
namespace {

double angle_deg(const Vec3& a, const Vec3& b, const Vec3& c) {  // at a
  const Vec3 u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double d = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
  const double n = std::sqrt((u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
  return std::acos(std::clamp(d / n, -1.0, 1.0)) * 180.0 / M_PI;
}

bool closed(const SurfaceMesh& m) {
  for (const auto& [l, open] : core::open_edges_per_label(m))
    if (open != 0) return false;
  return true;
}

double largest_angle_deg(const SurfaceMesh& m) {
  double worst = 0;
  for (const Triangle& t : m.triangles) {
    const Vec3 &a = m.points[t[0]], &b = m.points[t[1]], &c = m.points[t[2]];
    worst = std::max({worst, angle_deg(a, b, c), angle_deg(b, c, a), angle_deg(c, a, b)});
  }
  return worst;
}

// A tetrahedron of label 1 in background 0, outward-wound, whose face (0, 1, 2) is split at q,
// a point `lift` inside the tet over the middle of edge 0-1, with the cap (0, 1, q) closing the
// gap: the edge 0-1 then has the cap and the face (1, 0, 3) on it.
SurfaceMesh tet_with_cap(double lift) {
  SurfaceMesh m;
  m.points = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 0, 2}, {1, lift, lift}};
  // Outward faces of the tet (0,1,2,3): (0,2,1), (0,1,3), (0,3,2), (1,2,3).
  m.triangles = {{0, 4, 1}, {0, 2, 4}, {4, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  m.labels.assign(m.triangles.size(), LabelPair{1, 0});
  return m;
}

TEST(CapRemoval, ZipsAHandBuiltCapIntoItsEdge) {
  SurfaceMesh m = tet_with_cap(1e-4);
  ASSERT_TRUE(closed(m));
  const double before = core::enclosed_volume_per_label(m).at(1);
  ASSERT_GT(largest_angle_deg(m), 179.0);
  auto r = remove_caps(m, {0.01});
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->caps_removed, 1);
  EXPECT_EQ(r->triangles_split, 1);  // the face (0, 1, 3) across the cap's edge
  EXPECT_EQ(m.triangles.size(), 6u);  // one cap gone, one face split in two
  EXPECT_TRUE(closed(m));
  EXPECT_NEAR(core::enclosed_volume_per_label(m).at(1), before, 1e-3);
  EXPECT_LT(largest_angle_deg(m), 179.0);
  EXPECT_EQ(m.points.size(), 5u);  // no vertex added or removed
}

TEST(CapRemoval, LeavesTrianglesFartherThanTheDistance) {
  SurfaceMesh m = tet_with_cap(0.05);
  const auto tris = m.triangles;
  auto r = remove_caps(m, {0.01});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->caps_found, 0);
  EXPECT_EQ(m.triangles, tris);
}

TEST(CapRemoval, RefusesBadArguments) {
  SurfaceMesh m = tet_with_cap(1e-4);
  EXPECT_EQ(remove_caps(m, {0}).status().code(), StatusCode::kInvalidArgument);
  m.triangles.push_back({0, 1, 9});
  m.labels.push_back({1, 0});
  EXPECT_EQ(remove_caps(m, {0.01}).status().code(), StatusCode::kInvalidArgument);
}

TEST(JunctionWelding, RefusesBadArguments) {
  SurfaceMesh m = tet_with_cap(1e-4);
  EXPECT_EQ(weld_junction_curves(m, {0}).status().code(), StatusCode::kInvalidArgument);
  std::vector<Vec3> companion(2);
  EXPECT_EQ(weld_junction_curves(m, {0.1}, &companion).status().code(), StatusCode::kInvalidArgument);
}

TEST(JunctionWelding, LeavesTwoLabelSurfacesAlone) {
  SurfaceMesh m = tet_with_cap(1e-4);  // no junction vertex: nothing to weld
  const auto tris = m.triangles;
  auto r = weld_junction_curves(m, {0.5});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->pairs_found, 0);
  EXPECT_EQ(m.triangles, tris);
}

// Two voxels side by side (labels 1 and 2), raw surface, with one vertex of their junction curve
// slid along the curve to within 1e-7 mm of its neighbour there: every triangle stays in its
// plane, and the edge between the two is the only one that short.
struct ShortJunctionEdge {
  SurfaceMesh mesh;
  std::int32_t moved = -1, fixed = -1;
};
ShortJunctionEdge two_voxels_with_a_short_junction_edge() {
  LabelVolume v;
  v.dims = {4, 3, 3};
  v.labels.assign(v.voxel_count(), 0);
  v.labels[v.index(1, 1, 1)] = 1;
  v.labels[v.index(2, 1, 1)] = 2;
  auto raw = core::extract_surface(v);
  EXPECT_TRUE(raw.ok());
  ShortJunctionEdge out{*raw};
  SurfaceMesh& m = out.mesh;
  // An edge with three triangles (the junction of 1, 2 and the background) from a voxel corner
  // (all coordinates at half-integers) to an edge mid-point.
  std::map<std::pair<std::int32_t, std::int32_t>, int> fan;
  for (const Triangle& t : m.triangles)
    for (int c = 0; c < 3; ++c) ++fan[{std::min(t[c], t[(c + 1) % 3]), std::max(t[c], t[(c + 1) % 3])}];
  auto corner = [&](std::int32_t p) {
    for (double x : m.points[p])
      if (std::abs(x - std::floor(x) - 0.5) > 1e-12) return false;
    return true;
  };
  for (const auto& [e, n] : fan) {
    if (n != 3 || corner(e.first) == corner(e.second)) continue;
    out.fixed = corner(e.first) ? e.first : e.second;
    out.moved = corner(e.first) ? e.second : e.first;
    break;
  }
  EXPECT_GE(out.moved, 0);
  const Vec3 c = m.points[out.fixed], p = m.points[out.moved];
  const double len = std::hypot(p[0] - c[0], p[1] - c[1], p[2] - c[2]);
  for (int d = 0; d < 3; ++d) m.points[out.moved][d] = c[d] + (p[d] - c[d]) * (1e-7 / len);
  return out;
}

double shortest_edge(const SurfaceMesh& m) {
  double best = 1e300;
  for (const Triangle& t : m.triangles)
    for (int c = 0; c < 3; ++c) {
      const Vec3 &p = m.points[t[c]], &q = m.points[t[(c + 1) % 3]];
      best = std::min(best, std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]));
    }
  return best;
}

TEST(JunctionWelding, CollapsesEdgesShorterThanTheBound) {
  ShortJunctionEdge s = two_voxels_with_a_short_junction_edge();
  SurfaceMesh& m = s.mesh;
  ASSERT_TRUE(closed(m));
  ASSERT_LT(shortest_edge(m), 2e-7);
  const auto volume = core::enclosed_volume_per_label(m);
  const std::size_t triangles = m.triangles.size(), points = m.points.size();
  JunctionWeldOptions o;
  o.collapse_edges_shorter = 1e-5;
  auto r = weld_junction_curves(m, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->short_edges_found, 1);
  EXPECT_EQ(r->vertices_welded, 1);
  EXPECT_EQ(r->triangles_collapsed, 3);  // the junction edge's fan
  EXPECT_EQ(m.triangles.size(), triangles - 3);
  EXPECT_EQ(m.points.size(), points - 1);
  EXPECT_EQ(m.node_classes.size(), m.points.size());
  EXPECT_GT(shortest_edge(m), 1e-5);
  EXPECT_TRUE(closed(m));
  for (const Triangle& t : m.triangles) EXPECT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
  for (const auto& [l, vol] : core::enclosed_volume_per_label(m)) EXPECT_NEAR(vol, volume.at(l), 1e-6) << l;
  EXPECT_TRUE(find_self_intersections(m).empty());
  // Edges at the bound or longer are left; both bounds 0 or one negative is refused.
  ShortJunctionEdge again = two_voxels_with_a_short_junction_edge();
  o.collapse_edges_shorter = 1e-8;
  auto none = weld_junction_curves(again.mesh, o);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->short_edges_found, 0);
  EXPECT_EQ(again.mesh.triangles.size(), triangles);
  // A bound at the edge's own length is decided near the bound (by the length itself, not its
  // square): not shorter; the next double above it: shorter.
  for (const bool above : {false, true}) {
    ShortJunctionEdge at = two_voxels_with_a_short_junction_edge();
    const double length = shortest_edge(at.mesh);
    o.collapse_edges_shorter = above ? std::nextafter(length, 1.0) : length;
    auto r_at = weld_junction_curves(at.mesh, o);
    ASSERT_TRUE(r_at.ok()) << r_at.status().message();
    EXPECT_EQ(r_at->short_edges_found, above ? 1 : 0) << above;
  }
  o.collapse_edges_shorter = -1;
  EXPECT_EQ(weld_junction_curves(again.mesh, o).status().code(), StatusCode::kInvalidArgument);
}

TEST(JunctionWelding, CollapseShortEdgesIsOneTransaction) {
  ShortJunctionEdge s = two_voxels_with_a_short_junction_edge();
  const std::size_t triangles = s.mesh.triangles.size();
  auto r = collapse_short_edges(s.mesh, 1e-5, 1);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->edges_found, 1);
  EXPECT_EQ(r->vertices_welded, 1);
  EXPECT_EQ(r->triangles_removed, 3);
  EXPECT_FALSE(r->undone_for_a_crossing);
  EXPECT_EQ(s.mesh.triangles.size(), triangles - 3);
  EXPECT_GT(shortest_edge(s.mesh), 1e-5);
  EXPECT_TRUE(closed(s.mesh));
  // Nothing that short left: nothing to do, the surface untouched.
  const SurfaceMesh after = s.mesh;
  auto again = collapse_short_edges(s.mesh, 1e-5, 1);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->edges_found, 0);
  EXPECT_EQ(s.mesh.triangles, after.triangles);
  EXPECT_EQ(s.mesh.points, after.points);
  EXPECT_EQ(collapse_short_edges(s.mesh, 0, 1).status().code(), StatusCode::kInvalidArgument);
}

TEST(JunctionWelding, LockedVerticesKeepTheirGroupAndIdsMapBack) {
  ShortJunctionEdge s = two_voxels_with_a_short_junction_edge();
  const SurfaceMesh before = s.mesh;
  JunctionWeldOptions o;
  o.collapse_edges_shorter = 1e-5;
  // The short edge's two ends, as the weld finds them: locking either leaves the edge.
  std::int32_t a = -1, b = -1;
  for (const Triangle& t : before.triangles)
    for (int c = 0; c < 3; ++c) {
      const Vec3 &p = before.points[t[c]], &q = before.points[t[(c + 1) % 3]];
      if (std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]) < 1e-5) a = t[c], b = t[(c + 1) % 3];
    }
  ASSERT_GE(a, 0);
  for (std::int32_t locked : {a, b}) {
    SurfaceMesh m = before;
    o.locked_vertices = {locked};
    auto r = weld_junction_curves(m, o);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_EQ(r->short_edges_found, 1);
    EXPECT_EQ(r->groups_locked, 1);
    EXPECT_EQ(r->vertices_welded, 0);
    EXPECT_EQ(m.triangles, before.triangles);
    EXPECT_EQ(m.points, before.points);
  }
  o.locked_vertices = {std::max(a, b), std::min(a, b)};
  SurfaceMesh m = before;
  EXPECT_EQ(weld_junction_curves(m, o).status().code(), StatusCode::kInvalidArgument) << "not ascending";
  // Unlocked, the edge collapses and input_ids names each remaining vertex's id before: every
  // vertex but the welded one is where it was.
  o.locked_vertices.clear();
  auto r = weld_junction_curves(m, o);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->vertices_welded, 1);
  ASSERT_EQ(r->input_ids.size(), m.points.size());
  EXPECT_TRUE(std::is_sorted(r->input_ids.begin(), r->input_ids.end()));
  int moved = 0;
  for (std::size_t v = 0; v < m.points.size(); ++v) {
    const std::int32_t was = r->input_ids[v];
    ASSERT_TRUE(was >= 0 && was < static_cast<std::int32_t>(before.points.size()));
    if (m.points[v] != before.points[was]) {
      ++moved;
      EXPECT_TRUE(was == a || was == b) << "only the kept end of the edge moves (to the mean)";
    }
  }
  EXPECT_LE(moved, 1);
}

// A closed square tube of label 1 along z: rings A (z = 0), B (z = 1) and C (z = 2) of four
// vertices, a flat cap under A and an apex over C. Ring B has radius `b_radius`; with
// `one_short` only its edge b0-b1 is short (b2 and b3 stay on the unit circle). Outward-wound.
SurfaceMesh tube_with_a_neck(double b_radius, bool one_short) {
  constexpr int n = 4;
  SurfaceMesh m;
  auto ring = [&](double r, double z, bool neck) {
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n, ri = neck && one_short && i >= 2 ? 1.0 : r;
      m.points.push_back({ri * std::cos(a), ri * std::sin(a), z});
    }
  };
  ring(1, 0, false);
  ring(b_radius, 1, true);
  ring(1, 2, false);
  m.points.push_back({0, 0, 3});  // apex, 3 n
  m.triangles.push_back({0, 2, 1});  // bottom cap, facing -z
  m.triangles.push_back({0, 3, 2});
  for (int base : {0, n})
    for (int i = 0; i < n; ++i) {
      const std::int32_t a = base + i, b = base + (i + 1) % n, c = base + n + (i + 1) % n, d = base + n + i;
      m.triangles.push_back({a, b, c});
      m.triangles.push_back({a, c, d});
    }
  for (int i = 0; i < n; ++i) m.triangles.push_back({2 * n + i, 2 * n + (i + 1) % n, 3 * n});
  m.labels.assign(m.triangles.size(), LabelPair{1, 0});
  return m;
}

// Collapsing the neck ring to one point would leave two cones of label 1 touching at that
// point: a pinch the weld must refuse, though every edge there keeps two triangles per label.
TEST(JunctionWelding, RefusesACollapseThatPinchesARegionAtAVertex) {
  SurfaceMesh m = tube_with_a_neck(1e-4, false);
  ASSERT_TRUE(closed(m));
  ASSERT_GT(core::enclosed_volume_per_label(m).at(1), 0);
  const SurfaceMesh before = m;
  JunctionWeldOptions o;
  o.collapse_edges_shorter = 1e-3;
  auto r = weld_junction_curves(m, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->short_edges_found, 4);
  EXPECT_EQ(r->groups_pinching, 1);
  EXPECT_EQ(r->groups_refused, 1);
  EXPECT_EQ(r->vertices_welded, 0);
  EXPECT_EQ(m.triangles, before.triangles);
  EXPECT_EQ(m.points, before.points);
  // Without the check (collapse_short_edges' setting) the neck collapses to one point.
  SurfaceMesh unchecked = before;
  JunctionWeldOptions lax = o;
  lax.refuse_pinches = false;
  auto u = weld_junction_curves(unchecked, lax);
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->groups_pinching, 0);
  EXPECT_EQ(u->vertices_welded, 3);
  // A short edge a0-a1 beside the neck joins its group: the group is refused for the pinch, and
  // the edge's own cluster is then collapsed alone.
  SurfaceMesh both = tube_with_a_neck(1e-4, false);
  both.points[1] = {both.points[0][0], both.points[0][1] + 1e-4, both.points[0][2]};
  ASSERT_TRUE(closed(both));
  auto g = weld_junction_curves(both, o);
  ASSERT_TRUE(g.ok()) << g.status().message();
  EXPECT_EQ(g->short_edges_found, 5);
  EXPECT_EQ(g->groups_refused, 1);
  EXPECT_EQ(g->groups_pinching, 2) << "the group, then the neck's cluster alone";
  EXPECT_EQ(g->clusters_welded_alone, 1);
  EXPECT_EQ(g->vertices_welded, 1);
  EXPECT_EQ(both.triangles.size(), before.triangles.size() - 2);
  EXPECT_TRUE(closed(both));
  // One short edge of the ring: its collapse keeps the tube one region (no pinch), and closed.
  SurfaceMesh one = tube_with_a_neck(1e-4, true);
  ASSERT_TRUE(closed(one));
  auto q = weld_junction_curves(one, o);
  ASSERT_TRUE(q.ok()) << q.status().message();
  EXPECT_EQ(q->short_edges_found, 1);
  EXPECT_EQ(q->groups_pinching, 0) << q->groups_refused;
  EXPECT_EQ(q->vertices_welded, 1);
  EXPECT_EQ(one.triangles.size(), before.triangles.size() - 2);
  EXPECT_TRUE(closed(one));
}

struct Smoothed {
  SurfaceMesh mesh;
  std::map<Label, double> volume;
};

Smoothed smoothed_cut_ball(int n) {
  const auto phantom = core::make_cut_ball_phantom(n);
  auto raw = core::extract_surface(phantom.volume);
  EXPECT_TRUE(raw.ok());
  core::SmoothOptions so;
  so.set_voxel_frame(phantom.volume);
  EXPECT_TRUE(core::smooth_surface(*raw, so).ok());
  return {*raw, core::enclosed_volume_per_label(*raw)};
}

// Pairs of junction vertices closer than d (mm) with no edge between them.
int near_coincident_junction_pairs(const SurfaceMesh& m, double d) {
  std::vector<std::set<Label>> labels(m.points.size());
  std::set<std::pair<std::int32_t, std::int32_t>> edges;
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) {
      labels[m.triangles[t][c]].insert(m.labels[t].begin(), m.labels[t].end());
      const auto a = m.triangles[t][c], b = m.triangles[t][(c + 1) % 3];
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  std::vector<std::int32_t> j;
  for (std::size_t v = 0; v < m.points.size(); ++v)
    if (labels[v].size() >= 3) j.push_back(static_cast<std::int32_t>(v));
  int count = 0;
  for (std::size_t x = 0; x < j.size(); ++x)
    for (std::size_t y = x + 1; y < j.size(); ++y) {
      const Vec3 &p = m.points[j[x]], &q = m.points[j[y]];
      if (std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]) < d && !edges.count({j[x], j[y]})) ++count;
    }
  return count;
}

TEST(JunctionZip, MendsTheFourLabelLinesOfTheSmoothedCutBall) {
  Smoothed s = smoothed_cut_ball(40);
  SurfaceMesh& m = s.mesh;
  const double d = 0.05;  // voxels (spacing 1): the pipeline's default
  const int coincident_before = near_coincident_junction_pairs(m, 0.01);
  ASSERT_GT(coincident_before, 0) << "the phantom no longer shows the defect this test is about";
  const auto before = validate_surface(m);
  ASSERT_TRUE(closed(m));
  std::vector<Vec3> companion = m.points;
  auto w = weld_junction_curves(m, {d}, &companion);
  ASSERT_TRUE(w.ok()) << w.status().message();
  EXPECT_GT(w->vertices_welded, 0);
  EXPECT_GT(w->triangles_cancelled, 0);
  EXPECT_EQ(companion.size(), m.points.size());
  auto c = remove_caps(m, {d});
  ASSERT_TRUE(c.ok()) << c.status().message();
  // Removals cascade along four-label lines whose two curves hold vertices on one line (the
  // split triangles are caps again): 81 removals for the 233 caps found here; 62 when the split
  // triangles had to be no caps.
  EXPECT_GT(c->caps_removed, c->caps_found * 3 / 10);
  EXPECT_LE(c->caps_removed, 8 * c->caps_found + 16);
  // Every region still closed; no more intersections or folds than smoothing left (the pipeline
  // repairs those next), and no degenerate triangle.
  const auto after = validate_surface(m);
  EXPECT_TRUE(closed(m));
  EXPECT_LE(after.self_intersecting_pairs, before.self_intersecting_pairs);
  EXPECT_LE(after.wedge_violations.size(), before.wedge_violations.size());
  EXPECT_EQ(after.degenerate_triangles, 0);
  // Volumes: nothing moved more than d, and the cancelled triangles enclosed nothing.
  for (const auto& [l, v] : s.volume) {
    if (l == 0) continue;
    EXPECT_NEAR(core::enclosed_volume_per_label(m).at(l), v, 1e-3 * v) << "label " << l;
  }
  // Fewer coincident junction pairs, and every label still present.
  EXPECT_LT(near_coincident_junction_pairs(m, 0.01), coincident_before);
  EXPECT_EQ(core::surface_labels(m).size(), 8u);
  // No vertex is left unused.
  std::vector<char> used(m.points.size(), 0);
  for (const Triangle& t : m.triangles)
    for (auto v : t) used[v] = 1;
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0);
}

// Triangles of m whose smallest angle is under `deg`.
int thin_triangles(const SurfaceMesh& m, double deg) {
  int n = 0;
  for (const Triangle& t : m.triangles) {
    const Vec3 &a = m.points[t[0]], &b = m.points[t[1]], &c = m.points[t[2]];
    if (std::min({angle_deg(a, b, c), angle_deg(b, c, a), angle_deg(c, a, b)}) < deg) ++n;
  }
  return n;
}

// Where the two curves' vertices nearly coincide but share an edge, the cap's apex lies next to
// an end of its edge: neither the weld (joined vertices) nor the cap removal (an apex at an end)
// applies, and the short edge must collapse. The pipeline's zip does both (zip_collapse_voxels).
TEST(JunctionZip, CollapsingShortEdgesLeavesFewerThinTriangles) {
  Smoothed plain = smoothed_cut_ball(40), collapsed = smoothed_cut_ball(40);
  const auto before = validate_surface(plain.mesh);
  JunctionWeldOptions o{0.05};
  ASSERT_TRUE(weld_junction_curves(plain.mesh, o).ok());
  ASSERT_TRUE(remove_caps(plain.mesh, {0.05}).ok());
  o.collapse_edges_shorter = 0.1;
  auto w = weld_junction_curves(collapsed.mesh, o);
  ASSERT_TRUE(w.ok()) << w.status().message();
  EXPECT_GT(w->short_edges_found, 0);
  EXPECT_GT(w->triangles_collapsed, 0);
  auto c = remove_caps(collapsed.mesh, {0.05});
  ASSERT_TRUE(c.ok());
  const int thin_plain = thin_triangles(plain.mesh, 5), thin_collapsed = thin_triangles(collapsed.mesh, 5);
  EXPECT_LT(thin_collapsed, thin_plain * 2 / 3) << thin_collapsed << " against " << thin_plain;
  EXPECT_GT(shortest_edge(collapsed.mesh), 0.05 - 1e-9) << "no edge under the collapse bound is left but where refused";
  const auto after = validate_surface(collapsed.mesh);
  EXPECT_TRUE(closed(collapsed.mesh));
  EXPECT_LE(after.self_intersecting_pairs, before.self_intersecting_pairs);
  EXPECT_EQ(after.degenerate_triangles, 0);
  EXPECT_EQ(core::surface_labels(collapsed.mesh).size(), 8u);
  for (const auto& [l, v] : collapsed.volume) {
    if (l == 0) continue;
    EXPECT_NEAR(core::enclosed_volume_per_label(collapsed.mesh).at(l), v, 1e-3 * v) << "label " << l;
  }
}

TEST(JunctionZip, SameResultForAnyRun) {
  Smoothed a = smoothed_cut_ball(32), b = smoothed_cut_ball(32);
  ASSERT_TRUE(weld_junction_curves(a.mesh, {0.05}).ok());
  ASSERT_TRUE(weld_junction_curves(b.mesh, {0.05}).ok());
  ASSERT_TRUE(remove_caps(a.mesh, {0.05}).ok());
  ASSERT_TRUE(remove_caps(b.mesh, {0.05}).ok());
  EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
  EXPECT_EQ(a.mesh.points, b.mesh.points);
}

}  // namespace
}  // namespace labelmesh::meshing

namespace labelmesh::meshing {
namespace {

// Two tets, label 1 on the x < 0 side and label 2 on the x > 0 side, whose apexes lie 1e-7 mm
// apart at the origin (no edge between them): TetGen would merge those two points.
SurfaceMesh two_touching_tets() {
  SurfaceMesh m;
  m.points = {{0, 0, 0}, {-2, -1, -1}, {-2, 1, -1}, {-2, 0, 1},  // tet 1: apex at the origin
              {1e-7, 0, 0}, {2, -1, -1}, {2, 0, 1}, {2, 1, -1}};  // tet 2: apex 1e-7 away
  for (int base : {0, 4}) {
    const std::int32_t a = base, b = base + 2, c = base + 1, d = base + 3;  // (b, c) swapped: listed negatively
    // Outward winding of tet (a, b, c, d) when (b - a, c - a, d - a) is positively oriented.
    for (const Triangle& t : {Triangle{a, c, b}, Triangle{a, b, d}, Triangle{a, d, c}, Triangle{b, c, d}}) {
      m.triangles.push_back(t);
      m.labels.push_back({base == 0 ? 1 : 2, 0});
    }
  }
  return m;
}

TEST(VertexSeparation, MovesTwoUnconnectedCoincidentVerticesApart) {
  SurfaceMesh m = two_touching_tets();
  ASSERT_TRUE(closed(m));
  const auto volume = core::enclosed_volume_per_label(m);
  ASSERT_GT(volume.at(1), 0);  // outward-wound: positive volumes
  ASSERT_GT(volume.at(2), 0);
  auto r = separate_close_vertices(m, {0.01, 1});
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->pairs_found, 1);
  EXPECT_EQ(r->pairs_separated, 1);
  EXPECT_NEAR(r->closest_before_mm, 1e-7, 1e-9);
  const Vec3 &p = m.points[0], &q = m.points[4];
  EXPECT_GE(std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]), 0.01);
  EXPECT_TRUE(find_self_intersections(m).empty());
  EXPECT_TRUE(closed(m));
  // The apexes moved inward, each by a small fraction of the tet: volumes shrink a little.
  EXPECT_LT(m.points[0][0], 0);
  EXPECT_GT(m.points[4][0], 1e-7);
  EXPECT_NEAR(core::enclosed_volume_per_label(m).at(1), volume.at(1), 0.1 * volume.at(1));
}

TEST(VertexSeparation, FrozenVerticesStayAndFarPairsAreLeft) {
  SurfaceMesh m = two_touching_tets();
  m.node_classes.assign(m.points.size(), NodeClass::kDomain);
  m.node_classes[0] = NodeClass::kFrozen;
  auto r = separate_close_vertices(m, {0.01, 1});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->pairs_separated, 1);
  EXPECT_EQ(m.points[0], (Vec3{0, 0, 0}));
  const auto points = m.points;
  auto again = separate_close_vertices(m, {0.01, 1});  // nothing left to do
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->pairs_found, 0);
  EXPECT_EQ(m.points, points);
  EXPECT_EQ(separate_close_vertices(m, {0, 1}).status().code(), StatusCode::kInvalidArgument);
}

TEST(VertexSeparation, LengthensEdgesShorterThanTheBound) {
  ShortJunctionEdge s = two_voxels_with_a_short_junction_edge();
  SurfaceMesh& m = s.mesh;
  const auto triangles = m.triangles;
  VertexSeparationOptions o;
  o.min_distance = 1e-9;  // no unconnected pair that close
  o.min_edge_length = 1e-3;
  o.threads = 1;
  auto r = separate_close_vertices(m, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->pairs_found, 0);
  EXPECT_EQ(r->short_edges_found, 1);
  EXPECT_EQ(r->short_edges_lengthened, 1);
  EXPECT_NEAR(r->shortest_edge_before_mm, 1e-7, 1e-9);
  EXPECT_GE(shortest_edge(m), 1e-3);
  EXPECT_EQ(m.triangles, triangles);
  EXPECT_TRUE(find_self_intersections(m).empty());
  EXPECT_TRUE(closed(m));
}

TEST(CapRemoval, KeepsCapsAtLockedVertices) {
  SurfaceMesh m = tet_with_cap(1e-4);
  const auto tris = m.triangles;
  auto r = remove_caps(m, {0.01, {4}});  // the apex is locked
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->caps_removed, 0);
  EXPECT_EQ(r->caps_kept, 1);
  EXPECT_EQ(m.triangles, tris);
  EXPECT_EQ(remove_caps(m, {0.01, {4, 1}}).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace labelmesh::meshing
