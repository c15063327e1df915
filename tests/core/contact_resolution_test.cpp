#include "labelmesh/core/contact_resolution.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <random>

#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/mesh_measures.h"
#include "contact_replay.h"
#include "synthetic_volumes.h"

namespace labelmesh {
namespace {

using core::count_contacts;
using core::resolve_contacts;

std::int64_t frozen_vertices(const LabelVolume& v) {
  auto m = core::extract_surface(v);
  EXPECT_TRUE(m.ok()) << m.status().message();
  return std::count(m->node_classes.begin(), m->node_classes.end(), NodeClass::kFrozen);
}

core::ContactResolutionReport resolve(LabelVolume& v, int threads = 0, bool keep_lone_voxels = true) {
  core::ContactResolutionOptions o;
  o.threads = threads;
  o.keep_lone_voxels = keep_lone_voxels;
  auto r = resolve_contacts(v, o);
  EXPECT_TRUE(r.ok()) << r.status().message();
  return std::move(r).value();
}

// Every region closed and enclosing exactly its voxels: the extraction's contract still holds.
void expect_closed_and_exact(const LabelVolume& v) {
  auto m = core::extract_surface(v);
  ASSERT_TRUE(m.ok());
  std::map<Label, std::int64_t> counts;
  for (Label l : v.labels)
    if (l != 0) ++counts[l];
  const auto open = core::open_edges_per_label(*m);
  const auto vol = core::enclosed_volume_per_label(*m);
  for (const auto& [l, n] : counts) {
    EXPECT_EQ(open.at(l), 0) << "label " << l;
    EXPECT_NEAR(vol.at(l), n * v.voxel_volume(), 1e-9 * n) << "label " << l;
  }
}

TEST(ContactResolution, UniformAndFaceConnectedVolumesHaveNoContacts) {
  LabelVolume ball = testing::make_volume(12, 12, 12, [](auto i, auto j, auto k) -> Label {
    const double x = i - 5.5, y = j - 5.5, z = k - 5.5;
    return x * x + y * y + z * z < 16 ? 1 : 0;
  });
  // A digital ball has no diagonal-only contact; extraction freezes nothing either.
  EXPECT_EQ(frozen_vertices(ball), 0);
  EXPECT_EQ(count_contacts(ball), 0);
  const LabelVolume before = ball;
  const auto r = resolve(ball);
  EXPECT_EQ(r.contacts_before, 0);
  EXPECT_TRUE(r.changes.empty());
  EXPECT_EQ(ball.labels, before.labels);
}

TEST(ContactResolution, EdgeContactIsBridgedOrCutByOneVoxel) {
  // Two voxels of label 1 sharing only the edge between (2,2,*) and (3,3,*), three voxels long.
  LabelVolume v = testing::make_volume(6, 6, 5, [](auto i, auto j, auto k) -> Label {
    if (k < 1 || k > 3) return 0;
    return ((i == 2 && j == 2) || (i == 3 && j == 3)) ? 1 : 0;
  });
  ASSERT_GT(frozen_vertices(v), 0);
  ASSERT_GT(count_contacts(v), 0);
  const auto r = resolve(v);
  EXPECT_EQ(r.contacts_after, 0);
  EXPECT_EQ(count_contacts(v), 0);
  EXPECT_EQ(frozen_vertices(v), 0);
  // One voxel per square along the edge, at most.
  EXPECT_LE(r.changes.size(), 3u);
  EXPECT_GE(r.changes.size(), 1u);
  expect_closed_and_exact(v);
}

TEST(ContactResolution, CornerContactsAndTheHardCasesEndWithoutFrozenVertices) {
  for (LabelVolume v : {testing::diagonal_contacts(), testing::eight_labels_in_a_cell(),
                        testing::thin_sheet(), testing::nested_shells()}) {
    const std::int64_t frozen = frozen_vertices(v);
    const auto r = resolve(v);
    EXPECT_EQ(r.contacts_after, count_contacts(v));
    if (r.contacts_after == 0) EXPECT_EQ(frozen_vertices(v), 0) << "frozen before: " << frozen;
    EXPECT_LE(frozen_vertices(v), frozen);
    expect_closed_and_exact(v);
  }
}

// Random label noise: every change lowers the count, the count it reports is the true one, the
// label deltas are the voxel differences, no label vanishes, and with no contact left the
// extraction freezes no vertex. The same changes for 1 and 2 threads.
TEST(ContactResolution, RandomNoiseIsMostlyResolvedAndReportedExactly) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 6; ++trial) {
    std::uniform_int_distribution<int> pick(0, trial < 3 ? 2 : 4);
    const LabelVolume input = testing::make_volume(14, 13, 12, [&](auto, auto, auto) -> Label {
      return static_cast<Label>(pick(rng));
    });
    LabelVolume v = input, w = input;
    const auto r = resolve(v, 1);
    const auto r2 = resolve(w, 2);
    EXPECT_EQ(v.labels, w.labels);
    ASSERT_EQ(r.changes.size(), r2.changes.size());
    EXPECT_EQ(r.contacts_before, count_contacts(input));
    EXPECT_EQ(r.contacts_after, count_contacts(v));
    EXPECT_LT(r.contacts_after, r.contacts_before / 4) << "trial " << trial;
    std::map<Label, std::int64_t> delta, before, after;
    for (std::size_t i = 0; i < v.labels.size(); ++i) {
      ++before[input.labels[i]];
      ++after[v.labels[i]];
      if (v.labels[i] != input.labels[i]) {
        --delta[input.labels[i]];
        ++delta[v.labels[i]];
      }
    }
    for (auto it = delta.begin(); it != delta.end();) it = it->second == 0 ? delta.erase(it) : std::next(it);
    EXPECT_EQ(r.voxel_change, delta);
    // Ties go to the change that keeps the labels' volumes: the net changes stay a small part
    // of the changes made.
    std::int64_t net = 0;
    for (const auto& [l, n] : delta) net += std::abs(n);
    EXPECT_LE(net, std::max<std::int64_t>(6, static_cast<std::int64_t>(r.changes.size()) / 5))
        << "trial " << trial << ": " << r.changes.size() << " changes";
    for (const auto& [l, n] : before) EXPECT_GT(after[l], 0) << "label " << l << " vanished";
    // Each change is to a label the voxel's face neighbours had when it was made: replaying the
    // changes in order on the input checks it.
    std::string bad_change;
    const LabelVolume replay = testing::replay_contact_changes(input, r.changes, &bad_change);
    EXPECT_EQ(bad_change, "");
    EXPECT_EQ(replay.labels, v.labels);
    if (r.contacts_after == 0) EXPECT_EQ(frozen_vertices(v), 0);
    expect_closed_and_exact(v);
  }
}

// Eight lone diagonal pairs of label 1 voxels inside label 2.
LabelVolume diagonal_pairs() {
  return testing::make_volume(18, 18, 5, [](auto i, auto j, auto k) -> Label {
    if (i == 0 || j == 0 || k == 0 || i == 17 || j == 17 || k == 4) return 0;
    for (int p = 0; p < 8; ++p) {
      const std::int64_t x = 2 + 4 * (p % 4), y = 2 + 8 * (p / 4), z = 2;
      if ((i == x && j == y && k == z) || (i == x + 1 && j == y + 1 && k == z)) return 1;
    }
    return 2;
  });
}

// Without the lone-voxel guard, cutting a pair (one voxel 1 -> 2) is always the smoother fix,
// bridging it (2 -> 1) the other; the labels' volumes decide between them before smoothness, so
// label 1 ends within a voxel of its volume instead of 8 short.
TEST(ContactResolution, KeepsLabelVolumesWhereChangesCompete) {
  LabelVolume v = diagonal_pairs();
  const auto r = resolve(v, 0, /*keep_lone_voxels=*/false);
  EXPECT_EQ(r.contacts_after, 0);
  EXPECT_EQ(frozen_vertices(v), 0);
  EXPECT_GE(r.changes.size(), 8u);
  const auto it = r.voxel_change.find(1);
  EXPECT_LE(it == r.voxel_change.end() ? 0 : std::abs(it->second), 1);
  expect_closed_and_exact(v);
}

// With the guard (the default), each voxel of a pair is a face-connected component of its own,
// so none may go: every pair is bridged (2 -> 1), every input voxel of label 1 keeps it, and no
// contact is left.
TEST(ContactResolution, LoneVoxelsAreKeptAndTheirContactsBridged) {
  const LabelVolume input = diagonal_pairs();
  LabelVolume v = input;
  const auto r = resolve(v);
  EXPECT_EQ(r.contacts_after, 0);
  EXPECT_EQ(count_contacts(v), 0);
  EXPECT_EQ(frozen_vertices(v), 0);
  for (const auto& change : r.changes) EXPECT_NE(change.from, 1) << "a lone voxel changed";
  for (std::size_t i = 0; i < v.labels.size(); ++i) {
    if (input.labels[i] == 1) EXPECT_EQ(v.labels[i], 1) << "voxel " << i;
  }
  EXPECT_EQ(r.voxel_change.at(1), 8);  // one bridge per pair
  expect_closed_and_exact(v);
  // A checkerboard is all lone voxels: nothing may change.
  LabelVolume board = testing::checkerboard(6);
  const auto rb = resolve(board);
  EXPECT_GT(rb.contacts_before, 0);
  EXPECT_TRUE(rb.changes.empty());
  EXPECT_EQ(rb.contacts_after, rb.contacts_before);
}

TEST(ContactResolution, CheckerboardAndLimits) {
  // Without the lone-voxel guard (every voxel of a checkerboard is lone).
  LabelVolume board = testing::checkerboard(6);
  const auto r = resolve(board, 0, false);
  EXPECT_GT(r.contacts_before, 0);
  EXPECT_EQ(r.contacts_after, count_contacts(board));
  EXPECT_LT(r.contacts_after, r.contacts_before);
  // max_changes bounds the edit.
  LabelVolume limited = testing::checkerboard(6);
  core::ContactResolutionOptions o;
  o.keep_lone_voxels = false;
  o.max_changes = 3;
  auto lr = resolve_contacts(limited, o);
  ASSERT_TRUE(lr.ok());
  EXPECT_EQ(lr->changes.size(), 3u);
  EXPECT_EQ(lr->contacts_after, count_contacts(limited));
  // Bad input.
  LabelVolume bad = testing::checkerboard(4);
  bad.labels.pop_back();
  EXPECT_FALSE(resolve_contacts(bad).ok());
  EXPECT_EQ(count_contacts(bad), -1);
  o.max_changes = -1;
  EXPECT_FALSE(resolve_contacts(limited, o).ok());
}

}  // namespace
}  // namespace labelmesh
