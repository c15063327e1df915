// libFuzzer harness: core::resolve_contacts, then core::extract_surface, on small label volumes
// made from the bytes (dims 1-8 along each axis from the first three bytes, 1-6 labels from the
// fourth, one voxel per further byte, background where the bytes run out). Aborts when a
// property fails: the count it reports is the true one and never grew, every change was to a
// face neighbour's label and replays to the result, no label vanished, every region of the
// extracted surface is closed, and with no contact left no vertex is frozen.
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
  auto r = core::resolve_contacts(v, core::ContactResolutionOptions{1, 0});
  if (!r.ok()) std::abort();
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
