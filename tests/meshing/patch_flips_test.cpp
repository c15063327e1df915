// Tests of the two surface-improvement passes inside interface patches: edge flips
// (meshing/patch_flips.h) and tangential vertex relaxation (meshing/patch_relaxation.h). Each on
// a hand-built case with a known answer, its refusals, and the smoothed and simplified cut-ball
// phantom (three oblique planes through a ball: junction curves, four labels on a line), on
// which every guarantee of the surface must survive.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "labelmesh/core/analytic_phantoms.h"
#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/smooth.h"
#include "labelmesh/meshing/distance.h"
#include "labelmesh/meshing/patch_flips.h"
#include "labelmesh/meshing/patch_relaxation.h"
#include "labelmesh/meshing/repair.h"
#include "labelmesh/meshing/simplify.h"
#include "labelmesh/meshing/validate.h"
#include "labelmesh/meshing/wedge_order.h"

namespace labelmesh::meshing {
namespace {

double min_angle_deg(const SurfaceMesh& m, const Triangle& t) {
  double best = 180;
  for (int c = 0; c < 3; ++c) {
    const Vec3 &a = m.points[t[c]], &b = m.points[t[(c + 1) % 3]], &d = m.points[t[(c + 2) % 3]];
    const Vec3 u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v{d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    const double cosv = (u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) /
                        std::sqrt((u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
    best = std::min(best, std::acos(std::clamp(cosv, -1.0, 1.0)) * 180 / M_PI);
  }
  return best;
}

// Edge (a < b) -> number of triangles on it.
std::map<std::pair<std::int32_t, std::int32_t>, int> edge_counts(const SurfaceMesh& m) {
  std::map<std::pair<std::int32_t, std::int32_t>, int> e;
  for (const Triangle& t : m.triangles)
    for (int c = 0; c < 3; ++c) ++e[{std::min(t[c], t[(c + 1) % 3]), std::max(t[c], t[(c + 1) % 3])}];
  return e;
}

// A pyramid of label 1 over a rhombus base (diagonals 6 and 2), the base split along its long
// diagonal 0-2: two 18.4-degree triangles. Outward-wound.
SurfaceMesh rhombus_pyramid(double lift_1 = 0) {
  SurfaceMesh m;
  m.points = {{3, 0, 0}, {0, 1, lift_1}, {-3, 0, 0}, {0, -1, 0}, {0, 0, 2}};
  m.triangles = {{0, 2, 1}, {0, 3, 2}, {0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
  m.labels.assign(m.triangles.size(), LabelPair{1, 0});
  return m;
}

TEST(PatchFlips, FlipsTheLongDiagonalOfAFlatRhombus) {
  SurfaceMesh m = rhombus_pyramid();
  const SurfaceMesh before = m;
  auto r = flip_patch_edges(m, PatchFlipOptions{});
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->flips, 1);
  EXPECT_EQ(r->flips_undone, 0);
  const auto edges = edge_counts(m);
  EXPECT_EQ(edges.count({0, 2}), 0u);
  ASSERT_EQ(edges.count({1, 3}), 1u);
  EXPECT_EQ(edges.at({1, 3}), 2);
  EXPECT_EQ(m.points, before.points);  // no vertex moves
  EXPECT_NEAR(r->min_angle_deg_before, std::atan(1.0 / 3) * 180 / M_PI, 1e-9);
  double base_min = 180;
  for (int t : {0, 1}) base_min = std::min(base_min, min_angle_deg(m, m.triangles[t]));
  EXPECT_NEAR(base_min, std::atan(3.0 / 4) * 180 / M_PI, 1e-9);  // 36.87 degrees
  EXPECT_NEAR(core::enclosed_volume_per_label(m).at(1), core::enclosed_volume_per_label(before).at(1), 1e-12);
  for (const auto& [l, open] : core::open_edges_per_label(m)) EXPECT_EQ(open, 0) << l;
  EXPECT_NEAR(r->volume_moved_mm3, 0, 1e-12);
}

TEST(PatchFlips, RefusesFoldedPairsAndOtherLabelPairs) {
  {
    SurfaceMesh m = rhombus_pyramid(1.5);  // the base folds by ~56 degrees along 0-2
    const SurfaceMesh before = m;
    auto r = flip_patch_edges(m, PatchFlipOptions{});
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->flips, 0);
    EXPECT_EQ(m.triangles, before.triangles);
  }
  {
    SurfaceMesh m = rhombus_pyramid();
    m.labels[1] = LabelPair{1, 2};  // the two base triangles are in different patches
    m.labels[4] = m.labels[5] = LabelPair{1, 2};
    const SurfaceMesh before = m;
    auto r = flip_patch_edges(m, PatchFlipOptions{});
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(m.triangles, before.triangles);
  }
  {
    SurfaceMesh m = rhombus_pyramid();
    m.node_classes.assign(m.points.size(), NodeClass::kDomain);
    m.node_classes[3] = NodeClass::kFrozen;
    const SurfaceMesh before = m;
    auto r = flip_patch_edges(m, PatchFlipOptions{});
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(m.triangles, before.triangles);
  }
  {
    SurfaceMesh m = rhombus_pyramid();
    m.triangles[0][0] = 7;
    EXPECT_EQ(flip_patch_edges(m, PatchFlipOptions{}).status().code(), StatusCode::kInvalidArgument);
  }
}

// The cut ball at 48^3, smoothed and simplified as the pipeline does.
SurfaceMesh simplified_cut_ball() {
  const auto phantom = core::make_cut_ball_phantom(48);
  auto raw = core::extract_surface(phantom.volume);
  EXPECT_TRUE(raw.ok());
  const std::vector<Vec3> lattice = raw->points;
  core::SmoothOptions so;
  so.set_voxel_frame(phantom.volume);
  EXPECT_TRUE(core::smooth_surface(*raw, so).ok());
  EXPECT_TRUE(repair_self_intersections(*raw, lattice).ok());
  SimplifyOptions sim;
  sim.max_error = 0.5;
  EXPECT_TRUE(simplify_surface(*raw, sim).ok());
  return *raw;
}

// Triangles with an angle under `deg` degrees.
int small(const SurfaceMesh& s, double deg) {
  int n = 0;
  for (const Triangle& t : s.triangles) n += min_angle_deg(s, t) < deg;
  return n;
}

// For the runs in one piece and in slabs below: the first run (in one piece) sets the count of
// triangles under 25 degrees; each run in slabs leaves about as many, and all runs in slabs give
// the same `result`, whatever their thread count.
template <class T>
void compare_with_one_piece(const SurfaceMesh& m, int blocks, const T& result, int& small_in_one_piece,
                            T& in_slabs) {
  if (blocks == 0) {
    small_in_one_piece = small(m, 25);
    return;
  }
  std::printf("triangles under 25 degrees: %d in one piece, %d in %d slabs\n", small_in_one_piece, small(m, 25), blocks);
  EXPECT_LE(small(m, 25), small_in_one_piece * 11 / 10 + 5);
  if (in_slabs.empty()) {
    in_slabs = result;
  } else {
    EXPECT_EQ(result, in_slabs);
  }
}

// In one piece and in slabs (block_triangles a fifth of the surface: 5 blocks and the seams'
// run), with 1 and 2 threads: the same guarantees, and in slabs about as many thin triangles left
// as in one piece.
TEST(PatchFlips, KeepsEveryGuaranteeOfASimplifiedPhantomSurface) {
  const SurfaceMesh before = simplified_cut_ball();
  ASSERT_TRUE(find_self_intersections(before).empty());
  int small_in_one_piece = 0;
  std::vector<Triangle> in_slabs;
  for (const auto& [blocks, threads] : {std::pair{0, 2}, std::pair{5, 2}, std::pair{5, 1}}) {
    SCOPED_TRACE(testing::Message() << blocks << " blocks, " << threads << " threads");
    SurfaceMesh m = before;
    PatchFlipOptions o;
    o.max_deviation = 0.1;
    o.block_triangles = blocks ? static_cast<std::int64_t>(before.triangles.size()) / blocks : 0;
    o.threads = threads;
    auto r = flip_patch_edges(m, o);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_GT(r->flips, 50) << "the simplified surface has pairs worth flipping";
    // Nothing but the diagonals inside patches changed.
    EXPECT_EQ(m.points, before.points);
    EXPECT_EQ(m.node_classes, before.node_classes);
    EXPECT_EQ(core::triangles_per_label_pair(m), core::triangles_per_label_pair(before));
    std::set<std::pair<std::int32_t, std::int32_t>> junction_before, junction_after;
    for (const auto& [e, n] : edge_counts(before))
      if (n >= 3) junction_before.insert(e);
    for (const auto& [e, n] : edge_counts(m)) {
      if (!junction_before.count(e)) EXPECT_LE(n, 2) << "a flip made a non-manifold edge";
      if (n >= 3) junction_after.insert(e);
    }
    EXPECT_EQ(junction_after, junction_before);
    for (const auto& [l, open] : core::open_edges_per_label(m)) EXPECT_EQ(open, 0) << "label " << l;
    EXPECT_TRUE(find_self_intersections(m).empty());
    EXPECT_TRUE(find_wedge_violations(m).empty());
    EXPECT_TRUE(find_degenerate_triangles(m).empty());
    // Per-label volume: each flip sweeps a tetrahedron at most 0.1 mm high.
    const auto v0 = core::enclosed_volume_per_label(before), v1 = core::enclosed_volume_per_label(m);
    for (const auto& [l, v] : v0) EXPECT_NEAR(v1.at(l), v, 0.002 * v) << "label " << l;
    // Better triangles: fewer small angles, and the worst no worse.
    EXPECT_LT(small(m, 20), small(before, 20) * 85 / 100) << small(m, 20) << " vs " << small(before, 20);
    EXPECT_GE(r->min_angle_deg_after, r->min_angle_deg_before - 1e-9);
    // Flipping again finds (almost) nothing more: the rounds ran to the end.
    SurfaceMesh again_mesh = m;
    auto again = flip_patch_edges(again_mesh, o);
    ASSERT_TRUE(again.ok());
    EXPECT_LE(again->flips, r->flips / 50);
    compare_with_one_piece(m, blocks, m.triangles, small_in_one_piece, in_slabs);
  }
}

// A 2 mm cube of label 1 whose top face is a fan around an off-centre vertex 8 at (0.3, 0.4, 2).
SurfaceMesh cube_with_off_centre_top() {
  SurfaceMesh m;
  m.points = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}, {0, 0, 2}, {2, 0, 2}, {2, 2, 2}, {0, 2, 2}, {0.3, 0.4, 2}};
  m.triangles = {{0, 2, 1}, {0, 3, 2}, {4, 5, 8}, {5, 6, 8}, {6, 7, 8}, {7, 4, 8}, {0, 1, 5}, {0, 5, 4},
                 {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  m.labels.assign(m.triangles.size(), LabelPair{1, 0});
  return m;
}

TEST(PatchRelaxation, MovesAnOffCentreVertexTowardsItsStarsCentreWithinTheFace) {
  SurfaceMesh m = cube_with_off_centre_top();
  const SurfaceMesh before = m;
  for (const auto& [l, open] : core::open_edges_per_label(m)) ASSERT_EQ(open, 0);
  auto r = relax_patch_vertices(m, PatchRelaxOptions{});
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_GT(r->moves, 0);
  // Only vertex 8 moves (the cube's corners are corners: their stars fold by 55 degrees).
  for (int v = 0; v < 8; ++v) EXPECT_EQ(m.points[v], before.points[v]) << v;
  EXPECT_NEAR(m.points[8][2], 2.0, 1e-12);  // it stays on the face
  const auto off = [](const Vec3& p) { return std::hypot(p[0] - 1, p[1] - 1); };
  EXPECT_LT(off(m.points[8]), 0.5 * off(before.points[8]));
  double star_before = 180, star_after = 180;
  for (int t = 2; t < 6; ++t) {
    star_before = std::min(star_before, min_angle_deg(before, before.triangles[t]));
    star_after = std::min(star_after, min_angle_deg(m, m.triangles[t]));
  }
  EXPECT_GT(star_after, star_before + 5);
  EXPECT_EQ(m.triangles, before.triangles);
  EXPECT_NEAR(core::enclosed_volume_per_label(m).at(1), 8.0, 1e-12);  // a flat face: no volume moves
  EXPECT_LE(r->max_move_mm, 1.0);
}

// A cap in the star: vertex 8 lies 0.01 from the top face's edge 4-5 and 0.02 above the face,
// so the cap (4, 5, 8) is a 1-degree triangle whose normal tilts 63 degrees off the face's.
// Moving 8 off the edge turns that normal back onto the face's: a turn the guard must not refuse
// for a thin triangle (it did, and the caps at junction curves stayed), as long as the triangle
// ends up facing like the star's well-shaped ones.
TEST(PatchRelaxation, MovesAVertexOffTheEdgeItCapsThoughTheCapsNormalTurns) {
  SurfaceMesh m = cube_with_off_centre_top();
  m.points[8] = {1, 0.01, 2.02};
  const SurfaceMesh before = m;
  ASSERT_LT(min_angle_deg(m, m.triangles[2]), 2.0);
  auto r = relax_patch_vertices(m, PatchRelaxOptions{});
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_GT(r->moves, 0);
  for (int v = 0; v < 8; ++v) EXPECT_EQ(m.points[v], before.points[v]) << v;
  EXPECT_GT(m.points[8][1], 0.2) << "off the edge";
  EXPECT_GT(min_angle_deg(m, m.triangles[2]), 10.0);
  // Every top triangle faces up: none folded.
  for (int t = 2; t < 6; ++t) {
    const Triangle& tr = m.triangles[t];
    const Vec3 &a = m.points[tr[0]], &b = m.points[tr[1]], &c = m.points[tr[2]];
    const double nz = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    EXPECT_GT(nz, 0) << t;
  }
  EXPECT_TRUE(find_self_intersections(m).empty());
}

TEST(PatchRelaxation, LeavesVerticesOnTwoPatchesFrozenOnesAndBadOptionsAlone) {
  {
    SurfaceMesh m = cube_with_off_centre_top();
    m.labels[2] = LabelPair{1, 2};  // vertex 8's star spans two patches now
    const SurfaceMesh before = m;
    PatchRelaxOptions o;
    o.relax_curves = false;  // (with it, 8 may slide along the edges of triangle 2, a curve now)
    ASSERT_TRUE(relax_patch_vertices(m, o).ok());
    EXPECT_EQ(m.points, before.points);
  }
  {
    SurfaceMesh m = cube_with_off_centre_top();
    m.node_classes.assign(m.points.size(), NodeClass::kDomain);
    m.node_classes[8] = NodeClass::kFrozen;
    const SurfaceMesh before = m;
    ASSERT_TRUE(relax_patch_vertices(m, PatchRelaxOptions{}).ok());
    EXPECT_EQ(m.points, before.points);
  }
  SurfaceMesh m = cube_with_off_centre_top();
  PatchRelaxOptions bad;
  bad.step = 0;
  EXPECT_EQ(relax_patch_vertices(m, bad).status().code(), StatusCode::kInvalidArgument);
  m.triangles[0][0] = 42;
  EXPECT_EQ(relax_patch_vertices(m, PatchRelaxOptions{}).status().code(), StatusCode::kInvalidArgument);
}

double segment_distance(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 d{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w{x[0] - a[0], x[1] - a[1], x[2] - a[2]};
  const double l2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  const double s = l2 > 0 ? std::clamp((w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) / l2, 0.0, 1.0) : 0.0;
  const Vec3 e{w[0] - s * d[0], w[1] - s * d[1], w[2] - s * d[2]};
  return std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
}

// Three pages (half-planes) at 0, 120 and 240 degrees around the z axis, each a strip of quads
// one unit wide: the axis is a junction curve of three labels whose vertex 3 (of 0..6) sits at
// z = 3.6 instead of 3, so the triangles beside it are skewed.
SurfaceMesh three_page_book() {
  SurfaceMesh m;
  const int n = 6;
  for (int i = 0; i <= n; ++i) m.points.push_back({0, 0, i == 3 ? 3.6 : double(i)});
  m.node_classes.assign(m.points.size(), NodeClass::kJunction);
  m.node_classes[0] = m.node_classes[n] = NodeClass::kFrozen;  // the curve's ends
  const std::array<LabelPair, 3> labels{LabelPair{1, 3}, LabelPair{1, 2}, LabelPair{2, 3}};
  for (int k = 0; k < 3; ++k) {
    const double a = k * 2.0943951023931953;
    const auto first = static_cast<std::int32_t>(m.points.size());
    for (int i = 0; i <= n; ++i) {
      m.points.push_back({std::cos(a), std::sin(a), double(i)});
      m.node_classes.push_back(NodeClass::kFrozen);  // the pages' far edges stay
    }
    for (int i = 0; i < n; ++i) {
      Triangle t1{i, i + 1, first + i}, t2{i + 1, first + i + 1, first + i};
      if (k == 0) {
        std::swap(t1[0], t1[1]);
        std::swap(t2[0], t2[1]);
      }
      m.triangles.push_back(t1);
      m.triangles.push_back(t2);
      m.labels.push_back(labels[k]);
      m.labels.push_back(labels[k]);
    }
  }
  return m;
}

TEST(PatchRelaxation, SlidesAJunctionVertexAlongItsCurve) {
  SurfaceMesh m = three_page_book();
  ASSERT_TRUE(find_wedge_violations(m).empty());
  const SurfaceMesh before = m;
  auto r = relax_patch_vertices(m, PatchRelaxOptions{});
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_GT(r->moves, 0);
  // Vertex 3 moved back towards z = 3, staying on the axis; nothing else moved (all frozen).
  EXPECT_EQ(m.points[3][0], 0.0);
  EXPECT_EQ(m.points[3][1], 0.0);
  EXPECT_LT(m.points[3][2], 3.4);
  EXPECT_GE(m.points[3][2], 3.0);
  for (std::size_t v = 0; v < m.points.size(); ++v)
    if (v != 3) EXPECT_EQ(m.points[v], before.points[v]) << v;
  EXPECT_GT(r->min_angle_deg_after, r->min_angle_deg_before);
  EXPECT_TRUE(find_wedge_violations(m).empty());
  // Off, the curve stays.
  SurfaceMesh off = before;
  PatchRelaxOptions o;
  o.relax_curves = false;
  ASSERT_TRUE(relax_patch_vertices(off, o).ok());
  EXPECT_EQ(off.points, before.points);
}

// In one piece and in slabs (block_triangles a fifth of the surface: 5 blocks and the seams'
// run), with 1 and 2 threads: the same guarantees, and in slabs about as many thin triangles
// left as in one piece.
TEST(PatchRelaxation, KeepsEveryGuaranteeOfASimplifiedPhantomSurface) {
  SurfaceMesh flipped = simplified_cut_ball();
  PatchFlipOptions fo;
  fo.max_deviation = 0.1;
  ASSERT_TRUE(flip_patch_edges(flipped, fo).ok());
  const SurfaceMesh before = flipped;
  int small_in_one_piece = 0;
  std::vector<Vec3> in_slabs;
  for (const auto& [blocks, threads] : {std::pair{0, 2}, std::pair{5, 2}, std::pair{5, 1}}) {
    SCOPED_TRACE(testing::Message() << blocks << " blocks, " << threads << " threads");
    SurfaceMesh m = before;
    PatchRelaxOptions ro;
    ro.block_triangles = blocks ? static_cast<std::int64_t>(before.triangles.size()) / blocks : 0;
    ro.threads = threads;
    auto r = relax_patch_vertices(m, ro);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_GT(r->moves, 100);
    EXPECT_EQ(m.triangles, before.triangles);
    EXPECT_EQ(m.labels, before.labels);
    // Frozen vertices stay; junction and domain-junction vertices (on curves where three or more
    // labels meet) stay on their curve as it was: on a segment from where they were to one of
    // their neighbours.
    const core::Csr vt = core::vertex_triangles(before);
    int curve_moves = 0;
    for (std::size_t v = 0; v < m.points.size(); ++v) {
      const NodeClass c = before.node_classes[v];
      if (c == NodeClass::kFrozen) EXPECT_EQ(m.points[v], before.points[v]) << v;
      if ((c != NodeClass::kJunction && c != NodeClass::kDomainJunction) || m.points[v] == before.points[v]) continue;
      ++curve_moves;
      double nearest = 1e300;
      for (std::int64_t k = vt.offsets[v]; k < vt.offsets[v + 1]; ++k)
        for (std::int32_t w : before.triangles[vt.ids[k]])
          if (w != static_cast<std::int32_t>(v))
            nearest = std::min(nearest, segment_distance(m.points[v], before.points[v], before.points[w]));
      EXPECT_LT(nearest, 1e-9) << v;
    }
    EXPECT_GT(curve_moves, 10);
    EXPECT_TRUE(find_self_intersections(m).empty());
    EXPECT_TRUE(find_wedge_violations(m).empty());
    EXPECT_TRUE(find_degenerate_triangles(m).empty());
    // On the surface it began on (vertices are projected onto it; the triangles between them
    // are chords): within a quarter voxel, and volumes within 0.5%.
    const auto h = hausdorff_distance(before, m);
    EXPECT_LT(h.symmetric, 0.25) << h.symmetric;
    const auto v0 = core::enclosed_volume_per_label(before), v1 = core::enclosed_volume_per_label(m);
    for (const auto& [l, v] : v0) EXPECT_NEAR(v1.at(l), v, 0.005 * v) << "label " << l;
    EXPECT_LT(small(m, 20), small(before, 20) * 3 / 4) << small(m, 20) << " vs " << small(before, 20);
    EXPECT_GE(r->min_angle_deg_after, r->min_angle_deg_before - 1e-9);
    compare_with_one_piece(m, blocks, m.points, small_in_one_piece, in_slabs);
  }
}

// The angle-based target beside the centroid: on the same phantom it leaves fewer thin
// triangles than the centroid alone, with the same guarantees (checked above with the defaults,
// which use it).
TEST(PatchRelaxation, AngleBasedTargetLeavesFewerThinTrianglesThanTheCentroidAlone) {
  SurfaceMesh start = simplified_cut_ball();
  PatchFlipOptions fo;
  fo.max_deviation = 0.1;
  ASSERT_TRUE(flip_patch_edges(start, fo).ok());
  SurfaceMesh centroid = start, both = start;
  PatchRelaxOptions o;
  o.angle_based = false;
  ASSERT_TRUE(relax_patch_vertices(centroid, o).ok());
  o.angle_based = true;
  auto r = relax_patch_vertices(both, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  for (const double deg : {20.0, 30.0})
    EXPECT_LT(small(both, deg), small(centroid, deg)) << deg << " degrees: " << small(both, deg) << " vs "
                                                    << small(centroid, deg) << " (before " << small(start, deg) << ")";
  EXPECT_TRUE(find_self_intersections(both).empty());
  EXPECT_TRUE(find_wedge_violations(both).empty());
  EXPECT_LT(hausdorff_distance(start, both).symmetric, 0.25);
}

}  // namespace
}  // namespace labelmesh::meshing
