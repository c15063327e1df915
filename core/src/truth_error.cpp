// Truth error of a surface against an analytic phantom: per-triangle normal angle and centroid
// distance, summarised as mean / 95th percentile / maximum and RMS.
#include "labelmesh/core/truth_error.h"

#include "labelmesh/core/mesh_measures.h"

#include <algorithm>
#include <map>
#include <cmath>
#include <vector>

namespace labelmesh::core {

namespace {
constexpr double kPi = 3.14159265358979323846;
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double angle_deg(const Vec3& u, const Vec3& v) {
  const double c = dot(u, v) / std::sqrt(dot(u, u) * dot(v, v));
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / kPi;
}
}  // namespace

TruthError measure_truth_error(const SurfaceMesh& mesh, const AnalyticPhantom& phantom) {
  TruthError e;
  const auto& sp = phantom.volume.spacing;
  const double voxel = std::min({sp[0], sp[1], sp[2]});
  std::vector<double> angles;
  angles.reserve(mesh.triangles.size());
  double sum_d2 = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& v = mesh.triangles[t];
    const Vec3 &a = mesh.points[v[0]], &b = mesh.points[v[1]], &c = mesh.points[v[2]];
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = mesh.points[v[k]];
      const Vec3 u = sub(mesh.points[v[(k + 1) % 3]], p), w = sub(mesh.points[v[(k + 2) % 3]], p);
      if (dot(u, u) > 0 && dot(w, w) > 0) e.min_triangle_angle_deg = std::min(e.min_triangle_angle_deg, angle_deg(u, w));
    }
    const Vec3 n = cross(sub(b, a), sub(c, a));
    const Vec3 centroid{(a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3, (a[2] + b[2] + c[2]) / 3};
    double distance = 0;
    Vec3 truth_normal{0, 0, 0};
    if (dot(n, n) == 0 ||
        !phantom.truth(mesh.labels[t][0], mesh.labels[t][1], centroid, &distance, &truth_normal)) {
      ++e.skipped;
      continue;
    }
    const double ang = angle_deg(n, truth_normal);
    angles.push_back(ang);
    const double dv = distance / voxel;
    sum_d2 += dv * dv;
    e.max_distance_voxels = std::max(e.max_distance_voxels, dv);
  }
  e.measured = static_cast<std::int64_t>(angles.size());
  if (angles.empty()) return e;
  double sum = 0;
  for (double x : angles) sum += x;
  e.mean_normal_deg = sum / static_cast<double>(angles.size());
  e.rms_distance_voxels = std::sqrt(sum_d2 / static_cast<double>(angles.size()));
  const std::size_t k95 = std::min(angles.size() - 1, static_cast<std::size_t>(0.95 * static_cast<double>(angles.size())));
  std::nth_element(angles.begin(), angles.begin() + static_cast<std::ptrdiff_t>(k95), angles.end());
  e.p95_normal_deg = angles[k95];
  e.max_normal_deg = *std::max_element(angles.begin(), angles.end());
  return e;
}

double worst_label_volume_error_percent(const SurfaceMesh& mesh, const LabelVolume& volume,
                                        std::int64_t min_voxels) {
  std::map<Label, std::int64_t> count;
  for (Label l : volume.labels)
    if (l != 0) ++count[l];
  const auto vol = enclosed_volume_per_label(mesh);
  double worst = 0;
  for (const auto& [l, c] : count) {
    if (c < min_voxels) continue;
    const double want = static_cast<double>(c) * volume.voxel_volume();
    const double have = vol.count(l) ? vol.at(l) : 0.0;
    worst = std::max(worst, 100.0 * std::abs(have - want) / want);
  }
  return worst;
}

}  // namespace labelmesh::core
