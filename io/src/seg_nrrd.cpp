// 3D Slicer segmentation files (.seg.nrrd): segment metadata and layers.
//
// Slicer stores a segmentation as a NRRD label map plus key/value pairs per segment:
// Segment<N>_ID, _Name, _Color ("r g b" in 0..1), _LabelValue and _Layer (Slicer >= 4.11). When
// segments overlap, Slicer puts them in separate layers and writes a 4D NRRD with kinds
// "list domain domain domain"; ITK presents the list axis as a vector pixel, one component per
// layer. Slicer < 4.11 wrote one layer per segment, each a 0/1 mask, without _LabelValue/_Layer;
// we default the value to 1 and the layer of Segment<N> to N in that case.
//
// Combining layers into one label per voxel:
//  - Output label of a segment: its LabelValue when the LabelValues of all segments are distinct;
//    otherwise (e.g. every layer uses value 1) segment N becomes label N + 1.
//  - A voxel non-zero in one layer gets that layer's segment. A non-zero value matching no segment
//    keeps its value when LabelValues are distinct, and is an error otherwise.
//  - A voxel non-zero in several layers is an overlap: an error naming the overlapping segments,
//    unless flattening was asked for; then the segment of the highest-numbered layer wins
//    ("later layer wins").
#include "seg_nrrd.h"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <limits>
#include <regex>
#include <sstream>

namespace labelmesh::io::detail {
namespace {

bool parse_int(const std::string& text, long long& out) {
  std::string s = text;
  s.erase(0, s.find_first_not_of(" \t\r\n"));
  s.erase(s.find_last_not_of(" \t\r\n") + 1);
  if (s.empty()) return false;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size();
}

std::string describe(const SegmentInfo& s) {
  std::ostringstream os;
  os << "segment '" << (s.name.empty() ? s.id : s.name) << "' (layer " << s.layer << ", value "
     << s.value << ")";
  return os.str();
}

}  // namespace

bool has_segment_metadata(const std::map<std::string, std::string>& dict) {
  static const std::regex kSegmentKey(R"(Segment\d+_\w+)");
  return std::any_of(dict.begin(), dict.end(),
                     [](const auto& kv) { return std::regex_match(kv.first, kSegmentKey); });
}

StatusOr<std::vector<SegmentInfo>> parse_segments(const std::map<std::string, std::string>& dict,
                                                  int layer_count, const std::string& path) {
  static const std::regex kSegmentKey(R"(Segment(\d+)_(\w+))");
  std::map<int, std::map<std::string, std::string>> fields;
  for (const auto& [key, value] : dict) {
    std::smatch m;
    if (std::regex_match(key, m, kSegmentKey)) fields[std::stoi(m[1].str())][m[2].str()] = value;
  }
  std::vector<SegmentInfo> segments;
  for (const auto& entry : fields) {
    const int n = entry.first;
    const auto& f = entry.second;  // not a structured binding: clang 14 cannot capture those
    SegmentInfo s;
    s.index = n;
    auto get = [&f](const char* k) -> const std::string* {
      auto it = f.find(k);
      return it == f.end() ? nullptr : &it->second;
    };
    const std::string prefix = path + ": Segment" + std::to_string(n) + "_";
    if (auto* v = get("ID")) s.id = *v;
    if (auto* v = get("Name")) s.name = *v;
    if (s.name.empty()) s.name = s.id;
    if (auto* v = get("Color")) {
      std::istringstream is(*v);
      std::array<double, 3> c{};
      if (!(is >> c[0] >> c[1] >> c[2]))
        return InvalidInput(prefix + "Color '" + *v + "' is not three numbers");
      for (double x : c)
        if (!(x >= 0.0 && x <= 1.0))
          return InvalidInput(prefix + "Color '" + *v + "' is outside 0..1");
      s.color = c;
    }
    if (auto* v = get("LabelValue")) {
      long long x = 0;
      if (!parse_int(*v, x) || x < 1 || x > std::numeric_limits<Label>::max())
        return InvalidInput(prefix + "LabelValue '" + *v + "' is not an integer in 1..2^31-1");
      s.value = static_cast<Label>(x);
    }
    if (auto* v = get("Layer")) {
      long long x = 0;
      if (!parse_int(*v, x) || x < 0 || x >= layer_count)
        return InvalidInput(prefix + "Layer '" + *v + "' is not a layer of this " +
                            std::to_string(layer_count) + "-layer image");
      s.layer = static_cast<int>(x);
    } else if (layer_count > 1) {
      if (n >= layer_count)
        return InvalidInput(prefix + "Layer missing and segment index exceeds the " +
                            std::to_string(layer_count) + " layers");
      s.layer = n;
    }
    segments.push_back(std::move(s));
  }
  return segments;
}

LabelTable segment_table(const std::vector<SegmentInfo>& segments) {
  LabelTable table;
  for (const auto& s : segments) {
    if (s.layer != 0) continue;
    table[s.value] = LabelInfo{s.name, s.color};
  }
  return table;
}

StatusOr<LabelTable> combine_layers(const std::string& path, const std::vector<Label>& layered,
                                    std::size_t voxel_count, int layer_count,
                                    const std::vector<SegmentInfo>& segments, bool flatten,
                                    std::vector<Label>& labels) {
  // (layer, value) -> position in `segments`.
  auto key = [](int layer, Label value) {
    return (static_cast<std::int64_t>(layer) << 32) | static_cast<std::uint32_t>(value);
  };
  std::map<std::int64_t, std::size_t> by_layer_value;
  std::vector<Label> values;
  for (std::size_t p = 0; p < segments.size(); ++p) {
    const auto& s = segments[p];
    if (!by_layer_value.emplace(key(s.layer, s.value), p).second)
      return InvalidInput(path + ": two segments share layer " + std::to_string(s.layer) +
                          " and value " + std::to_string(s.value));
    values.push_back(s.value);
  }
  std::sort(values.begin(), values.end());
  const bool distinct = std::adjacent_find(values.begin(), values.end()) == values.end();
  auto output_label = [&](const SegmentInfo& s) { return distinct ? s.value : s.index + 1; };

  LabelTable table;
  for (const auto& s : segments) table[output_label(s)] = LabelInfo{s.name, s.color};

  // Per-(layer, value) output label, resolved once.
  std::map<std::int64_t, Label> resolved;
  for (const auto& [k, p] : by_layer_value) resolved[k] = output_label(segments[p]);

  labels.assign(voxel_count, 0);
  std::map<std::pair<std::int64_t, std::int64_t>, std::size_t> overlaps;  // pair -> voxel count
  std::size_t overlap_voxels = 0;
  for (std::size_t v = 0; v < voxel_count; ++v) {
    std::int64_t first_key = -1;
    bool overlapped = false;
    for (int l = 0; l < layer_count; ++l) {
      const Label value = layered[v * static_cast<std::size_t>(layer_count) + l];
      if (value == 0) continue;
      const std::int64_t k = key(l, value);
      Label out;
      auto it = resolved.find(k);
      if (it != resolved.end()) {
        out = it->second;
      } else if (distinct) {
        out = value;
      } else {
        return InvalidInput(path + ": value " + std::to_string(value) + " in layer " +
                            std::to_string(l) + " belongs to no segment");
      }
      if (first_key >= 0) {
        ++overlaps[{first_key, k}];
        overlapped = true;
      } else {
        first_key = k;
      }
      labels[v] = out;  // the highest layer wins
    }
    if (overlapped) ++overlap_voxels;
  }
  if (overlap_voxels > 0 && !flatten) {
    auto describe_key = [&](std::int64_t k) {
      auto it = by_layer_value.find(k);
      if (it != by_layer_value.end()) return describe(segments[it->second]);
      return "unnamed value " + std::to_string(static_cast<std::uint32_t>(k & 0xffffffff)) +
             " of layer " + std::to_string(k >> 32);
    };
    std::ostringstream os;
    os << path << ": " << layer_count << "-layer segmentation with overlapping segments ("
       << overlap_voxels << " voxels in more than one layer): ";
    int shown = 0;
    for (const auto& [pair, count] : overlaps) {
      if (shown == 5) {
        os << "; and " << overlaps.size() - 5 << " more pairs";
        break;
      }
      os << (shown ? "; " : "") << describe_key(pair.first) << " and " << describe_key(pair.second)
         << " share " << count << " voxels";
      ++shown;
    }
    os << "; flatten the layers (later layer wins) to accept it";
    return InvalidInput(os.str());
  }
  return table;
}

}  // namespace labelmesh::io::detail
