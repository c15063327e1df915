// Analytic phantoms: each voxel centre gets the label of the shape it lies in; the truth function
// answers with the exact surface. Coordinates: origin 0, identity direction, so the voxel centre
// (i, j, k) is at (i * sx, j * sy, k * sz) mm.
#include "labelmesh/core/analytic_phantoms.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace labelmesh::core {

namespace {

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 scaled(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
Vec3 unit(const Vec3& a) { return scaled(a, 1.0 / std::sqrt(dot(a, a))); }

// An empty volume of n voxels along the first axis, covering the same length in mm on the others.
LabelVolume make_grid(int n, const Vec3& spacing) {
  LabelVolume v;
  v.spacing = spacing;
  for (int a = 0; a < 3; ++a)
    v.dims[a] = static_cast<std::int64_t>(std::ceil(n * spacing[0] / spacing[a] - 1e-9));
  v.labels.assign(v.voxel_count(), 0);
  return v;
}

template <class F>
void fill(LabelVolume& v, F&& label_at) {
  for (std::int64_t k = 0; k < v.dims[2]; ++k)
    for (std::int64_t j = 0; j < v.dims[1]; ++j)
      for (std::int64_t i = 0; i < v.dims[0]; ++i)
        v.labels[v.index(i, j, k)] = label_at(Vec3{i * v.spacing[0], j * v.spacing[1], k * v.spacing[2]});
}

Vec3 grid_centre(const LabelVolume& v) {
  return {0.5 * (v.dims[0] - 1) * v.spacing[0], 0.5 * (v.dims[1] - 1) * v.spacing[1],
          0.5 * (v.dims[2] - 1) * v.spacing[2]};
}

// The truth of a sphere (centre c, radius r) between a material inside and the background: the
// distance of p from it and the normal from the first label into the second (outward when the
// material comes first, material_first).
bool sphere_truth(const Vec3& c, double r, bool material_first, const Vec3& p, double* distance, Vec3* normal) {
  const Vec3 d = sub(p, c);
  const double len = std::sqrt(dot(d, d));
  if (len == 0) return false;
  *distance = std::abs(len - r);
  *normal = scaled(d, (material_first ? 1.0 : -1.0) / len);
  return true;
}

// Label 1 where the signed distance eval(p) < 0; the truth is its zero set, the normal its gradient
// (eval(p, &grad) returns the distance and, with grad, its unit gradient).
template <class Eval>
void set_single_label_shape(AnalyticPhantom& ph, Eval eval) {
  fill(ph.volume, [&](const Vec3& p) -> Label { return eval(p, nullptr) < 0 ? 1 : 0; });
  ph.truth = [=](Label a, Label b, const Vec3& p, double* distance, Vec3* normal) {
    if (!((a == 1 && b == 0) || (a == 0 && b == 1))) return false;
    Vec3 g;
    *distance = std::abs(eval(p, &g));
    *normal = a == 1 ? g : scaled(g, -1.0);
    return dot(g, g) > 0;
  };
}

}  // namespace

AnalyticPhantom make_touching_balls_phantom(int n, const Vec3& spacing) {
  AnalyticPhantom ph;
  ph.name = "touching_balls";
  ph.volume = make_grid(n, spacing);
  const Vec3 c = grid_centre(ph.volume);
  const double r = 0.3 * n * spacing[0], h = 0.2 * n * spacing[0];
  const Vec3 u = unit({1.0, 0.37, 0.23});
  const std::array<Vec3, 2> centre{sub(c, scaled(u, h)), Vec3{c[0] + h * u[0], c[1] + h * u[1], c[2] + h * u[2]}};
  // The union of the balls, split by the plane between them. Each ball's part beyond that plane
  // lies inside the other ball, so label 1 is ball 1's side, label 2 ball 2's.
  fill(ph.volume, [&](const Vec3& p) -> Label {
    const Vec3 d0 = sub(p, centre[0]), d1 = sub(p, centre[1]);
    if (dot(d0, d0) >= r * r && dot(d1, d1) >= r * r) return 0;
    return dot(u, sub(p, c)) < 0 ? 1 : 2;
  });
  ph.truth = [=](Label a, Label b, const Vec3& p, double* distance, Vec3* normal) {
    if (a == 0 || b == 0) {
      return sphere_truth(centre[(a == 0 ? b : a) - 1], r, b == 0, p, distance, normal);
    }
    *distance = std::abs(dot(u, sub(p, c)));
    *normal = a == 1 ? u : scaled(u, -1.0);  // from a into b
    return true;
  };
  return ph;
}

AnalyticPhantom make_cut_ball_phantom(int n, const Vec3& spacing) {
  AnalyticPhantom ph;
  ph.name = "cut_ball";
  ph.volume = make_grid(n, spacing);
  const Vec3 c = grid_centre(ph.volume);
  const double r = 0.4 * n * spacing[0];
  // Oblique planes (irrational-looking slopes, so terraces of every width occur), offset a little
  // from the centre so that the 8 pieces differ in size.
  const std::array<Vec3, 3> normals{unit({1.0, 0.31, 0.17}), unit({-0.23, 1.0, 0.37}),
                                    unit({0.29, -0.19, 1.0})};
  const std::array<double, 3> offsets{0.07 * r, -0.05 * r, 0.11 * r};
  auto side = [=](const Vec3& p, int i) { return dot(normals[i], sub(p, c)) - offsets[i]; };
  fill(ph.volume, [&](const Vec3& p) -> Label {
    const Vec3 d = sub(p, c);
    if (dot(d, d) >= r * r) return 0;
    Label l = 1;
    for (int i = 0; i < 3; ++i)
      if (side(p, i) > 0) l += Label{1} << i;
    return l;
  });
  ph.truth = [=](Label a, Label b, const Vec3& p, double* distance, Vec3* normal) {
    if (a == 0 || b == 0) return sphere_truth(c, r, b == 0, p, distance, normal);
    const int bits = (a - 1) ^ (b - 1);
    if (bits != 1 && bits != 2 && bits != 4) return false;  // they meet along a line only
    const int i = bits == 1 ? 0 : bits == 2 ? 1 : 2;
    const double s = side(p, i);
    *distance = std::abs(s);
    // From a into b: towards the positive side when b has the bit set.
    *normal = ((b - 1) & bits) ? normals[i] : scaled(normals[i], -1.0);
    return true;
  };
  return ph;
}

AnalyticPhantom make_nested_spheres_phantom(int n, const Vec3& spacing) {
  AnalyticPhantom ph;
  ph.name = "nested_spheres";
  ph.volume = make_grid(n, spacing);
  // Slightly off the grid centre so that the spheres do not share the grid's symmetry.
  Vec3 c = grid_centre(ph.volume);
  c = {c[0] + 0.31 * spacing[0], c[1] - 0.17 * spacing[0], c[2] + 0.23 * spacing[0]};
  const std::array<double, 3> radii{0.42 * n * spacing[0], 0.28 * n * spacing[0], 0.14 * n * spacing[0]};
  fill(ph.volume, [&](const Vec3& p) -> Label {
    const Vec3 d = sub(p, c);
    const double rr = dot(d, d);
    if (rr >= radii[0] * radii[0]) return 0;
    if (rr >= radii[1] * radii[1]) return 1;
    if (rr >= radii[2] * radii[2]) return 2;
    return 3;
  });
  ph.truth = [=](Label a, Label b, const Vec3& p, double* distance, Vec3* normal) {
    // Labels 1, 2, 3 from the outside in; the background is outside label 1.
    auto depth = [](Label l) { return l == 0 ? 0 : static_cast<int>(l); };
    const int da = depth(a), db = depth(b);
    if (std::abs(da - db) != 1) return false;
    const double r = radii[std::min(da, db)];
    const Vec3 d = sub(p, c);
    const double len = std::sqrt(dot(d, d));
    if (len == 0) return false;
    *distance = std::abs(len - r);
    *normal = scaled(d, (da > db ? 1.0 : -1.0) / len);  // from the inner label outwards
    return true;
  };
  return ph;
}

AnalyticPhantom make_torus_phantom(int n, const Vec3& spacing) {
  AnalyticPhantom ph;
  ph.name = "torus";
  ph.volume = make_grid(n, spacing);
  const Vec3 c = grid_centre(ph.volume);
  const double big = 0.3 * n * spacing[0], small = 0.12 * n * spacing[0];
  const Vec3 axis = unit({0.27, 0.41, 1.0});
  // Signed distance to the torus and its gradient.
  auto eval = [=](const Vec3& p, Vec3* grad) {
    const Vec3 d = sub(p, c);
    const double h = dot(d, axis);
    const Vec3 radial = sub(d, scaled(axis, h));
    const double rl = std::sqrt(dot(radial, radial));
    const Vec3 ring = rl > 0 ? scaled(radial, big / rl) : Vec3{big, 0, 0};
    const Vec3 q = sub(d, ring);
    const double ql = std::sqrt(dot(q, q));
    if (grad) *grad = ql > 0 ? scaled(q, 1.0 / ql) : Vec3{0, 0, 0};
    return ql - small;
  };
  set_single_label_shape(ph, eval);
  return ph;
}

AnalyticPhantom make_tube_phantom(int n, double radius_voxels, const Vec3& spacing) {
  AnalyticPhantom ph;
  ph.name = "tube";
  ph.volume = make_grid(n, spacing);
  const Vec3 c = grid_centre(ph.volume);
  const double len = 0.35 * n * spacing[0];
  const double r = radius_voxels * spacing[0];
  const Vec3 axis = unit({1.0, 0.43, 0.29});
  const Vec3 p0 = sub(c, scaled(axis, len));
  auto eval = [=](const Vec3& p, Vec3* grad) {
    const Vec3 d = sub(p, p0);
    const double t = std::clamp(dot(d, axis), 0.0, 2 * len);
    const Vec3 q = sub(d, scaled(axis, t));
    const double ql = std::sqrt(dot(q, q));
    if (grad) *grad = ql > 0 ? scaled(q, 1.0 / ql) : Vec3{0, 0, 0};
    return ql - r;
  };
  set_single_label_shape(ph, eval);
  return ph;
}

}  // namespace labelmesh::core
