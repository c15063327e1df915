// Agreement measures on shapes whose answers are known: tet meshes of boxes (exactly on voxel
// centres, so the tie rule is exercised), shifted boxes (Dice known), lost components, and
// surfaces (ray parity) including the raw extracted surface of a ball.
#include "labelmesh/meshing/agreement.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/parallel.h"
#include "synthetic_volumes.h"

namespace labelmesh {
namespace {

using meshing::agreement_with_surface;
using meshing::agreement_with_tets;

// Tet mesh of the box lo + [0, n]^3 * h (n^3 cubes of edge h), each cube split into the 6 Kuhn
// tets (conforming across cubes), label `label`. Appends to `m`.
void add_box_tets(TetMesh& m, Vec3 lo, std::array<int, 3> n, double h, Label label) {
  const auto base = static_cast<std::int32_t>(m.points.size());
  auto id = [&](int i, int j, int k) { return base + i + (n[0] + 1) * (j + (n[1] + 1) * k); };
  for (int k = 0; k <= n[2]; ++k)
    for (int j = 0; j <= n[1]; ++j)
      for (int i = 0; i <= n[0]; ++i) m.points.push_back({lo[0] + h * i, lo[1] + h * j, lo[2] + h * k});
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
        for (const auto& p : perms) {
          int c[3] = {i, j, k};
          Tet t{};
          t[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[p[s]];
            t[s + 1] = id(c[0], c[1], c[2]);
          }
          m.tets.push_back(t);
          m.labels.push_back(label);
        }
}

// Closed triangle surface of the box [lo, hi], label pair {label, 0}, outward.
SurfaceMesh box_surface(Vec3 lo, Vec3 hi, Label label) {
  SurfaceMesh s;
  for (int c = 0; c < 8; ++c) s.points.push_back({c & 1 ? hi[0] : lo[0], c & 2 ? hi[1] : lo[1], c & 4 ? hi[2] : lo[2]});
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    s.triangles.push_back({q[0], q[1], q[2]});
    s.triangles.push_back({q[0], q[2], q[3]});
    s.labels.push_back({label, 0});
    s.labels.push_back({label, 0});
  }
  return s;
}

LabelVolume box_volume(int n, int lo, int hi, Label label = 1) {
  return testing::make_volume(n, n, n, [=](auto i, auto j, auto k) -> Label {
    return (i >= lo && i <= hi && j >= lo && j <= hi && k >= lo && k <= hi) ? label : 0;
  });
}

const meshing::LabelAgreement& of(const meshing::AgreementReport& r, Label l) {
  for (const auto& a : r.per_label) {
    if (a.label == l) return a;
  }
  ADD_FAILURE() << "label " << l << " not in the report";
  return r.per_label.front();
}

TEST(Agreement, BoxOfTetsWithCornersBetweenCentresHasDiceOne) {
  // Voxels 2..7 of label 1; the mesh covers [1.5, 7.5]^3, every unit cube's centre (a voxel
  // centre) lies on the diagonal shared by its 6 tets: the tie rule gives it to exactly one.
  const LabelVolume v = box_volume(10, 2, 7);
  TetMesh m;
  add_box_tets(m, {1.5, 1.5, 1.5}, {6, 6, 6}, 1.0, 1);
  const auto r = agreement_with_tets(v, m, {.threads = 2});
  EXPECT_EQ(r.overlapping_voxels, 0);
  const auto& a = of(r, 1);
  EXPECT_EQ(a.input_voxels, 216);
  EXPECT_EQ(a.mesh_voxels, 216);
  EXPECT_DOUBLE_EQ(a.dice, 1.0);
  EXPECT_NEAR(a.mesh_volume_mm3, 216.0, 1e-9);
  EXPECT_NEAR(a.volume_difference_percent, 0.0, 1e-9);
  // The tet boundary is the voxel boundary: distance 0 both ways.
  EXPECT_NEAR(a.distance.max, 0.0, 1e-12);
  EXPECT_EQ(a.input_components, 1);
  EXPECT_EQ(a.mesh_components, 1);
  EXPECT_TRUE(a.lost_components.empty());
  EXPECT_TRUE(r.labels_missing.empty());
  EXPECT_EQ(a.boundary_faces, 6 * 36);
}

TEST(Agreement, CentresOnFacesEdgesAndVerticesAreCountedOnce) {
  // Corners at voxel centres: centres lie on tet faces, edges and vertices everywhere. The
  // perturbation by (d, d^2, d^3) keeps the boundary faces x = 2, y = 2, z = 2 and drops
  // x = 7, y = 7, z = 7, so exactly voxels 2..6 are claimed, each once.
  const LabelVolume v = box_volume(10, 2, 6);
  TetMesh m;
  add_box_tets(m, {2, 2, 2}, {5, 5, 5}, 1.0, 1);
  const auto r = agreement_with_tets(v, m, {.threads = 2});
  EXPECT_EQ(r.overlapping_voxels, 0);
  EXPECT_EQ(of(r, 1).mesh_voxels, 125);
  EXPECT_DOUBLE_EQ(of(r, 1).dice, 1.0);
  // Also with two labels sharing the plane x = 4.5 + 0.5 = 5: centres on it go to one side only.
  TetMesh two;
  add_box_tets(two, {2, 2, 2}, {3, 5, 5}, 1.0, 1);
  add_box_tets(two, {5, 2, 2}, {2, 5, 5}, 1.0, 2);
  std::int64_t overlaps = -1;
  const auto labels = meshing::voxelise_tets(v, two, 1, &overlaps);
  EXPECT_EQ(overlaps, 0);
  EXPECT_EQ(std::count(labels.begin(), labels.end(), 1), 3 * 25);
  EXPECT_EQ(std::count(labels.begin(), labels.end(), 2), 2 * 25);
}

TEST(Agreement, ShiftedBoxLosesTheComputedShare) {
  // Shifting the mesh by 0.6 voxel along x moves its centres from i = 2..7 to 3..8: overlap 5/6.
  const LabelVolume v = box_volume(12, 2, 7);
  TetMesh m;
  add_box_tets(m, {2.1, 1.5, 1.5}, {3, 3, 3}, 2.0, 1);
  const auto r = agreement_with_tets(v, m, {.threads = 1});
  const auto& a = of(r, 1);
  EXPECT_EQ(a.mesh_voxels, 216);
  EXPECT_EQ(a.overlap_voxels, 180);
  EXPECT_NEAR(a.dice, 2.0 * 180 / 432, 1e-12);
  // Both boundary faces x = 1.5 and x = 7.5 are 0.6 from the mesh; y and z faces touch it.
  EXPECT_NEAR(a.voxels_to_mesh.max, 0.6, 1e-9);
  EXPECT_NEAR(a.mesh_to_voxels.max, 0.6, 1e-9);
  // Anisotropic spacing: the same shift in index units gives the same Dice.
  LabelVolume w = v;
  w.spacing = {0.5, 2.0, 3.0};
  TetMesh mw;
  add_box_tets(mw, {0, 0, 0}, {3, 3, 3}, 1.0, 1);
  for (auto& p : mw.points) p = {(2.1 + 2 * p[0]) * 0.5, (1.5 + 2 * p[1]) * 2.0, (1.5 + 2 * p[2]) * 3.0};
  EXPECT_NEAR(of(agreement_with_tets(w, mw), 1).dice, 2.0 * 180 / 432, 1e-12);
}

TEST(Agreement, LostComponentIsListedWithSizeAndPlace) {
  LabelVolume v = box_volume(12, 2, 7);
  // A separate 3-voxel piece of label 1 at i = 10, j = 5, k = 4..6.
  for (int k = 4; k <= 6; ++k) v.labels[v.index(10, 5, k)] = 1;
  v.origin = {10, 20, 30};
  TetMesh m;
  add_box_tets(m, {11.5, 21.5, 31.5}, {6, 6, 6}, 1.0, 1);
  const auto a = of(agreement_with_tets(v, m), 1);
  EXPECT_EQ(a.input_components, 2);
  EXPECT_EQ(a.mesh_components, 1);
  ASSERT_EQ(a.lost_components.size(), 1u);
  const auto& lost = a.lost_components[0];
  EXPECT_EQ(lost.voxels, 3);
  EXPECT_NEAR(lost.centroid_mm[0], 20.0, 1e-12);
  EXPECT_NEAR(lost.centroid_mm[1], 25.0, 1e-12);
  EXPECT_NEAR(lost.centroid_mm[2], 35.0, 1e-12);
  EXPECT_EQ(lost.index_min, (std::array<std::int64_t, 3>{10, 5, 4}));
  EXPECT_EQ(lost.index_max, (std::array<std::int64_t, 3>{10, 5, 6}));
  // 26-connectivity joins a piece touching the box at a corner only; 6 does not.
  LabelVolume c = box_volume(12, 2, 7);
  c.labels[c.index(8, 8, 8)] = 1;
  EXPECT_EQ(of(agreement_with_tets(c, m, {.connectivity = 6}), 1).input_components, 2);
  EXPECT_EQ(of(agreement_with_tets(c, m, {.connectivity = 26}), 1).input_components, 1);
}

TEST(Agreement, MissingAndExtraLabelsAndTetComponents) {
  const LabelVolume v = testing::make_volume(12, 6, 6, [](auto i, auto j, auto k) -> Label {
    if (j < 1 || j > 4 || k < 1 || k > 4) return 0;
    return i >= 1 && i <= 4 ? 1 : (i >= 7 && i <= 10 ? 2 : 0);
  });
  TetMesh m;  // label 1 twice (two separate boxes, the second where label 2 is), label 5 nowhere in the input
  add_box_tets(m, {0.5, 0.5, 0.5}, {4, 4, 4}, 1.0, 1);
  add_box_tets(m, {6.5, 0.5, 0.5}, {4, 4, 4}, 1.0, 1);
  add_box_tets(m, {20, 20, 20}, {1, 1, 1}, 1.0, 5);
  const auto r = agreement_with_tets(v, m);
  EXPECT_EQ(r.labels_missing, std::vector<Label>{2});
  EXPECT_EQ(r.labels_extra, std::vector<Label>{5});
  EXPECT_EQ(of(r, 1).mesh_components, 2);
  EXPECT_EQ(of(r, 1).input_components, 1);
  EXPECT_NEAR(of(r, 1).dice, 2.0 * 64 / (64 + 128), 1e-12);
  EXPECT_EQ(of(r, 2).mesh_voxels, 0);
  EXPECT_EQ(of(r, 2).dice, 0.0);
  EXPECT_EQ(of(r, 2).lost_components.size(), 1u);
  EXPECT_TRUE(std::isinf(of(r, 2).distance.max));
}

TEST(Agreement, InterfaceSurfaceFollowsTheLabelPairConvention) {
  TetMesh m;
  add_box_tets(m, {0, 0, 0}, {2, 2, 2}, 1.0, 3);
  add_box_tets(m, {2, 0, 0}, {2, 2, 2}, 1.0, 1);
  // Merge the coincident points so the boxes share faces.
  std::vector<std::int32_t> remap(m.points.size());
  std::vector<Vec3> unique;
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    auto it = std::find(unique.begin(), unique.end(), m.points[i]);
    remap[i] = static_cast<std::int32_t>(it - unique.begin());
    if (it == unique.end()) unique.push_back(m.points[i]);
  }
  for (auto& t : m.tets)
    for (auto& p : t) p = remap[p];
  m.points = unique;
  std::vector<std::pair<Label, std::int64_t>> comp;
  const SurfaceMesh s = meshing::tet_interface_surface(m, &comp);
  EXPECT_EQ(comp, (std::vector<std::pair<Label, std::int64_t>>{{1, 1}, {3, 1}}));
  std::int64_t between = 0;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const auto& lp = s.labels[t];
    const Vec3 &a = s.points[s.triangles[t][0]], &b = s.points[s.triangles[t][1]], &c = s.points[s.triangles[t][2]];
    const Vec3 n{(b[1] - a[1]) * (c[2] - a[2]) - (b[2] - a[2]) * (c[1] - a[1]),
                 (b[2] - a[2]) * (c[0] - a[0]) - (b[0] - a[0]) * (c[2] - a[2]),
                 (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])};
    if (lp[1] != 0) {
      ++between;
      EXPECT_EQ(lp, (LabelPair{1, 3}));
      EXPECT_LT(n[0], 0);  // outward for label 1 (x > 2), towards label 3
    }
  }
  EXPECT_EQ(between, 8);  // the shared 2x2 square, 2 triangles per unit square
  EXPECT_EQ(s.triangles.size(), 8u + 2 * (5 * 8));  // plus each box's 5 outer 2x2 sides
  // Matched in passes over ranges of the smallest vertex: the same surface, in the same order,
  // for any pass size (1: a pass per vertex; 40: passes that split a vertex's faces never).
  for (const std::int64_t per_pass : {1, 5, 40, 1000}) {
    std::vector<std::pair<Label, std::int64_t>> comp_p;
    const SurfaceMesh p = meshing::tet_interface_surface(m, &comp_p, per_pass);
    EXPECT_EQ(p.triangles, s.triangles) << per_pass;
    EXPECT_EQ(p.labels, s.labels) << per_pass;
    EXPECT_EQ(comp_p, comp) << per_pass;
  }
}

// A mesh of 288,000 tets (the parallel sort splits its faces among the threads): the same
// surface, in the same order, and the same regions for 1, 2 and 5 threads and in one pass or
// many; the counts match the box (each cube face 2 triangles).
TEST(Agreement, TetInterfaceSurfaceOfManyChunksIsTheSameForAnyThreadCount) {
  TetMesh m;
  const std::array<int, 3> n{40, 40, 30};
  add_box_tets(m, {0, 0, 0}, n, 1.0, 1);
  for (std::size_t t = 0; t < m.tets.size(); ++t) m.labels[t] = (t / 6) % n[0] < 20 ? 1 : 2;  // cube i < 20
  std::vector<std::pair<Label, std::int64_t>> comp;
  SurfaceMesh s;
  core::with_threads(1, [&] { s = meshing::tet_interface_surface(m, &comp); });
  EXPECT_EQ(comp, (std::vector<std::pair<Label, std::int64_t>>{{1, 1}, {2, 1}}));
  std::int64_t outer = 0, between = 0;
  for (const LabelPair& lp : s.labels) (lp[1] == 0 ? outer : between) += 1;
  EXPECT_EQ(outer, 2 * 2 * (n[0] * n[1] + n[1] * n[2] + n[0] * n[2]));
  EXPECT_EQ(between, 2 * n[1] * n[2]);
  for (int threads : {2, 5})
    for (const std::int64_t per_pass : {std::int64_t{0}, std::int64_t{300000}}) {
      std::vector<std::pair<Label, std::int64_t>> comp_p;
      SurfaceMesh p;
      core::with_threads(threads, [&] { p = meshing::tet_interface_surface(m, &comp_p, per_pass); });
      EXPECT_EQ(p.triangles, s.triangles) << threads << " " << per_pass;
      EXPECT_EQ(p.labels, s.labels) << threads << " " << per_pass;
      EXPECT_EQ(comp_p, comp) << threads << " " << per_pass;
    }
}

TEST(Agreement, BoxSurfaceByRayParity) {
  for (const double lo : {1.5, 2.0}) {
    // lo = 2: the box's faces pass through voxel centres; the rays through its edges and
    // corners must count once. Centres on x = 2 are inside (t <= i), x = 7 outside; in j and
    // k the perturbation keeps 2 and drops 7: voxels 2..6. For lo = 1.5 the box [1.5, 6.5]
    // holds the same centres.
    const SurfaceMesh s = box_surface({lo, lo, lo}, {lo + 5, lo + 5, lo + 5}, 4);
    const LabelVolume v = box_volume(10, 2, 6, 4);
    std::int64_t overlaps = -1, odd = -1;
    const auto labels = meshing::voxelise_surface(v, s, 2, &overlaps, &odd);
    EXPECT_EQ(overlaps, 0);
    EXPECT_EQ(odd, 0);
    EXPECT_EQ(std::count(labels.begin(), labels.end(), 4), 125) << lo;
    const auto r = agreement_with_surface(v, s);
    EXPECT_EQ(r.source, "surface");
    EXPECT_DOUBLE_EQ(of(r, 4).dice, 1.0) << lo;
    EXPECT_NEAR(of(r, 4).mesh_volume_mm3, 125.0, 1e-9);
    EXPECT_EQ(of(r, 4).mesh_components, 1);
  }
}

TEST(Agreement, RawSurfaceOfSplitBallReproducesTheVoxels) {
  // The raw extracted surface runs between voxel centres: voxelised back it is the input.
  LabelVolume v = testing::split_ball(20, 7.3);
  v.spacing = {0.8, 1.0, 1.3};
  v.origin = {-5, 3, 7};
  core::ExtractOptions eo;
  auto s = core::extract_surface(v, eo);
  ASSERT_TRUE(s.ok());
  const auto r = agreement_with_surface(v, *s, {.threads = 2});
  EXPECT_EQ(r.overlapping_voxels, 0);
  EXPECT_EQ(r.odd_crossing_lines, 0);
  for (Label l : {1, 2}) {
    const auto& a = of(r, l);
    EXPECT_GT(a.input_voxels, 500);
    EXPECT_DOUBLE_EQ(a.dice, 1.0) << l;
    EXPECT_EQ(a.input_components, 1);
    EXPECT_EQ(a.mesh_components, 1);
    // Raw surface vertices lie on voxel faces or cut their corners: within half a voxel.
    EXPECT_LT(a.distance.max, 0.5 * 1.3 * std::sqrt(3.0)) << l;
    EXPECT_LT(a.distance.mean, 0.3) << l;
    EXPECT_LE(a.distance.hd95, a.distance.max);
  }
  // Thread count changes nothing in the report.
  EXPECT_EQ(meshing::voxelise_surface(v, *s, 1), meshing::voxelise_surface(v, *s, 2));
  const auto r1 = agreement_with_surface(v, *s, {.threads = 1});
  const auto r3 = agreement_with_surface(v, *s, {.threads = 3});
  ASSERT_EQ(r1.per_label.size(), r3.per_label.size());
  for (std::size_t i = 0; i < r1.per_label.size(); ++i) {
    const auto &a = r1.per_label[i], &b = r3.per_label[i];
    EXPECT_EQ(a.mesh_voxels, b.mesh_voxels);
    EXPECT_EQ(a.distance.mean, b.distance.mean);
    EXPECT_EQ(a.distance.hd95, b.distance.hd95);
    EXPECT_EQ(a.distance.max, b.distance.max);
    EXPECT_EQ(a.mesh_components, b.mesh_components);
  }
}

TEST(Agreement, SurfacePiecesTouchingAlongAnEdgeStayApart) {
  // Two boxes of label 1 meeting only along an edge: two 6-connected components, and two
  // pieces of the raw surface (their triangles meet only at a non-manifold edge).
  const LabelVolume v = testing::make_volume(10, 10, 6, [](auto i, auto j, auto k) -> Label {
    if (k < 1 || k > 4) return 0;
    if (i >= 1 && i <= 3 && j >= 1 && j <= 3) return 1;
    if (i >= 4 && i <= 6 && j >= 4 && j <= 6) return 1;
    return 0;
  });
  auto s = core::extract_surface(v, {});
  ASSERT_TRUE(s.ok());
  const auto a = of(agreement_with_surface(v, *s), 1);
  EXPECT_EQ(a.input_components, 2);
  EXPECT_EQ(a.mesh_components, 2);
  EXPECT_DOUBLE_EQ(a.dice, 1.0);
  EXPECT_EQ(of(agreement_with_surface(v, *s, {.connectivity = 26}), 1).input_components, 1);
}

TEST(Agreement, VoxeliseTetsIsThreadIndependent) {
  const LabelVolume v = box_volume(16, 2, 12);
  TetMesh m;
  add_box_tets(m, {1.3, 1.7, 1.1}, {7, 7, 7}, 1.7, 2);
  add_box_tets(m, {3.0, 3.0, 3.0}, {3, 3, 3}, 1.3, 3);  // overlaps the first: ties by tet index
  std::int64_t o1 = 0, o2 = 0;
  const auto a = meshing::voxelise_tets(v, m, 1, &o1);
  const auto b = meshing::voxelise_tets(v, m, 2, &o2);
  EXPECT_EQ(a, b);
  EXPECT_EQ(o1, o2);
  EXPECT_GT(o1, 0);
}

}  // namespace
}  // namespace labelmesh
