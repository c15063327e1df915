// Resolution of diagonal-only contacts in a label volume, before extraction.
//
// Where two voxels of one label touch only along an edge or at a corner (no face path between
// them inside the 2x2 square or 2x2x2 block around the contact), or regions touch at one corner
// only, the paper's extraction
// (Reitinger et al. 2005, section 4) keeps the contact and freezes its vertices: the region is
// pinched there to a 0-degree wedge, and every tet inside such a wedge is a sliver that no pass
// keeping the surface can open. Noisy segmentations have thousands of them
// (itk_KmeansT1PrelimSeg: 254 of 324 remaining wedges under 5 degrees end at a frozen point).
//
// resolve_contacts changes single voxels until no contact is left, or none can be removed by one
// voxel without making as many elsewhere. It visits the contacts in scan order, then those its
// changes made; for each one still present it tries every voxel of it, changed to each label
// among its six face neighbours, and applies the change that removes the most contacts around
// that voxel, then the one that keeps the labels' net voxel changes nearest zero (so label
// volumes hold: one contact bridged, the next cut), then the one that adds the fewest voxel
// faces between different labels (the smoothest), then the lowest voxel index and label. Only
// changes that strictly lower the number of contacts are applied, so it ends, and no label loses
// its last voxel; by default no voxel that is a face-connected component of its own changes
// either. The result does not depend on the thread count.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <vector>

#include "labelmesh/core/status.h"
#include "labelmesh/core/types.h"

namespace labelmesh::core {

struct ContactResolutionOptions {
  // Worker threads for the scan; 0 = the current arena's concurrency. The result is the same.
  int threads = 0;
  // At most this many voxels are changed (0 = no limit); contacts beyond it are left frozen.
  std::int64_t max_changes = 0;
  // Never change a voxel none of whose six face neighbours has its label: it is a component of
  // its own, and changing it deletes it. Its contacts are resolved through its neighbours, or
  // left frozen.
  bool keep_lone_voxels = true;
};

struct VoxelChange {
  std::array<std::int64_t, 3> index{0, 0, 0};  // voxel (i, j, k)
  Label from = 0, to = 0;
};

struct ContactResolutionReport {
  // Contacts: 2x2 voxel squares (in the three axis planes) whose diagonal voxels share a label
  // that neither other voxel has, plus 2x2x2 blocks in which some label's voxels are not
  // face-connected, or whose faces between different labels fall into groups meeting only at
  // the centre (different labels touching at one corner). One contact edge of length n counts
  // once per square along it.
  std::int64_t contacts_before = 0, contacts_after = 0;
  std::vector<VoxelChange> changes;             // in the order they were applied
  std::map<Label, std::int64_t> voxel_change;   // per label: voxels gained (> 0) or lost (< 0)
};

// Counts the contacts of `volume` (the image is padded with background, as in extraction; squares
// and blocks reaching outside the image cannot be contacts). -1 when the labels size does not
// match dims.
std::int64_t count_contacts(const LabelVolume& volume, int threads = 0);

// Changes voxels of `volume` in place as described above. Errors: a labels size that does not
// match dims.
StatusOr<ContactResolutionReport> resolve_contacts(LabelVolume& volume,
                                                   const ContactResolutionOptions& options = {});

}  // namespace labelmesh::core
