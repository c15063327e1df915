// Inline SVG charts for report.html: a binned histogram and a scatter plot with a log x axis.
// Plain SVG text (no script, no external font), sized by viewBox so the page scales it.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "report_parts.h"

namespace labelmesh::pipelines::report {
namespace {

std::string num(double v, int decimals = 1) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string short_count(double c) {
  char buf[32];
  if (c >= 1e6) std::snprintf(buf, sizeof buf, "%.1fM", c / 1e6);
  else if (c >= 1e3) std::snprintf(buf, sizeof buf, "%.0fk", c / 1e3);
  else std::snprintf(buf, sizeof buf, "%.0f", c);
  return buf;
}

std::string edge_label(double e) {
  return std::abs(e - std::round(e)) < 1e-9 ? num(e, 0) : num(e, 1);
}

}  // namespace

std::string svg_histogram(const std::vector<double>& edges, const std::vector<double>& counts,
                          const std::string& x_label, std::optional<double> mark_deg) {
  const double W = 560, H = 230, left = 48, right = 12, top = 14, bottom = 46;
  const double pw = W - left - right, ph = H - top - bottom;
  const std::size_t bins = counts.size();
  double max_log = 1;
  double total = 0;
  for (double c : counts) {
    max_log = std::max(max_log, std::log10(1 + c));
    total += c;
  }
  max_log = std::ceil(max_log);
  std::string s = "<svg class=\"chart\" viewBox=\"0 0 " + num(W, 0) + " " + num(H, 0) +
                  "\" xmlns=\"http://www.w3.org/2000/svg\" role=\"img\">";
  // Horizontal grid at powers of ten.
  for (int p = 0; p <= static_cast<int>(max_log); ++p) {
    const double y = top + ph * (1 - std::log10(1 + std::pow(10.0, p) - (p == 0 ? 1 : 0)) / max_log);
    const double yy = p == 0 ? top + ph : y;
    s += "<line x1=\"" + num(left) + "\" x2=\"" + num(W - right) + "\" y1=\"" + num(yy) + "\" y2=\"" + num(yy) +
         "\" class=\"grid\"/>";
    s += "<text x=\"" + num(left - 6) + "\" y=\"" + num(yy + 4) + "\" class=\"tick\" text-anchor=\"end\">" +
         (p == 0 ? std::string("0") : short_count(std::pow(10.0, p))) + "</text>";
  }
  const double bw = bins ? pw / bins : pw;
  for (std::size_t b = 0; b < bins; ++b) {
    const double c = counts[b];
    const double hgt = ph * std::log10(1 + c) / max_log;
    const bool low = mark_deg && b + 1 < edges.size() && edges[b + 1] <= *mark_deg + 1e-9;
    const std::string lo = b < edges.size() ? edge_label(edges[b]) : "?";
    const std::string hi = b + 1 < edges.size() ? edge_label(edges[b + 1]) : "?";
    s += "<rect x=\"" + num(left + b * bw + 1) + "\" y=\"" + num(top + ph - hgt) + "\" width=\"" +
         num(std::max(1.0, bw - 2)) + "\" height=\"" + num(hgt) + "\" class=\"" + (low ? "bar low" : "bar") +
         "\"><title>" + lo + "&#8211;" + hi + "&#176;: " + num(c, 0) +
         (total > 0 ? " (" + num(100 * c / total, 2) + "%)" : std::string()) + "</title></rect>";
  }
  // Edge labels, thinned to about 12.
  const std::size_t every = std::max<std::size_t>(1, (edges.size() + 11) / 12);
  for (std::size_t e = 0; e < edges.size(); e += every) {
    s += "<text x=\"" + num(left + e * bw) + "\" y=\"" + num(top + ph + 15) + "\" class=\"tick\" text-anchor=\"middle\">" +
         edge_label(edges[e]) + "</text>";
  }
  s += "<line x1=\"" + num(left) + "\" x2=\"" + num(W - right) + "\" y1=\"" + num(top + ph) + "\" y2=\"" + num(top + ph) +
       "\" class=\"axis\"/>";
  s += "<text x=\"" + num(left + pw / 2) + "\" y=\"" + num(H - 8) + "\" class=\"label\" text-anchor=\"middle\">" +
       html_escape(x_label) + "</text>";
  s += "<text x=\"12\" y=\"" + num(top + ph / 2) + "\" class=\"label\" text-anchor=\"middle\" transform=\"rotate(-90 12 " +
       num(top + ph / 2) + ")\">count (log)</text>";
  s += "</svg>";
  return s;
}

std::string svg_scatter_logx(const std::vector<ScatterPoint>& points, const std::string& x_label,
                             const std::string& y_label, double band_pass, double band_warn) {
  const double W = 560, H = 260, left = 56, right = 14, top = 14, bottom = 46;
  const double pw = W - left - right, ph = H - top - bottom;
  double xmin = 1, xmax = 10, ymax = band_warn * 1.5;
  bool first = true;
  for (const auto& p : points) {
    if (!(p.x > 0)) continue;
    xmin = first ? p.x : std::min(xmin, p.x);
    xmax = first ? p.x : std::max(xmax, p.x);
    first = false;
    ymax = std::max(ymax, std::abs(p.y) * 1.1);
  }
  double lx0 = std::floor(std::log10(xmin)), lx1 = std::ceil(std::log10(xmax));
  if (lx1 <= lx0) lx1 = lx0 + 1;
  auto X = [&](double x) { return left + pw * (std::log10(x) - lx0) / (lx1 - lx0); };
  auto Y = [&](double y) { return top + ph * (0.5 - 0.5 * y / ymax); };
  std::string s = "<svg class=\"chart\" viewBox=\"0 0 " + num(W, 0) + " " + num(H, 0) +
                  "\" xmlns=\"http://www.w3.org/2000/svg\" role=\"img\">";
  s += "<rect x=\"" + num(left) + "\" width=\"" + num(pw) + "\" y=\"" + num(Y(band_warn)) + "\" height=\"" +
       num(Y(-band_warn) - Y(band_warn)) + "\" class=\"band-warn\"/>";
  s += "<rect x=\"" + num(left) + "\" width=\"" + num(pw) + "\" y=\"" + num(Y(band_pass)) + "\" height=\"" +
       num(Y(-band_pass) - Y(band_pass)) + "\" class=\"band-pass\"/>";
  for (int p = static_cast<int>(lx0); p <= static_cast<int>(lx1); ++p) {
    const double x = X(std::pow(10.0, p));
    s += "<line x1=\"" + num(x) + "\" x2=\"" + num(x) + "\" y1=\"" + num(top) + "\" y2=\"" + num(top + ph) +
         "\" class=\"grid\"/>";
    s += "<text x=\"" + num(x) + "\" y=\"" + num(top + ph + 15) + "\" class=\"tick\" text-anchor=\"middle\">10" +
         "<tspan dy=\"-5\" font-size=\"8\">" + std::to_string(p) + "</tspan></text>";
  }
  for (double y : {-ymax, -band_warn, 0.0, band_warn, ymax}) {
    s += "<text x=\"" + num(left - 6) + "\" y=\"" + num(Y(y) + 4) + "\" class=\"tick\" text-anchor=\"end\">" +
         num(y, std::abs(y) < 10 ? 1 : 0) + "</text>";
  }
  s += "<line x1=\"" + num(left) + "\" x2=\"" + num(W - right) + "\" y1=\"" + num(Y(0)) + "\" y2=\"" + num(Y(0)) +
       "\" class=\"axis\"/>";
  for (const auto& p : points) {
    if (!(p.x > 0)) continue;
    s += "<circle cx=\"" + num(X(p.x)) + "\" cy=\"" + num(Y(p.y)) + "\" r=\"5\" fill=\"" + css_color(p.color) +
         "\" class=\"dot\"><title>" + html_escape(p.tooltip) + "</title></circle>";
  }
  s += "<text x=\"" + num(left + pw / 2) + "\" y=\"" + num(H - 8) + "\" class=\"label\" text-anchor=\"middle\">" +
       html_escape(x_label) + "</text>";
  s += "<text x=\"14\" y=\"" + num(top + ph / 2) + "\" class=\"label\" text-anchor=\"middle\" transform=\"rotate(-90 14 " +
       num(top + ph / 2) + ")\">" + html_escape(y_label) + "</text>";
  s += "</svg>";
  return s;
}

}  // namespace labelmesh::pipelines::report
