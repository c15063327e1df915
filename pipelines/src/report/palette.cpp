// Label names and colours for report.html: the label table's when given, else a fixed
// qualitative palette (24 colours, distinct on a dark and a light background).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "report_parts.h"

namespace labelmesh::pipelines::report {
namespace {

constexpr Rgb kPalette[] = {
    {230, 25, 75},   {60, 180, 75},   {255, 225, 25},  {0, 130, 200},   {245, 130, 48},
    {145, 30, 180},  {70, 240, 240},  {240, 50, 230},  {210, 245, 60},  {250, 190, 212},
    {0, 128, 128},   {220, 190, 255}, {170, 110, 40},  {255, 250, 200}, {128, 0, 0},
    {170, 255, 195}, {128, 128, 0},   {255, 215, 180}, {0, 0, 128},     {128, 128, 128},
    {177, 89, 40},   {106, 61, 154},  {31, 120, 180},  {178, 223, 138},
};
constexpr int kPaletteSize = sizeof(kPalette) / sizeof(kPalette[0]);

}  // namespace

Rgb label_color(Label label, const LabelTable& table) {
  if (label == 0) return {90, 90, 96};
  auto it = table.find(label);
  if (it != table.end() && it->second.color[0] >= 0) {
    Rgb c;
    for (int k = 0; k < 3; ++k) {
      c[k] = static_cast<std::uint8_t>(std::lround(std::clamp(it->second.color[k], 0.0, 1.0) * 255));
    }
    if (c == kContourColor) c = {254, 254, 254};  // keep the contours distinguishable
    return c;
  }
  const long i = (static_cast<long>(label) - 1) % kPaletteSize;
  return kPalette[i < 0 ? i + kPaletteSize : i];
}

std::string label_name(Label label, const LabelTable& table) {
  auto it = table.find(label);
  if (it != table.end() && !it->second.name.empty()) return it->second.name;
  return "label " + std::to_string(label);
}

std::string css_color(const Rgb& c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c[0], c[1], c[2]);
  return buf;
}

}  // namespace labelmesh::pipelines::report
