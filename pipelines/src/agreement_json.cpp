// The "agreement" section of report.json (shape documented in README.md, "report.json").
#include "agreement_json.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace labelmesh::pipelines {

namespace {

using json = nlohmann::ordered_json;

json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json distance_json(const meshing::DistanceStats& d, double scale) {
  return json{{"mean", number(d.mean / scale)}, {"hd95", number(d.hd95 / scale)}, {"max", number(d.max / scale)}};
}

std::string name_of(const LabelTable& table, Label l) {
  auto it = table.find(l);
  if (it != table.end() && !it->second.name.empty()) return it->second.name;
  return "label_" + std::to_string(l);
}

}  // namespace

json agreement_json(const meshing::AgreementReport& r, const LabelVolume& volume, const LabelTable& table) {
  const double min_spacing = std::min({volume.spacing[0], volume.spacing[1], volume.spacing[2]});
  json per = json::array();
  double min_dice = std::numeric_limits<double>::infinity(), max_hd95 = -1, worst_vol = 0;
  Label min_dice_label = 0, max_hd95_label = 0;
  std::int64_t lost_total = 0;
  for (const auto& a : r.per_label) {
    json lost = json::array();
    for (const auto& c : a.lost_components) {
      lost.push_back({{"voxels", c.voxels},
                      {"centroid_mm", c.centroid_mm},
                      {"index_min", c.index_min},
                      {"index_max", c.index_max}});
    }
    lost_total += static_cast<std::int64_t>(a.lost_components.size());
    per.push_back({{"label", a.label},
                   {"name", name_of(table, a.label)},
                   {"input_voxels", a.input_voxels},
                   {"mesh_voxels", a.mesh_voxels},
                   {"overlap_voxels", a.overlap_voxels},
                   {"dice", a.dice},
                   {"input_volume_mm3", a.input_volume_mm3},
                   {"mesh_volume_mm3", a.mesh_volume_mm3},
                   {"volume_difference_percent", a.volume_difference_percent},
                   {"distance_mm", distance_json(a.distance, 1.0)},
                   {"distance_voxels", distance_json(a.distance, min_spacing)},
                   {"mesh_to_voxels_mm", distance_json(a.mesh_to_voxels, 1.0)},
                   {"voxels_to_mesh_mm", distance_json(a.voxels_to_mesh, 1.0)},
                   {"mesh_samples", a.mesh_samples},
                   {"boundary_faces", a.boundary_faces},
                   {"input_components", a.input_components},
                   {"mesh_components", a.mesh_components},
                   {"lost_components", lost}});
    if (a.input_voxels == 0) continue;  // extra labels are listed, not ranked
    if (a.dice < min_dice) {
      min_dice = a.dice;
      min_dice_label = a.label;
    }
    // Labels absent from the mesh have no distance; they are in labels_missing.
    if (std::isfinite(a.distance.hd95) && a.distance.hd95 > max_hd95) {
      max_hd95 = a.distance.hd95;
      max_hd95_label = a.label;
    }
    if (std::abs(a.volume_difference_percent) > std::abs(worst_vol)) worst_vol = a.volume_difference_percent;
  }
  json summary{{"min_dice", std::isfinite(min_dice) ? json(min_dice) : json(nullptr)},
               {"min_dice_label", min_dice_label},
               {"max_hd95_mm", max_hd95 >= 0 ? json(max_hd95) : json(nullptr)},
               {"max_hd95_label", max_hd95_label},
               {"worst_volume_difference_percent", worst_vol},
               {"lost_components", lost_total},
               {"labels_missing", r.labels_missing},
               {"labels_extra", r.labels_extra}};
  return json{{"source", r.source},
              {"voxelisation", r.voxelisation},
              {"distance_sampling", r.distance_sampling},
              {"distance_voxels_unit", "distance_voxels = distance_mm / smallest spacing (" + std::to_string(min_spacing) + " mm)"},
              {"connectivity", r.connectivity},
              {"per_label", per},
              {"summary", summary},
              {"overlapping_voxels", r.overlapping_voxels},
              {"degenerate_tets", r.degenerate_tets},
              {"odd_crossing_lines", r.odd_crossing_lines},
              {"seconds", r.seconds},
              {"seconds_per_part", {{"voxelise", r.voxelise_seconds},
                                    {"distances", r.distance_seconds},
                                    {"components", r.components_seconds}}}};
}

}  // namespace labelmesh::pipelines
