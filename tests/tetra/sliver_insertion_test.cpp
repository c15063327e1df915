// The sliver pass's Steiner point insertion (tetra/src/sliver_insertion.h) evaluates a batch of
// bad tets in parallel and applies them in order, evaluating again those that read a tet an
// earlier one of the batch removed. Its result must be that of taking the bad tets one at a time
// (batch 1), for any batch size and thread count, and the re-evaluation must actually happen on
// a mesh whose bad tets lie close together.
#include "sliver_insertion.h"
#include "smoothed_surface.h"

#include <gtest/gtest.h>

#include "conformity.h"
#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/parallel.h"
#include "labelmesh/core/phantom.h"
#include "labelmesh/tetra/tetrahedralize.h"

namespace labelmesh::tetra {
namespace {

TEST(SliverInsertion, BatchesGiveTheOneAtATimeResultForAnyThreadCount) {
  const SurfaceMesh s = testing_support::smoothed_surface(core::make_liver_phantom(28));
  ASSERT_FALSE(HasFailure());
  ASSERT_FALSE(s.triangles.empty());
  TetrahedralizeOptions to;
  to.preserve_surface = true;
  auto tets = tetrahedralize(s, to);
  ASSERT_TRUE(tets.ok()) << tets.status().message();
  std::vector<std::array<std::int32_t, 3>> faces;
  ASSERT_EQ(internal::check_conformity(s, *tets, &faces), "");

  auto run = [&](int batch, int threads, internal::InsertionReport* report) {
    TetMesh m = *tets;
    internal::InsertionOptions o;
    o.batch = batch;
    core::with_threads(threads, [&] { *report = internal::insert_steiner_points(m, faces, o); });
    return m;
  };
  internal::InsertionReport serial_report;
  const TetMesh serial = run(1, 1, &serial_report);
  ASSERT_GT(serial_report.replaced, 20) << "too few bad tets for the test to mean anything";
  EXPECT_EQ(serial_report.reevaluated, 0);
  EXPECT_EQ(internal::check_conformity(s, serial), "");
  std::int64_t reevaluated = 0;
  for (const auto& [batch, threads] : {std::pair{7, 2}, {64, 1}, {64, 5}, {100000, 2}}) {
    internal::InsertionReport r;
    const TetMesh m = run(batch, threads, &r);
    EXPECT_EQ(m.points, serial.points) << batch << " / " << threads;
    EXPECT_EQ(m.tets, serial.tets) << batch << " / " << threads;
    EXPECT_EQ(m.labels, serial.labels) << batch << " / " << threads;
    EXPECT_EQ(r.replaced, serial_report.replaced);
    EXPECT_EQ(r.attempts, serial_report.attempts);
    if (batch == 100000) reevaluated = r.reevaluated;
  }
  // One batch for the whole round: every step after the first change around it is stale.
  EXPECT_GT(reevaluated, 0);
}

}  // namespace
}  // namespace labelmesh::tetra
