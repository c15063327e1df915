// Internal: 3D Slicer segmentation (.seg.nrrd) metadata and layer combination.
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::io::detail {

// One "Segment<N>_*" group of a .seg.nrrd header.
struct SegmentInfo {
  int index = 0;                            // N
  std::string id;                           // Segment<N>_ID
  std::string name;                         // Segment<N>_Name
  std::array<double, 3> color{-1, -1, -1};  // Segment<N>_Color, RGB in [0, 1]; negative if absent
  Label value = 1;                          // Segment<N>_LabelValue (Slicer < 4.11: absent, 1)
  int layer = 0;                            // Segment<N>_Layer (absent: 0, or N if multi-layer)
};

// True when the key/value dictionary holds Slicer segment metadata (a "Segment0_..." key).
bool has_segment_metadata(const std::map<std::string, std::string>& dict);

// Parses the Segment<N>_* keys. `layer_count` is the number of layers of the image (1 for a scalar
// image). Errors name `path`.
StatusOr<std::vector<SegmentInfo>> parse_segments(const std::map<std::string, std::string>& dict,
                                                  int layer_count, const std::string& path);

// Single layer: voxel values are the labels; returns the table label value -> name/colour.
LabelTable segment_table(const std::vector<SegmentInfo>& segments);

// Several layers: `layered[v * layer_count + l]` is the value of voxel v in layer l. Writes one
// label per voxel to `labels` and returns the label table. See seg_nrrd.cpp for the rules.
StatusOr<LabelTable> combine_layers(const std::string& path, const std::vector<Label>& layered,
                                    std::size_t voxel_count, int layer_count,
                                    const std::vector<SegmentInfo>& segments, bool flatten,
                                    std::vector<Label>& labels);

}  // namespace labelmesh::io::detail
