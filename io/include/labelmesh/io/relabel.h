// Selecting and merging labels of a label volume before meshing.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::io {

struct RelabelOptions {
  // Labels to keep (--labels-only 3,5,7); every other label becomes background 0. Empty (the
  // default) keeps all labels. Applied after `merges`, so it names labels as they are after
  // merging.
  std::vector<Label> only;
  // (from, to) pairs (--merge 4:5): voxels of label `from` become label `to` (> 0). All merges are
  // applied at once as one mapping; a label may be the source of one merge only, and a merge
  // target may not itself be merged (no chains). Default empty.
  std::vector<std::pair<Label, Label>> merges;
};

// Applies `options` to `volume` in place. Errors (kInvalidArgument, volume left unchanged): a label
// of `only` or a merge source that does not occur in the volume, label 0 or a negative id,
// conflicting merges.
Status relabel(LabelVolume& volume, const RelabelOptions& options);

// Parses the command-line forms: `only_csv` is "3,5,7" (spaces allowed; empty means none) and each
// merge spec is "from:to". Errors (kInvalidArgument) quote the offending text.
StatusOr<RelabelOptions> parse_relabel_options(const std::string& only_csv,
                                               const std::vector<std::string>& merge_specs);

}  // namespace labelmesh::io
