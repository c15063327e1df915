#include "labelmesh/meshing/sizing.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "labelmesh/core/side_components.h"
#include "labelmesh/core/volume_correction.h"

namespace labelmesh::meshing {

std::vector<double> point_edge_lengths(const SurfaceMesh& mesh, const EdgeSizing& sizing) {
  std::vector<double> size(mesh.points.size(), 0.0);
  if (!sizing.enabled()) return size;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    double s = 0;
    for (Label l : mesh.labels[t])
      if (l != 0) s = edge_target(s, sizing.for_label(l));
    if (s <= 0) continue;
    for (std::int32_t v : mesh.triangles[t]) size[v] = edge_target(size[v], s);
  }
  return size;
}

EdgeSizing cap_by_thickness(const SurfaceMesh& mesh, const EdgeSizing& sizing, double elements_across,
                            double floor, std::map<Label, double>* thickness) {
  EdgeSizing out = sizing;
  if (!(sizing.edge_length > 0) || !(elements_across > 0)) return out;
  // Per closed piece, its volume and its boundary's area.
  const core::SideComponents pieces = core::side_components(mesh);
  const std::vector<double> volume = core::piece_volumes(mesh, pieces);
  std::vector<double> area(volume.size(), 0.0);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Vec3& p = mesh.points[mesh.triangles[t][0]];
    const Vec3& q = mesh.points[mesh.triangles[t][1]];
    const Vec3& r = mesh.points[mesh.triangles[t][2]];
    const double ux = q[0] - p[0], uy = q[1] - p[1], uz = q[2] - p[2];
    const double vx = r[0] - p[0], vy = r[1] - p[1], vz = r[2] - p[2];
    const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    const double a = 0.5 * std::sqrt(nx * nx + ny * ny + nz * nz);
    for (int side = 0; side < 2; ++side) {
      if (mesh.labels[t][side] == 0) continue;
      const std::int32_t piece = pieces.piece_of_side[2 * t + side];
      if (piece >= 0) area[piece] += a;
    }
  }
  // Per label, the volume-weighted median of its pieces' thickness: the thickness of most of its
  // volume, which the specks of a noisy segmentation do not pull down.
  std::map<Label, std::vector<std::pair<double, double>>> per_label;  // (thickness, volume)
  for (std::size_t i = 0; i < volume.size(); ++i)
    if (volume[i] > 0 && area[i] > 0) per_label[pieces.piece_label[i]].push_back({4.0 * volume[i] / area[i], volume[i]});
  for (auto& [l, v] : per_label) {
    if (l == 0) continue;
    std::sort(v.begin(), v.end());
    double total = 0;
    for (const auto& x : v) total += x.second;
    double seen = 0, d = v.back().first;
    for (const auto& x : v) {
      seen += x.second;
      if (seen >= 0.5 * total) {
        d = x.first;
        break;
      }
    }
    if (thickness) (*thickness)[l] = d;
    if (sizing.per_label.count(l)) continue;
    const double cap = std::max(d / elements_across, floor);
    if (cap < sizing.edge_length) out.per_label[l] = cap;
  }
  return out;
}

}  // namespace labelmesh::meshing
