// libFuzzer harness: core::resolve_contacts, then core::extract_surface, on small label volumes
// made from the bytes (dims 1-8 along each axis from the first three bytes, 1-6 labels from the
// fourth, whose top bit turns the lone-voxel rule off, one voxel per further byte, background
// where the bytes run out). Aborts when a property fails: the count it reports is the true one
// and never grew, every change was to a face neighbour's label and replays to the result, no
// label vanished, with the lone-voxel rule no changed voxel was a face-connected component of its
// own, every region of the extracted surface is closed, and with no contact left no vertex is
// frozen.
#include <cstdint>
#include <cstdlib>
#include <map>
#include <string>

#include "labelmesh/core/contact_resolution.h"
#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/mesh_measures.h"
#include "contact_replay.h"

using namespace labelmesh;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 4) return 0;
  LabelVolume v;
  v.dims = {1 + data[0] % 8, 1 + data[1] % 8, 1 + data[2] % 8};
  const int labels = 1 + data[3] % 6;
  v.labels.resize(v.voxel_count());
  for (std::size_t i = 0; i < v.labels.size(); ++i) v.labels[i] = 4 + i < size ? data[4 + i] % labels : 0;
  const LabelVolume input = v;
  core::ContactResolutionOptions options;
  options.threads = 1;
  options.keep_lone_voxels = (data[3] & 0x80) == 0;
  auto r = core::resolve_contacts(v, options);
  if (!r.ok()) std::abort();
  if (options.keep_lone_voxels) {
    // Replayed one change at a time: the voxel had a face neighbour of its label just before.
    LabelVolume w = input;
    for (const core::VoxelChange& c : r->changes) {
      const auto [i, j, k] = c.index;
      const std::int64_t d[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
      bool joined = false;
      for (const auto& o : d) {
        const std::int64_t x = i + o[0], y = j + o[1], z = k + o[2];
        // Outside the image is background, as in the padding of extraction.
        const bool in = x >= 0 && y >= 0 && z >= 0 && x < v.dims[0] && y < v.dims[1] && z < v.dims[2];
        const Label l = in ? w.labels[static_cast<std::size_t>((z * v.dims[1] + y) * v.dims[0] + x)] : 0;
        joined = joined || l == c.from;
      }
      if (!joined) std::abort();
      w.labels[static_cast<std::size_t>((k * v.dims[1] + j) * v.dims[0] + i)] = c.to;
    }
  }
  if (r->contacts_before != core::count_contacts(input, 1) || r->contacts_after != core::count_contacts(v, 1) ||
      r->contacts_after > r->contacts_before) {
    std::abort();
  }
  std::string bad_change;
  if (testing::replay_contact_changes(input, r->changes, &bad_change).labels != v.labels || !bad_change.empty()) {
    std::abort();
  }
  std::map<Label, std::int64_t> before, after;
  for (Label l : input.labels) ++before[l];
  for (Label l : v.labels) ++after[l];
  for (const auto& [l, n] : before)
    if (after[l] == 0) std::abort();
  auto m = core::extract_surface(v, core::ExtractOptions{1});
  if (!m.ok()) return 0;  // a volume of background only
  for (const auto& [l, open] : core::open_edges_per_label(*m))
    if (open != 0) std::abort();
  if (r->contacts_after == 0) {
    for (NodeClass c : m->node_classes)
      if (c == NodeClass::kFrozen) std::abort();
  }
  return 0;
}
