// Selecting (--labels-only) and merging (--merge from:to) labels of a volume, in one pass.
// Merges form one mapping applied first; the keep-list then names labels as they are after it.
#include "labelmesh/io/relabel.h"

#include <algorithm>
#include <charconv>
#include <limits>
#include <map>
#include <set>
#include <unordered_map>

namespace labelmesh::io {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

bool parse_label(const std::string& text, Label& out) {
  const std::string s = trim(text);
  long long v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || p != s.data() + s.size()) return false;
  if (v < 0 || v > std::numeric_limits<Label>::max()) return false;
  out = static_cast<Label>(v);
  return true;
}

}  // namespace

Status relabel(LabelVolume& volume, const RelabelOptions& options) {
  if (options.only.empty() && options.merges.empty()) return Status::Ok();
  std::set<Label> present(volume.labels.begin(), volume.labels.end());

  std::map<Label, Label> merge;
  std::set<Label> targets;
  for (const auto& [from, to] : options.merges) {
    const std::string spec = std::to_string(from) + ":" + std::to_string(to);
    if (from <= 0 || to <= 0)
      return InvalidArgument("merge " + spec + ": labels must be positive (0 is background)");
    if (from == to) continue;
    if (!present.count(from))
      return InvalidArgument("merge " + spec + ": label " + std::to_string(from) +
                             " does not occur in the volume");
    if (merge.count(from) && merge[from] != to)
      return InvalidArgument("merge " + spec + ": label " + std::to_string(from) +
                             " is already merged into " + std::to_string(merge[from]));
    merge[from] = to;
    targets.insert(to);
  }
  for (Label t : targets)
    if (merge.count(t))
      return InvalidArgument("merge: label " + std::to_string(t) +
                             " is both merged into and merged away (chains are not supported)");

  std::set<Label> after;
  for (Label l : present) {
    auto it = merge.find(l);
    after.insert(it == merge.end() ? l : it->second);
  }
  std::set<Label> keep;
  for (Label l : options.only) {
    if (l <= 0)
      return InvalidArgument("labels-only: label " + std::to_string(l) +
                             " is not a material label (must be > 0)");
    if (!after.count(l))
      return InvalidArgument("labels-only: label " + std::to_string(l) +
                             " does not occur in the volume" +
                             (merge.empty() ? "" : " (after merges)"));
    keep.insert(l);
  }

  std::unordered_map<Label, Label> map;
  for (Label l : present) {
    auto it = merge.find(l);
    Label m = it == merge.end() ? l : it->second;
    if (!keep.empty() && !keep.count(m)) m = 0;
    map[l] = m;
  }
  for (Label& l : volume.labels) l = map[l];
  return Status::Ok();
}

StatusOr<RelabelOptions> parse_relabel_options(const std::string& only_csv,
                                               const std::vector<std::string>& merge_specs) {
  RelabelOptions options;
  if (!trim(only_csv).empty()) {
    std::size_t start = 0;
    while (start <= only_csv.size()) {
      std::size_t comma = only_csv.find(',', start);
      if (comma == std::string::npos) comma = only_csv.size();
      const std::string item = only_csv.substr(start, comma - start);
      Label l = 0;
      if (!parse_label(item, l) || l == 0)
        return InvalidArgument("labels-only '" + only_csv + "': '" + trim(item) +
                               "' is not a label id in 1..2^31-1");
      if (std::find(options.only.begin(), options.only.end(), l) == options.only.end())
        options.only.push_back(l);
      start = comma + 1;
    }
  }
  for (const std::string& spec : merge_specs) {
    const auto colon = spec.find(':');
    Label from = 0, to = 0;
    if (colon == std::string::npos || !parse_label(spec.substr(0, colon), from) ||
        !parse_label(spec.substr(colon + 1), to) || from == 0 || to == 0)
      return InvalidArgument("merge '" + spec + "': expected FROM:TO with label ids in 1..2^31-1");
    options.merges.emplace_back(from, to);
  }
  return options;
}

}  // namespace labelmesh::io
