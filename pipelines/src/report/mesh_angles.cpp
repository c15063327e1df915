// Angle histograms of the final meshes, for report.html when report.json has no "quality"
// section: tet dihedral angles (6 per tet) and surface triangle angles (3 per triangle).
#include <algorithm>
#include <cmath>
#include <map>

#include "report_parts.h"

namespace labelmesh::pipelines::report {
namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

void add(AngleHistogram& h, double deg) {
  auto it = std::upper_bound(h.edges_deg.begin(), h.edges_deg.end(), deg);
  std::size_t bin = it == h.edges_deg.begin() ? 0 : static_cast<std::size_t>(it - h.edges_deg.begin()) - 1;
  bin = std::min(bin, h.counts.size() - 1);  // the last edge belongs to the last bin
  h.counts[bin] += 1;
  h.min_deg = h.min_deg ? std::min(*h.min_deg, deg) : deg;
}

AngleHistogram empty_histogram(const std::vector<double>& edges) {
  AngleHistogram h;
  h.edges_deg = edges;
  h.counts.assign(edges.size() > 1 ? edges.size() - 1 : 1, 0.0);
  return h;
}

// The 6 interior dihedral angles (degrees) of a positive tet; false if it is not positive.
bool tet_dihedrals(const TetMesh& m, const Tet& t, double out[6]) {
  const Vec3 &p0 = m.points[t[0]], &p1 = m.points[t[1]], &p2 = m.points[t[2]], &p3 = m.points[t[3]];
  if (dot(cross(sub(p1, p0), sub(p2, p0)), sub(p3, p0)) <= 0) return false;
  // Outward-or-inward face normals, consistently: face opposite vertex i.
  const Vec3 n[4] = {cross(sub(p2, p1), sub(p3, p1)), cross(sub(p3, p0), sub(p2, p0)),
                     cross(sub(p1, p0), sub(p3, p0)), cross(sub(p2, p0), sub(p1, p0))};
  int k = 0;
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) {
      const double d = std::sqrt(dot(n[i], n[i]) * dot(n[j], n[j]));
      const double c = d > 0 ? std::clamp(-dot(n[i], n[j]) / d, -1.0, 1.0) : 1.0;
      out[k++] = std::acos(c) * kDeg;
    }
  }
  return true;
}

}  // namespace

std::vector<double> default_dihedral_edges() {
  return {0, 5, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 130, 140, 150, 160, 165, 170, 175, 180};
}

std::vector<double> default_triangle_angle_edges() {
  std::vector<double> e;
  for (int d = 0; d <= 180; d += 5) e.push_back(d);
  return e;
}

AngleHistogram dihedral_histogram(const TetMesh& tets, const std::vector<double>& edges,
                                  std::vector<std::pair<Label, double>>* min_per_label) {
  AngleHistogram h = empty_histogram(edges);
  std::map<Label, double> m;
  double a[6];
  for (std::size_t i = 0; i < tets.tets.size(); ++i) {
    if (!tet_dihedrals(tets, tets.tets[i], a)) continue;
    for (double d : a) add(h, d);
    if (min_per_label) {
      const double lo = *std::min_element(a, a + 6);
      const Label l = i < tets.labels.size() ? tets.labels[i] : 0;
      auto [it, fresh] = m.try_emplace(l, lo);
      if (!fresh) it->second = std::min(it->second, lo);
    }
  }
  if (min_per_label) min_per_label->assign(m.begin(), m.end());
  return h;
}

AngleHistogram triangle_angle_histogram(const SurfaceMesh& surface, const std::vector<double>& edges) {
  AngleHistogram h = empty_histogram(edges);
  for (const Triangle& t : surface.triangles) {
    const Vec3* p[3] = {&surface.points[t[0]], &surface.points[t[1]], &surface.points[t[2]]};
    const Vec3 n = cross(sub(*p[1], *p[0]), sub(*p[2], *p[0]));
    if (dot(n, n) == 0) continue;
    for (int k = 0; k < 3; ++k) {
      const Vec3 e1 = sub(*p[(k + 1) % 3], *p[k]), e2 = sub(*p[(k + 2) % 3], *p[k]);
      add(h, std::atan2(std::sqrt(dot(cross(e1, e2), cross(e1, e2))), dot(e1, e2)) * kDeg);
    }
  }
  return h;
}

}  // namespace labelmesh::pipelines::report
