// Label slices with the final surface's cut contours: the standard visual check of a mesh
// against its segmentation.
//
// A slice holds one index axis at a voxel-centre layer. Voxels are filled with their label
// colour (nearest neighbour), resampled so that pixels are square in millimetres whatever the
// spacing. The surface (physical LPS mm) is mapped back to continuous index coordinates with
// the inverse of index_to_physical (direction matrix and spacing), each triangle is intersected
// with the plane index[axis] = layer, and the resulting segments are drawn over the colours.
// The picture is oriented radiologically from the direction matrix: the in-plane index axis
// closest to the wanted screen-right direction goes right (flipped if it points the other way),
// the other goes up, so an oblique or flipped image still shows left on the right, etc.
// Line drawing is a plain DDA, written by hand (a few lines; no raster library is linked).
#include <algorithm>
#include <cmath>

#include "report_parts.h"

namespace labelmesh::pipelines::report {
namespace {

// Inverse of a row-major 3x3 matrix; identity if singular.
std::array<double, 9> inverse3(const std::array<double, 9>& m) {
  const double a = m[0], b = m[1], c = m[2], d = m[3], e = m[4], f = m[5], g = m[6], h = m[7], i = m[8];
  const double A = e * i - f * h, B = -(d * i - f * g), C = d * h - e * g;
  const double det = a * A + b * B + c * C;
  if (std::abs(det) < 1e-12) return {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const double s = 1.0 / det;
  return {A * s, -(b * i - c * h) * s, (b * f - c * e) * s,
          B * s, (a * i - c * g) * s,  -(a * f - c * d) * s,
          C * s, -(a * h - b * g) * s, (a * e - b * d) * s};
}

// Column `axis` of the direction matrix: the physical direction of that index axis.
Vec3 axis_direction(const LabelVolume& v, int axis) {
  return {v.direction[axis], v.direction[3 + axis], v.direction[6 + axis]};
}

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// The LPS letter of the dominant component of a direction.
char lps_letter(const Vec3& d) {
  int k = 0;
  for (int c = 1; c < 3; ++c) {
    if (std::abs(d[c]) > std::abs(d[k])) k = c;
  }
  static constexpr char pos[] = {'L', 'P', 'S'}, neg[] = {'R', 'A', 'I'};
  return d[k] >= 0 ? pos[k] : neg[k];
}

Vec3 negate(const Vec3& d) { return {-d[0], -d[1], -d[2]}; }

void put_pixel(io::RgbImage& img, int x, int y, const Rgb& c) {
  if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
  std::uint8_t* p = &img.rgb[3 * (static_cast<std::size_t>(y) * img.width + x)];
  p[0] = c[0];
  p[1] = c[1];
  p[2] = c[2];
}

void draw_line(io::RgbImage& img, double x0, double y0, double x1, double y1, const Rgb& c) {
  const double dx = x1 - x0, dy = y1 - y0;
  const int steps = std::max(1, static_cast<int>(std::ceil(std::max(std::abs(dx), std::abs(dy)))));
  for (int s = 0; s <= steps; ++s) {
    const double t = static_cast<double>(s) / steps;
    put_pixel(img, static_cast<int>(std::floor(x0 + t * dx)), static_cast<int>(std::floor(y0 + t * dy)), c);
  }
}

}  // namespace

VolumeExtents volume_extents(const LabelVolume& v) {
  VolumeExtents out;
  std::map<Label, LabelExtent> per;
  std::map<Label, std::array<double, 3>> sums;
  LabelExtent& all = out.all;
  all.min = {v.dims[0], v.dims[1], v.dims[2]};
  std::array<double, 3> all_sum{0, 0, 0};
  // Runs of equal labels along i keep the map look-ups rare.
  for (std::int64_t k = 0; k < v.dims[2]; ++k) {
    for (std::int64_t j = 0; j < v.dims[1]; ++j) {
      const Label* row = &v.labels[v.index(0, j, k)];
      std::int64_t i = 0;
      while (i < v.dims[0]) {
        const Label l = row[i];
        std::int64_t e = i + 1;
        while (e < v.dims[0] && row[e] == l) ++e;
        if (l != 0) {
          const std::int64_t n = e - i;
          auto [it, fresh] = per.try_emplace(l);
          LabelExtent& x = it->second;
          if (fresh) x.min = {v.dims[0], v.dims[1], v.dims[2]};
          auto& s = sums[l];
          for (LabelExtent* t : {&x, &all}) {
            t->min = {std::min(t->min[0], i), std::min(t->min[1], j), std::min(t->min[2], k)};
            t->max = {std::max(t->max[0], e - 1), std::max(t->max[1], j), std::max(t->max[2], k)};
            t->voxels += n;
          }
          const double si = 0.5 * static_cast<double>(i + e - 1) * n;
          for (auto* sum : {&s, &all_sum}) {
            (*sum)[0] += si;
            (*sum)[1] += static_cast<double>(j) * n;
            (*sum)[2] += static_cast<double>(k) * n;
          }
        }
        i = e;
      }
    }
  }
  for (auto& [l, x] : per) {
    for (int c = 0; c < 3; ++c) x.centroid[c] = sums[l][c] / x.voxels;
    out.per_label.emplace_back(l, x);
  }
  if (all.voxels > 0) {
    for (int c = 0; c < 3; ++c) all.centroid[c] = all_sum[c] / all.voxels;
  } else {
    all.min = {0, 0, 0};
    all.max = {v.dims[0] - 1, v.dims[1] - 1, v.dims[2] - 1};
    for (int c = 0; c < 3; ++c) all.centroid[c] = 0.5 * (v.dims[c] - 1);
  }
  return out;
}

std::vector<Vec3> surface_points_in_index_space(const LabelVolume& v, const SurfaceMesh& surface) {
  const auto inv = inverse3(v.direction);
  std::vector<Vec3> out(surface.points.size());
  for (std::size_t n = 0; n < out.size(); ++n) {
    const Vec3 d{surface.points[n][0] - v.origin[0], surface.points[n][1] - v.origin[1],
                 surface.points[n][2] - v.origin[2]};
    for (int r = 0; r < 3; ++r) {
      out[n][r] = (inv[3 * r] * d[0] + inv[3 * r + 1] * d[1] + inv[3 * r + 2] * d[2]) / v.spacing[r];
    }
  }
  return out;
}

SlicePicture render_slice(const LabelVolume& v, const SurfaceMesh& surface, const std::vector<Vec3>& ip,
                          int axis, std::int64_t index, const std::array<std::int64_t, 3>& crop_min,
                          const std::array<std::int64_t, 3>& crop_max, double pixel_mm, const LabelTable& table) {
  SlicePicture pic;
  // Plane type from the physical direction of the slice normal; wanted screen directions (LPS).
  const Vec3 normal = axis_direction(v, axis);
  int dominant = 0;
  for (int c = 1; c < 3; ++c) {
    if (std::abs(normal[c]) > std::abs(normal[dominant])) dominant = c;
  }
  Vec3 want_right, want_up;
  if (dominant == 2) {
    pic.plane = "axial";
    want_right = {1, 0, 0};  // patient left on the screen's right (radiological)
    want_up = {0, -1, 0};    // anterior up
  } else if (dominant == 1) {
    pic.plane = "coronal";
    want_right = {1, 0, 0};
    want_up = {0, 0, 1};
  } else {
    pic.plane = "sagittal";
    want_right = {0, 1, 0};  // posterior on the right
    want_up = {0, 0, 1};
  }
  int h = (axis + 1) % 3, w = (axis + 2) % 3;  // the in-plane index axes
  if (std::abs(dot(axis_direction(v, w), want_right)) > std::abs(dot(axis_direction(v, h), want_right))) std::swap(h, w);
  const int vert = w;
  const bool flip_h = dot(axis_direction(v, h), want_right) < 0;  // index grows to the left
  const bool up_grows = dot(axis_direction(v, vert), want_up) >= 0;  // index grows upwards
  const Vec3 right_dir = flip_h ? negate(axis_direction(v, h)) : axis_direction(v, h);
  const Vec3 up_dir = up_grows ? axis_direction(v, vert) : negate(axis_direction(v, vert));
  pic.letters = {lps_letter(negate(right_dir)), lps_letter(right_dir), lps_letter(up_dir), lps_letter(negate(up_dir))};

  const std::int64_t h0 = crop_min[h], h1 = crop_max[h], v0 = crop_min[vert], v1 = crop_max[vert];
  const double ext_h = (h1 - h0 + 1) * v.spacing[h], ext_v = (v1 - v0 + 1) * v.spacing[vert];
  pic.pixel_mm = pixel_mm > 0 ? pixel_mm : std::max(ext_h, ext_v) / 256;
  io::RgbImage& img = pic.image;
  img.width = std::max(1, static_cast<int>(std::lround(ext_h / pic.pixel_mm)));
  img.height = std::max(1, static_cast<int>(std::lround(ext_v / pic.pixel_mm)));
  img.rgb.assign(3 * static_cast<std::size_t>(img.width) * img.height, 0);

  // Screen position (pixels) of a continuous index along h / vert.
  const double sh = v.spacing[h] / pic.pixel_mm, sv = v.spacing[vert] / pic.pixel_mm;
  auto x_of = [&](double ih) { return flip_h ? (h1 + 0.5 - ih) * sh : (ih - (h0 - 0.5)) * sh; };
  auto y_of = [&](double iv) { return up_grows ? (v1 + 0.5 - iv) * sv : (iv - (v0 - 0.5)) * sv; };

  std::vector<std::int64_t> col_index(img.width);
  for (int x = 0; x < img.width; ++x) {
    const double t = (x + 0.5) / sh;  // voxels from the screen's left edge
    const auto off = std::min<std::int64_t>(h1 - h0, static_cast<std::int64_t>(std::floor(t)));
    col_index[x] = flip_h ? h1 - off : h0 + off;
  }
  std::map<Label, Rgb> colors;
  for (int y = 0; y < img.height; ++y) {
    const auto off = std::min<std::int64_t>(v1 - v0, static_cast<std::int64_t>(std::floor((y + 0.5) / sv)));
    const std::int64_t iv = up_grows ? v1 - off : v0 + off;
    for (int x = 0; x < img.width; ++x) {
      std::array<std::int64_t, 3> idx{};
      idx[axis] = index;
      idx[h] = col_index[x];
      idx[vert] = iv;
      const Label l = v.at(idx[0], idx[1], idx[2]);
      Rgb c = kBackgroundColor;
      if (l != 0) {
        auto it = colors.find(l);
        if (it == colors.end()) it = colors.emplace(l, label_color(l, table)).first;
        c = it->second;
      }
      put_pixel(img, x, y, c);
    }
  }

  // Cut contours.
  const double s = static_cast<double>(index);
  for (const Triangle& t : surface.triangles) {
    const Vec3* p[3] = {&ip[t[0]], &ip[t[1]], &ip[t[2]]};
    const double d[3] = {(*p[0])[axis] - s, (*p[1])[axis] - s, (*p[2])[axis] - s};
    if ((d[0] > 0 && d[1] > 0 && d[2] > 0) || (d[0] < 0 && d[1] < 0 && d[2] < 0)) continue;
    double pts[3][2];
    int n = 0;
    for (int e = 0; e < 3 && n < 3; ++e) {
      const int a = e, b = (e + 1) % 3;
      if ((d[a] < 0) == (d[b] < 0) && d[a] != 0 && d[b] != 0) continue;
      if (d[a] == d[b]) continue;  // edge in the plane: its neighbours' edges draw it
      const double u = d[a] / (d[a] - d[b]);
      if (u < 0 || u > 1) continue;
      pts[n][0] = (*p[a])[h] + u * ((*p[b])[h] - (*p[a])[h]);
      pts[n][1] = (*p[a])[vert] + u * ((*p[b])[vert] - (*p[a])[vert]);
      ++n;
    }
    if (n < 2) continue;
    ++pic.contour_segments;
    draw_line(img, x_of(pts[0][0]), y_of(pts[0][1]), x_of(pts[1][0]), y_of(pts[1][1]), kContourColor);
  }
  return pic;
}

}  // namespace labelmesh::pipelines::report
