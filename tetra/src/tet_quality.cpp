// Quality measures of a tet mesh. Per tet: signed volume (det / 6), the six dihedral angles from
// the outward normals of the four faces (dihedral at the edge shared by faces a and b is
// pi - angle(n_a, n_b)), and the radius-edge ratio, circumradius / shortest edge, with the
// circumradius |l_a^2 (b x c) + l_b^2 (c x a) + l_c^2 (a x b)| / (12 V) for the edge vectors
// a, b, c from vertex 0 (Shewchuk, "What is a good linear finite element?", 2002).
#include "labelmesh/tetra/tet_quality.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace labelmesh::tetra {

namespace {

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

constexpr double kPi = 3.14159265358979323846;

}  // namespace

TetMeasures measure_tets(const TetMesh& mesh) {
  TetMeasures m;
  m.tets = static_cast<std::int64_t>(mesh.tets.size());
  double min_dihedral = std::numeric_limits<double>::infinity();
  double max_dihedral = -std::numeric_limits<double>::infinity();
  double max_ratio = 0;
  bool any = false;
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    const Tet& tet = mesh.tets[t];
    const Label label = t < mesh.labels.size() ? mesh.labels[t] : 0;
    const Vec3& p0 = mesh.points[tet[0]];
    const Vec3 a = sub(mesh.points[tet[1]], p0), b = sub(mesh.points[tet[2]], p0),
               c = sub(mesh.points[tet[3]], p0);
    const double det = dot(a, cross(b, c));
    const double volume = det / 6.0;
    ++m.count_per_label[label];
    m.volume_per_label[label] += volume;
    if (!(volume > 0)) {
      ++m.inverted;
      continue;
    }
    any = true;
    // Outward normals of the faces opposite each vertex (positive orientation assumed).
    const Vec3 p[4] = {p0, mesh.points[tet[1]], mesh.points[tet[2]], mesh.points[tet[3]]};
    static const int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    Vec3 n[4];
    for (int f = 0; f < 4; ++f) {
      n[f] = cross(sub(p[kFace[f][1]], p[kFace[f][0]]), sub(p[kFace[f][2]], p[kFace[f][0]]));
      const double len = std::sqrt(dot(n[f], n[f]));
      for (double& x : n[f]) x /= len;
    }
    for (int f = 0; f < 4; ++f)
      for (int g = f + 1; g < 4; ++g) {
        const double cosine = std::clamp(dot(n[f], n[g]), -1.0, 1.0);
        const double dihedral = 180.0 - std::acos(cosine) * 180.0 / kPi;
        min_dihedral = std::min(min_dihedral, dihedral);
        max_dihedral = std::max(max_dihedral, dihedral);
      }
    const double la = dot(a, a), lb = dot(b, b), lc = dot(c, c);
    const Vec3 bc = cross(b, c), ca = cross(c, a), ab = cross(a, b);
    const Vec3 r{la * bc[0] + lb * ca[0] + lc * ab[0], la * bc[1] + lb * ca[1] + lc * ab[1],
                 la * bc[2] + lb * ca[2] + lc * ab[2]};
    const double circumradius = std::sqrt(dot(r, r)) / (2.0 * det);
    double shortest2 = std::min({la, lb, lc});
    for (const auto& [i, j] : {std::pair{1, 2}, std::pair{1, 3}, std::pair{2, 3}}) {
      const Vec3 e = sub(p[i], p[j]);
      shortest2 = std::min(shortest2, dot(e, e));
    }
    max_ratio = std::max(max_ratio, circumradius / std::sqrt(shortest2));
  }
  if (any) {
    m.min_dihedral_deg = min_dihedral;
    m.max_dihedral_deg = max_dihedral;
    m.max_radius_edge = max_ratio;
  }
  return m;
}

}  // namespace labelmesh::tetra
