// Views of the surface coloured by label, for report.html.
//
// Written by hand: a z-buffer rasteriser with flat Lambert shading. No in-process renderer is
// available without a display (VTK's offscreen OpenGL needs a GL context, and starting
// python + VTK + xvfb costs more than the whole report's time budget), and the report must cost
// <= 10% of the pipeline's time. Orthographic projection of the bounding sphere onto a square
// image rendered at 2x and box-filtered down (anti-aliasing). Each triangle takes the colour of
// labels[t][0], the side that is never background (label pair convention, core/types.h); its
// shading is two-sided (|n.l|) because interfaces between materials have no outside.
#include <algorithm>
#include <cmath>
#include <limits>

#include "report_parts.h"

namespace labelmesh::pipelines::report {
namespace {

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 normalized(const Vec3& a) {
  const double n = std::sqrt(dot(a, a));
  return n > 0 ? Vec3{a[0] / n, a[1] / n, a[2] / n} : Vec3{0, 0, 0};
}

}  // namespace

std::vector<ViewDirection> standard_views() {
  // LPS: +x left, +y posterior, +z superior.
  return {
      {"anterior", {0, 1, 0}, {0, 0, 1}},
      {"left", {-1, 0, 0}, {0, 0, 1}},
      {"superior", {0, 0, -1}, {0, -1, 0}},
      {"oblique (anterior-left-superior)", normalized({-1, 1, -0.8}), {0, 0, 1}},
  };
}

io::RgbImage render_surface_view(const SurfaceMesh& surface, const ViewDirection& view, int pixels,
                                 const LabelTable& table) {
  const int ss = 2;
  const int n = std::max(1, pixels) * ss;
  std::vector<float> depth(static_cast<std::size_t>(n) * n, std::numeric_limits<float>::infinity());
  std::vector<Rgb> color(static_cast<std::size_t>(n) * n, kViewBackgroundColor);

  const Vec3 f = normalized(view.forward);
  const Vec3 r = normalized(cross(f, view.up));
  const Vec3 u = cross(r, f);
  // Light from over the viewer's left shoulder.
  const Vec3 light = normalized({-f[0] + 0.4 * u[0] - 0.3 * r[0], -f[1] + 0.4 * u[1] - 0.3 * r[1],
                                 -f[2] + 0.4 * u[2] - 0.3 * r[2]});
  if (!surface.points.empty()) {
    Vec3 lo = surface.points[0], hi = surface.points[0];
    for (const Vec3& p : surface.points) {
      for (int c = 0; c < 3; ++c) {
        lo[c] = std::min(lo[c], p[c]);
        hi[c] = std::max(hi[c], p[c]);
      }
    }
    const Vec3 centre{0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
    const double radius = std::max(1e-9, 0.5 * std::sqrt(dot(sub(hi, lo), sub(hi, lo))));
    const double scale = 0.5 * n / (radius * 1.04);
    std::vector<std::array<double, 3>> screen(surface.points.size());
    for (std::size_t i = 0; i < screen.size(); ++i) {
      const Vec3 d = sub(surface.points[i], centre);
      screen[i] = {0.5 * n + dot(d, r) * scale, 0.5 * n - dot(d, u) * scale, dot(d, f)};
    }
    std::map<Label, Rgb> base;
    for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
      const Triangle& tri = surface.triangles[t];
      const auto& a = screen[tri[0]];
      const auto& b = screen[tri[1]];
      const auto& c = screen[tri[2]];
      const double area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
      if (area == 0) continue;
      const Vec3 nrm = normalized(cross(sub(surface.points[tri[1]], surface.points[tri[0]]),
                                        sub(surface.points[tri[2]], surface.points[tri[0]])));
      const double shade = 0.25 + 0.75 * std::abs(dot(nrm, light));
      const Label l = surface.labels.empty() ? 1 : surface.labels[t][0];
      auto it = base.find(l);
      if (it == base.end()) it = base.emplace(l, label_color(l, table)).first;
      const Rgb col{static_cast<std::uint8_t>(std::min(255.0, it->second[0] * shade)),
                    static_cast<std::uint8_t>(std::min(255.0, it->second[1] * shade)),
                    static_cast<std::uint8_t>(std::min(255.0, it->second[2] * shade))};
      const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a[0], b[0], c[0]}))));
      const int x1 = std::min(n - 1, static_cast<int>(std::ceil(std::max({a[0], b[0], c[0]}))));
      const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a[1], b[1], c[1]}))));
      const int y1 = std::min(n - 1, static_cast<int>(std::ceil(std::max({a[1], b[1], c[1]}))));
      const double inv = 1.0 / area;
      for (int y = y0; y <= y1; ++y) {
        const double py = y + 0.5;
        for (int x = x0; x <= x1; ++x) {
          const double px = x + 0.5;
          // Barycentric weights from edge functions; inside when all have the area's sign.
          const double w0 = ((b[0] - px) * (c[1] - py) - (b[1] - py) * (c[0] - px)) * inv;
          const double w1 = ((c[0] - px) * (a[1] - py) - (c[1] - py) * (a[0] - px)) * inv;
          const double w2 = 1.0 - w0 - w1;
          if (w0 < 0 || w1 < 0 || w2 < 0) continue;
          const float z = static_cast<float>(w0 * a[2] + w1 * b[2] + w2 * c[2]);
          const std::size_t k = static_cast<std::size_t>(y) * n + x;
          if (z < depth[k]) {
            depth[k] = z;
            color[k] = col;
          }
        }
      }
    }
  }
  io::RgbImage img;
  img.width = img.height = n / ss;
  img.rgb.resize(3 * static_cast<std::size_t>(img.width) * img.height);
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      for (int ch = 0; ch < 3; ++ch) {
        int sum = 0;
        for (int dy = 0; dy < ss; ++dy) {
          for (int dx = 0; dx < ss; ++dx) sum += color[static_cast<std::size_t>(y * ss + dy) * n + x * ss + dx][ch];
        }
        img.rgb[3 * (static_cast<std::size_t>(y) * img.width + x) + ch] = static_cast<std::uint8_t>(sum / (ss * ss));
      }
    }
  }
  return img;
}

}  // namespace labelmesh::pipelines::report
