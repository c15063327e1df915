// Tests of tetra::move_surface_vertices on the liver phantom's tets (TetGen and the sliver pass,
// as the pipeline hands them over): the tets still conform to the moved surface (the pass's
// independent check, conformity.h) and stay positive; only vertices with no triangle on the
// background move, each to a point of one of its own triangles as they were (so the surface keeps
// its shape); the worst angle does not get worse and the bad tets get fewer; labels' volumes
// change by less than 0.01%.
#include "labelmesh/tetra/surface_moves.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "conformity.h"
#include "smoothed_surface.h"
#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/mesh_measures.h"
#include "labelmesh/core/phantom.h"
#include "labelmesh/meshing/validate.h"
#include "labelmesh/tetra/sliver_pass.h"
#include "labelmesh/tetra/tet_quality.h"
#include "labelmesh/tetra/tetrahedralize.h"

namespace labelmesh::tetra {
namespace {

double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 sub3(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 cross3(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// Whether p lies in triangle (a, b, c), to round-off: in its plane and inside its edges.
bool on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = cross3(sub3(b, a), sub3(c, a));
  const double nn = std::sqrt(dot3(n, n));
  if (!(nn > 0)) return false;
  const double scale = std::sqrt(std::max({dot3(sub3(b, a), sub3(b, a)), dot3(sub3(c, a), sub3(c, a))}));
  if (std::abs(dot3(n, sub3(p, a))) / nn > 1e-9 * scale) return false;
  const Vec3* v[3] = {&a, &b, &c};
  for (int i = 0; i < 3; ++i) {
    const Vec3 e = cross3(sub3(*v[(i + 1) % 3], *v[i]), sub3(p, *v[i]));
    if (dot3(e, n) < -1e-9 * nn * scale) return false;
  }
  return true;
}

// The liver phantom's smoothed surface and its tets after TetGen and the sliver pass, as the
// pipeline hands them over; built once for the tests that share it.
struct PhantomTets {
  SurfaceMesh surface;
  TetMesh tets;
};
const PhantomTets& phantom_tets() {
  static const PhantomTets made = [] {
    PhantomTets p;
    p.surface = testing_support::smoothed_surface(core::make_liver_phantom(32));
    TetrahedralizeOptions to;
    to.preserve_surface = true;
    auto t0 = tetrahedralize(p.surface, to);
    EXPECT_TRUE(t0.ok()) << t0.status().message();
    if (!t0.ok()) return p;
    auto t1 = remove_slivers(p.surface, *t0, SliverPassOptions{});
    EXPECT_TRUE(t1.ok()) << t1.status().message();
    if (t1.ok()) p.tets = *t1;
    return p;
  }();
  return made;
}

// Whether surface vertex v has a triangle on the background (label 0).
bool touches_background(const SurfaceMesh& s, const core::Csr& tris, std::size_t v) {
  for (std::int64_t k = tris.offsets[v]; k < tris.offsets[v + 1]; ++k) {
    const auto t = static_cast<std::size_t>(tris.ids[k]);
    if (s.labels[t][0] == 0 || s.labels[t][1] == 0) return true;
  }
  return false;
}

// Whether p lies on one of surface vertex v's triangles of `s`.
bool on_own_triangle(const SurfaceMesh& s, const core::Csr& tris, std::size_t v, const Vec3& p) {
  for (std::int64_t k = tris.offsets[v]; k < tris.offsets[v + 1]; ++k) {
    const Triangle& tr = s.triangles[static_cast<std::size_t>(tris.ids[k])];
    if (on_triangle(p, s.points[tr[0]], s.points[tr[1]], s.points[tr[2]])) return true;
  }
  return false;
}

double worst_angle(const TetMeasures& m) { return std::min(m.min_dihedral_deg, 180 - m.max_dihedral_deg); }

// The vertices of `s` that moved in `moved_surface`: each lies on one of its own triangles as they
// were and is not frozen. Returns how many moved, and how many of them touch the background.
std::pair<std::int64_t, std::int64_t> expect_moves_on_own_triangles(const SurfaceMesh& s, const SurfaceMesh& moved_surface) {
  const core::Csr tris = core::vertex_triangles(s);
  std::int64_t count = 0, on_background = 0;
  for (std::size_t v = 0; v < s.points.size(); ++v) {
    if (moved_surface.points[v] == s.points[v]) continue;
    ++count;
    on_background += touches_background(s, tris, v) ? 1 : 0;
    EXPECT_TRUE(on_own_triangle(s, tris, v, moved_surface.points[v])) << "vertex " << v;
    EXPECT_NE(s.node_classes[v], NodeClass::kFrozen) << "vertex " << v;
  }
  return {count, on_background};
}

// The moved tets: none inverted, the worst angle not lower, fewer bad tets. Returns the measures
// before and after.
std::pair<TetMeasures, TetMeasures> expect_tets_improved(const TetMesh& before, const TetMesh& moved,
                                                         const SurfaceMoveReport& r) {
  TetMeasures mb = measure_tets(before), ma = measure_tets(moved);
  EXPECT_EQ(ma.inverted, 0);
  EXPECT_GE(worst_angle(ma), worst_angle(mb));
  EXPECT_LT(r.bad_after, r.bad_before);
  return {std::move(mb), std::move(ma)};
}

TEST(SurfaceMoves, KeepTheSurfaceAndConformityAndRaiseTheWorstAngle) {
  const SurfaceMesh& s = phantom_tets().surface;
  const TetMesh& before = phantom_tets().tets;
  ASSERT_FALSE(s.triangles.empty());
  ASSERT_FALSE(before.tets.empty());

  SurfaceMesh moved_surface = s;
  TetMesh moved = before;
  SurfaceMoveOptions o;
  o.min_dihedral_deg = 15;  // more bad tets than the report's 10-165, so that more vertices try
  o.max_dihedral_deg = 160;
  SurfaceMoveReport r;
  ASSERT_TRUE(move_surface_vertices(moved_surface, moved, o, &r).ok());
  ASSERT_GT(r.vertices_moved, 0);
  EXPECT_EQ(internal::check_conformity(moved_surface, moved), "");
  EXPECT_EQ(moved.tets, before.tets);
  EXPECT_EQ(moved.labels, before.labels);
  EXPECT_EQ(moved_surface.triangles, s.triangles);

  // Which vertices moved, and where to: none on the background without a crossing test.
  const auto [count, on_background] = expect_moves_on_own_triangles(s, moved_surface);
  EXPECT_EQ(count, r.vertices_moved);
  EXPECT_EQ(on_background, 0);

  const auto [mb, ma] = expect_tets_improved(before, moved, r);
  for (const auto& [label, v] : mb.volume_per_label) EXPECT_NEAR(ma.volume_per_label.at(label), v, 1e-4 * v) << label;
}

// With a crossing test, vertices on the background move too. The moved surface still crosses
// nothing (checked globally), each moved vertex lies on one of its own triangles as they were,
// the tets conform and stay positive, and every label's tets fill exactly what its surface
// encloses (overlapping tets would fill more). A test that refuses every move keeps every
// background vertex where it was.
TEST(SurfaceMoves, BackgroundVerticesMoveOnlyWhereTheirTrianglesCrossNothing) {
  const SurfaceMesh& s = phantom_tets().surface;
  const TetMesh& before = phantom_tets().tets;
  ASSERT_FALSE(before.tets.empty());
  ASSERT_TRUE(meshing::find_self_intersections(s).empty());
  SurfaceMoveOptions o;
  o.min_dihedral_deg = 15;
  o.max_dihedral_deg = 160;
  std::int64_t checks = 0;
  o.crossing_free = [&](const SurfaceMesh& m, std::span<const std::int32_t> triangles) {
    ++checks;
    return meshing::find_self_intersections_among(m, triangles, 1).empty();
  };
  SurfaceMesh moved_surface = s;
  TetMesh moved = before;
  SurfaceMoveReport r;
  ASSERT_TRUE(move_surface_vertices(moved_surface, moved, o, &r).ok());
  EXPECT_GT(r.background_vertices_moved, 0);
  EXPECT_GE(checks, r.background_vertices_moved);
  EXPECT_TRUE(meshing::find_self_intersections(moved_surface).empty());
  EXPECT_EQ(internal::check_conformity(moved_surface, moved), "");
  EXPECT_EQ(moved.tets, before.tets);

  const auto [count, on_background] = expect_moves_on_own_triangles(s, moved_surface);
  EXPECT_EQ(count, r.vertices_moved);
  EXPECT_EQ(on_background, r.background_vertices_moved);

  const auto [mb, ma] = expect_tets_improved(before, moved, r);
  const auto enclosed = core::enclosed_volume_per_label(moved_surface);
  for (const auto& [label, v] : ma.volume_per_label) {
    EXPECT_NEAR(v, enclosed.at(label), 1e-9 * v) << label;
    EXPECT_NEAR(v, mb.volume_per_label.at(label), 1e-4 * v) << label;
  }

  // A crossing test that refuses everything: no background vertex moves.
  SurfaceMesh refused_surface = s;
  TetMesh refused = before;
  o.crossing_free = [](const SurfaceMesh&, std::span<const std::int32_t>) { return false; };
  ASSERT_TRUE(move_surface_vertices(refused_surface, refused, o, &r).ok());
  EXPECT_EQ(r.background_vertices_moved, 0);
  EXPECT_GT(r.crossing_vetoes, 0);
  EXPECT_EQ(expect_moves_on_own_triangles(s, refused_surface).second, 0);
}

TEST(SurfaceMoves, RefusesTetsThatDoNotConform) {
  auto extracted = core::extract_surface(core::make_liver_phantom(24), {});
  ASSERT_TRUE(extracted.ok());
  SurfaceMesh s = std::move(extracted).value();
  TetrahedralizeOptions to;
  to.preserve_surface = true;
  auto t0 = tetrahedralize(s, to);
  ASSERT_TRUE(t0.ok()) << t0.status().message();
  TetMesh tets = *t0;
  SurfaceMesh other = s;
  other.points[other.triangles[0][0]][0] += 0.25;  // no longer a tet point
  SurfaceMoveOptions o;
  o.min_dihedral_deg = 60;  // every tet is bad: the pass must look at the conformity
  const std::vector<Vec3> points = tets.points;
  EXPECT_FALSE(move_surface_vertices(other, tets, o).ok());
  EXPECT_EQ(tets.points, points);
}

// The conformity a caller has checked (the sliver pass's SliverPassReport::surface_faces) is
// taken instead of a check of its own: the same moves as with the check. Faces of another
// surface are refused.
TEST(SurfaceMoves, TakeTheCallersCheckedFacesAndRefuseFacesThatDoNotMatch) {
  const SurfaceMesh& s = phantom_tets().surface;
  const TetMesh& before = phantom_tets().tets;
  std::vector<std::array<std::int32_t, 3>> faces;
  ASSERT_EQ(internal::check_conformity(s, before, &faces), "");
  SurfaceMoveOptions o;
  o.min_dihedral_deg = 15;
  o.max_dihedral_deg = 160;
  SurfaceMesh checked_surface = s, given_surface = s;
  TetMesh checked = before, given = before;
  SurfaceMoveReport rc, rg;
  ASSERT_TRUE(move_surface_vertices(checked_surface, checked, o, &rc).ok());
  o.surface_faces = &faces;
  ASSERT_TRUE(move_surface_vertices(given_surface, given, o, &rg).ok());
  ASSERT_GT(rg.vertices_moved, 0);
  EXPECT_EQ(given.points, checked.points);
  EXPECT_EQ(given_surface.points, checked_surface.points);
  EXPECT_EQ(rg.moves, rc.moves);

  // One triangle's corners rotated: they no longer name its points.
  std::vector<std::array<std::int32_t, 3>> wrong = faces;
  std::rotate(wrong[7].begin(), wrong[7].begin() + 1, wrong[7].end());
  o.surface_faces = &wrong;
  TetMesh untouched = before;
  SurfaceMesh untouched_surface = s;
  EXPECT_FALSE(move_surface_vertices(untouched_surface, untouched, o).ok());
  EXPECT_EQ(untouched.points, before.points);
  wrong.pop_back();
  EXPECT_FALSE(move_surface_vertices(untouched_surface, untouched, o).ok());
}

}  // namespace
}  // namespace labelmesh::tetra
