// core::UniformGrid, the grid behind the Hausdorff distance, the agreement's distances and the
// region seeds: its queries against brute force over random boxes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include "labelmesh/core/uniform_grid.h"

namespace {

using labelmesh::Vec3;
using labelmesh::core::Box3;
using labelmesh::core::box_distance2;
using labelmesh::core::UniformGrid;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Random small boxes (the items; an item's distance is its box's) in [0, 10]^3, a few large.
std::vector<Box3> random_boxes(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> at(0, 10), size(0, 0.3);
  std::vector<Box3> boxes(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double s = i % 97 == 0 ? 3.0 : size(rng);
    for (int a = 0; a < 3; ++a) {
      boxes[i].lo[a] = std::min(at(rng), 10 - s);
      boxes[i].hi[a] = boxes[i].lo[a] + s;
    }
  }
  return boxes;
}

UniformGrid grid_of(const std::vector<Box3>& boxes, double cell, int threads) {
  UniformGrid g;
  g.build(static_cast<std::int64_t>(boxes.size()), Vec3{0, 0, 0}, Vec3{10, 10, 10}, cell,
          [&](std::int64_t k) { return boxes[static_cast<std::size_t>(k)]; }, threads);
  return g;
}

TEST(UniformGrid, ClosestAndWithinMatchBruteForce) {
  std::mt19937 rng(7);
  const auto boxes = random_boxes(3000, rng);
  std::uniform_real_distribution<double> at(-2, 12);
  for (const double cell : {0.05, 0.4, 3.0}) {
    const UniformGrid g = grid_of(boxes, cell, 2);
    for (int q = 0; q < 500; ++q) {
      const Vec3 p{at(rng), at(rng), at(rng)};
      double truth = kInf;
      int truth_item = -1;
      for (std::size_t i = 0; i < boxes.size(); ++i) {
        const double d2 = box_distance2(p, boxes[i].lo, boxes[i].hi);
        if (d2 < truth) {
          truth = d2;
          truth_item = static_cast<int>(i);
        }
      }
      std::int32_t nearest = -1;
      auto measure = [&](std::int32_t k, double) { return box_distance2(p, boxes[k].lo, boxes[k].hi); };
      EXPECT_EQ(g.closest(p, kInf, measure, &nearest), truth) << "cell " << cell << " query " << q;
      ASSERT_GE(nearest, 0);
      EXPECT_EQ(box_distance2(p, boxes[nearest].lo, boxes[nearest].hi), truth);
      // With a bound above the truth the answer is the same; with one below, the bound comes
      // back and the nearest item is left as it was.
      nearest = -1;
      EXPECT_EQ(g.closest(p, truth * 1.5 + 1e-9, measure, &nearest), truth);
      (void)truth_item;
      if (truth > 0) {
        nearest = -7;
        EXPECT_EQ(g.closest(p, truth * 0.5, measure, &nearest), truth * 0.5);
        EXPECT_EQ(nearest, -7);
      }
      // Within: yes above the truth (unless the search would be too wide), never below it.
      auto within = [&](double cut2) {
        return g.any_within(p, cut2, [&](std::int32_t k) { return box_distance2(p, boxes[k].lo, boxes[k].hi) <= cut2; });
      };
      if (truth > 0) EXPECT_FALSE(within(truth * 0.99));
      if (cell >= 0.4 && truth < 0.25) EXPECT_TRUE(within(truth * 1.01 + 1e-12));
    }
  }
}

TEST(UniformGrid, SameForAnyThreadCount) {
  std::mt19937 rng(11);
  const auto boxes = random_boxes(100000, rng);  // more than one build chunk (65,536 items)
  const UniformGrid one = grid_of(boxes, 0.2, 1), two = grid_of(boxes, 0.2, 2), five = grid_of(boxes, 0.2, 5);
  std::uniform_real_distribution<double> at(0, 10);
  for (int q = 0; q < 100; ++q) {
    const Vec3 a{at(rng), at(rng), at(rng)};
    const Vec3 b{a[0] + 0.5, a[1] + 0.5, a[2] + 0.5};
    std::vector<std::int32_t> l1, l2, l5;
    one.for_each_in_box(a, b, [&](std::int32_t k) { l1.push_back(k); });
    two.for_each_in_box(a, b, [&](std::int32_t k) { l2.push_back(k); });
    five.for_each_in_box(a, b, [&](std::int32_t k) { l5.push_back(k); });
    EXPECT_EQ(l1, l2);
    EXPECT_EQ(l1, l5);
    // Every item whose box meets [a, b] is reported.
    std::set<std::int32_t> got(l1.begin(), l1.end());
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      bool meets = true;
      for (int d = 0; d < 3; ++d) meets = meets && boxes[i].lo[d] <= b[d] && boxes[i].hi[d] >= a[d];
      if (meets) EXPECT_TRUE(got.count(static_cast<std::int32_t>(i))) << "item " << i;
    }
  }
}

// The walk visits cells in order of the ray parameter, each cell's exit after the previous one,
// and reaches every item whose box the ray passes through.
TEST(UniformGrid, WalkReachesEveryBoxOnTheRay) {
  std::mt19937 rng(13);
  const auto boxes = random_boxes(5000, rng);
  const UniformGrid g = grid_of(boxes, 0.3, 2);
  std::uniform_real_distribution<double> at(0.5, 9.5), dir(-1, 1);
  std::int64_t met = 0;
  for (int q = 0; q < 200; ++q) {
    const Vec3 o{at(rng), at(rng), at(rng)};
    Vec3 d{dir(rng), dir(rng), dir(rng)};
    if (q % 10 == 0) d = {1, 0, 0};  // along an axis
    std::set<std::int32_t> reached;
    double last_exit = 0;
    bool left = false, ordered = true;
    g.walk(o, d, [&](const std::int32_t* first, const std::int32_t* last, double t_exit) {
      if (first == nullptr) {
        left = true;
        return true;
      }
      ordered = ordered && t_exit >= last_exit;
      last_exit = t_exit;
      reached.insert(first, last);
      return true;
    });
    EXPECT_TRUE(left);
    EXPECT_TRUE(ordered);
    // Slab test: the ray (t > 0) meets box i.
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      double t0 = 0, t1 = kInf;
      for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) {
          if (o[a] < boxes[i].lo[a] || o[a] > boxes[i].hi[a]) t1 = -1;
          continue;
        }
        double ta = (boxes[i].lo[a] - o[a]) / d[a], tb = (boxes[i].hi[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      // A margin for rays that only graze a box.
      if (t1 - t0 > 1e-9) {
        ++met;
        EXPECT_TRUE(reached.count(static_cast<std::int32_t>(i))) << "ray " << q << " box " << i;
      }
    }
  }
  EXPECT_GT(met, 500);  // the rays do pass through boxes (1,149 here)
}

}  // namespace
