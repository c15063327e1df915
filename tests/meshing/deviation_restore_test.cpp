// restore_far_moves: moves that took the surface too far from the reference are undone, other
// moves and unmoved vertices are left alone.
#include "labelmesh/meshing/deviation_restore.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "labelmesh/meshing/distance.h"
#include "validate_fixtures.h"

namespace labelmesh::meshing {
namespace {

void push(Vec3& v, double by) {
  const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  for (int i = 0; i < 3; ++i) v[i] *= (len + by) / len;
}

TEST(DeviationRestore, UndoesOnlyTheMovesThatWentTooFar) {
  const SurfaceMesh reference = testing::make_sphere({0, 0, 0}, 10, 4);
  SurfaceMesh surface = testing::make_sphere({0, 0, 0}, 10, 3);
  const std::vector<Vec3> before = surface.points;
  const std::size_t far = surface.points.size() / 3, near = surface.points.size() / 2, fixed = surface.points.size() / 4;
  push(surface.points[far], 2.0);     // a move that goes too far
  push(surface.points[near], 0.05);   // one that stays within the tolerance
  std::vector<Vec3> start = before;   // a vertex far already before the moves: not touched
  push(start[fixed], -1.5);
  surface.points[fixed] = start[fixed];
  DeviationRestoreOptions o;
  o.tolerance = 0.5;
  const double far_before = hausdorff_distance(reference, surface).symmetric;
  auto r = restore_far_moves(surface, reference, start, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(surface.points[far], before[far]);
  EXPECT_NE(surface.points[near], before[near]);
  EXPECT_EQ(surface.points[fixed], start[fixed]);
  EXPECT_GE(r->vertices_restored, 1);
  EXPECT_GT(r->far_samples_before, r->far_samples_after);
  EXPECT_GT(r->far_samples_after, 0);  // around the vertex that was far from the start
  EXPECT_NEAR(r->before_mm, far_before, 1e-9);
  EXPECT_LT(r->after_mm, r->before_mm);
  // Nothing far left once the unmoved outlier is put right too.
  surface.points[fixed] = before[fixed];
  auto clean = restore_far_moves(surface, reference, before, o);
  ASSERT_TRUE(clean.ok());
  EXPECT_EQ(clean->far_samples_after, 0);
  EXPECT_LE(hausdorff_distance(reference, surface).symmetric, 0.5);
}

TEST(DeviationRestore, SearchingOnlyWhatARoundChangedFindsWhatAFullSearchFinds) {
  // Many moves in and out, some of them from a start that is itself far (those cannot go back),
  // and unmoved vertices whose start is far (putting them back makes new far samples, so
  // rounds go on), on a sphere against a finer one.
  const SurfaceMesh reference = testing::make_sphere({0, 0, 0}, 10, 4);
  SurfaceMesh moved = testing::make_sphere({0, 0, 0}, 10, 3);
  std::vector<Vec3> start = moved.points;
  std::uint64_t state = 7;
  auto next = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  int pushed = 0;
  for (std::size_t v = 0; v < moved.points.size(); ++v) {
    const double r = next();
    if (r < 0.15) {
      push(moved.points[v], (next() < 0.5 ? -1 : 1) * (0.2 + 2.0 * next()));
      ++pushed;
      if (r < 0.03) start[v] = moved.points[v];  // far from the start: stays
    } else if (r < 0.25) {
      push(start[v], 0.6 + next());  // a start that is far: putting it back makes new far samples
    }
  }
  ASSERT_GT(pushed, 50);
  DeviationRestoreOptions o;
  o.tolerance = 0.4;
  o.max_rounds = 6;
  SurfaceMesh local = moved, full = moved;
  auto a = restore_far_moves(local, reference, start, o);
  o.full_search_each_round = true;
  auto b = restore_far_moves(full, reference, start, o);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_GE(a->rounds, 2);
  EXPECT_EQ(a->rounds, b->rounds);
  EXPECT_EQ(a->vertices_restored, b->vertices_restored);
  EXPECT_EQ(a->restores_refused, b->restores_refused);
  EXPECT_EQ(a->far_samples_after, b->far_samples_after);
  EXPECT_EQ(a->after_mm, b->after_mm);
  EXPECT_EQ(local.points, full.points);
  // And what is left is what a search of the result finds.
  const auto left = samples_farther_than(reference, local, o.tolerance).size() +
                    samples_farther_than(local, reference, o.tolerance).size();
  EXPECT_EQ(static_cast<std::int64_t>(left), a->far_samples_after);
  EXPECT_GT(a->far_samples_after, 0);
}

TEST(DeviationRestore, RejectsBadArguments) {
  SurfaceMesh s = testing::make_sphere({0, 0, 0}, 10, 2);
  DeviationRestoreOptions o;
  EXPECT_FALSE(restore_far_moves(s, s, s.points, o).ok());  // tolerance 0
  o.tolerance = 1;
  EXPECT_FALSE(restore_far_moves(s, s, {}, o).ok());
  auto r = restore_far_moves(s, s, s.points, o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->rounds, 0);
  EXPECT_EQ(r->far_samples_before, 0);
}

}  // namespace
}  // namespace labelmesh::meshing
