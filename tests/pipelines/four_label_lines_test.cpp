// The whole pipeline on the cut-ball phantom (core/analytic_phantoms.h), whose three oblique
// planes cross in lines where four labels meet: there smoothing lays two junction curves onto
// each other, and what the junction zip leaves of them (caps, needles) becomes the worst surface
// triangles and the worst tets. The zip with its short-edge collapse (zip_collapse_voxels)
// against the zip without it; angles computed here, from the returned meshes.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>

#include "labelmesh/core/analytic_phantoms.h"
#include <map>
#include "labelmesh/pipelines/pipeline.h"

namespace labelmesh {
namespace {

using json = nlohmann::json;
constexpr double kPi = 3.14159265358979323846;

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }

// The six dihedral angles of tet abcd (degrees), from the normals of the two faces at each edge.
std::array<double, 6> dihedrals(const std::array<Vec3, 4>& p) {
  std::array<double, 6> out{};
  int k = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      int o[2], n = 0;
      for (int m = 0; m < 4; ++m)
        if (m != i && m != j) o[n++] = m;
      const Vec3 e = sub(p[j], p[i]);
      // The components of the other two vertices perpendicular to the edge: their angle is the
      // dihedral angle at the edge.
      Vec3 u = sub(p[o[0]], p[i]), w = sub(p[o[1]], p[i]);
      const double ee = dot(e, e);
      for (int d = 0; d < 3; ++d) {
        u[d] -= dot(sub(p[o[0]], p[i]), e) / ee * e[d];
        w[d] -= dot(sub(p[o[1]], p[i]), e) / ee * e[d];
      }
      out[k++] = std::acos(std::clamp(dot(u, w) / (norm(u) * norm(w)), -1.0, 1.0)) * 180 / kPi;
    }
  return out;
}

struct Figures {
  int thin_triangles = 0;  // smallest angle under 5 degrees
  int bad_tets = 0;        // a dihedral angle under 10 or over 165 degrees
  double worst = 90;       // min(smallest dihedral, 180 - largest) over all tets
  json zip;                // report.json surface.junction_zip
  double worst_volume_error_percent = 0;  // tets per label against the voxels
};

Figures run(const core::AnalyticPhantom& ph, double collapse_voxels) {
  pipelines::PipelineOptions po;
  po.threads = 2;
  po.zip_collapse_voxels = collapse_voxels;
  auto res = pipelines::run_pipeline(ph.volume, {}, po);
  EXPECT_TRUE(res.ok()) << res.status().message();
  Figures f;
  if (!res.ok()) return f;
  const SurfaceMesh& s = res->surface;
  for (const Triangle& t : s.triangles) {
    double smallest = 180;
    for (int c = 0; c < 3; ++c) {
      const Vec3 u = sub(s.points[t[(c + 1) % 3]], s.points[t[c]]), w = sub(s.points[t[(c + 2) % 3]], s.points[t[c]]);
      smallest = std::min(smallest, std::acos(std::clamp(dot(u, w) / (norm(u) * norm(w)), -1.0, 1.0)) * 180 / kPi);
    }
    if (smallest < 5) ++f.thin_triangles;
  }
  const TetMesh& m = res->tets;
  std::map<Label, double> volume;
  for (std::size_t i = 0; i < m.tets.size(); ++i) {
    const std::array<Vec3, 4> p{m.points[m.tets[i][0]], m.points[m.tets[i][1]], m.points[m.tets[i][2]], m.points[m.tets[i][3]]};
    const auto a = dihedrals(p);
    const double lo = *std::min_element(a.begin(), a.end()), hi = *std::max_element(a.begin(), a.end());
    f.worst = std::min({f.worst, lo, 180 - hi});
    if (lo < 10 || hi > 165) ++f.bad_tets;
    volume[m.labels[i]] += dot(sub(p[1], p[0]), cross(sub(p[2], p[0]), sub(p[3], p[0]))) / 6;
  }
  std::map<Label, double> voxels;
  const double voxel = ph.volume.spacing[0] * ph.volume.spacing[1] * ph.volume.spacing[2];
  for (Label l : ph.volume.labels) voxels[l] += voxel;
  for (const auto& [l, v] : voxels)
    if (l != 0) f.worst_volume_error_percent = std::max(f.worst_volume_error_percent, std::abs(volume[l] / v - 1) * 100);
  f.zip = json::parse(res->report_json)["surface"]["junction_zip"];
  return f;
}

// Measured at n = 64, without and with the collapse: surface triangles under 5 degrees 18 -> 0,
// tets outside 10-165 degrees 81 -> 0, worst angle 1.23 -> 11.21 degrees, worst label volume
// 0.016% both (at 128^3, bench/make_phantom.py: 56 -> 0, 170 -> 8, 0.28 -> 6.06 degrees).
TEST(FourLabelLines, ZipCollapseOfShortEdgesMendsTheCutBallsWorstTrianglesAndTets) {
  const auto ph = core::make_cut_ball_phantom(64);
  const Figures plain = run(ph, 0), collapsed = run(ph, 0.1);
  ASSERT_GT(plain.thin_triangles, 4) << "the phantom no longer shows the defect this test is about";
  EXPECT_GT(collapsed.zip["short_edges_found"].get<int>(), 0);
  EXPECT_GT(collapsed.zip["triangles_collapsed"].get<int>(), 0);
  EXPECT_FALSE(collapsed.zip["undone"].get<bool>());
  EXPECT_FALSE(plain.zip.contains("short_edges_found") && plain.zip["short_edges_found"].get<int>() > 0);
  EXPECT_LE(collapsed.thin_triangles, plain.thin_triangles / 4);
  EXPECT_LT(collapsed.bad_tets, plain.bad_tets / 3);
  EXPECT_GT(collapsed.worst, plain.worst + 3);
  EXPECT_GT(collapsed.worst, 5.0);
  // Every label keeps its voxel volume (the pipeline's volume correction follows the collapse).
  EXPECT_LT(collapsed.worst_volume_error_percent, 0.5);
  EXPECT_LT(plain.worst_volume_error_percent, 0.5);
}

}  // namespace
}  // namespace labelmesh
