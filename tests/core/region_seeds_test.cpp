// Tests of find_region_seeds on hand-made surfaces and on surfaces extracted from small volumes.
#include "labelmesh/core/region_seeds.h"

#include <gtest/gtest.h>

#include "quad_surface.h"
#include "synthetic_volumes.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/mesh_measures.h"

namespace labelmesh::core {
namespace {
using testing::QuadSurface;

std::vector<RegionSeed> seeds_of(const SurfaceMesh& mesh) {
  auto seeds = find_region_seeds(mesh);
  EXPECT_TRUE(seeds.ok()) << seeds.status().message();
  return seeds.ok() ? *seeds : std::vector<RegionSeed>{};
}

bool inside_box(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  for (int a = 0; a < 3; ++a)
    if (!(p[a] > lo[a] && p[a] < hi[a])) return false;
  return true;
}

// Checks the common invariants: exactly one outer seed (label 0), and per label the seeds'
// volumes add up to the enclosed volume of the surface.
void expect_consistent(const SurfaceMesh& mesh, const std::vector<RegionSeed>& seeds) {
  int outer = 0;
  std::map<Label, double> volume;
  for (const auto& s : seeds) {
    if (s.outer) {
      ++outer;
      EXPECT_EQ(s.label, 0);
      continue;
    }
    EXPECT_GT(s.volume, 0);
    if (s.label != 0) volume[s.label] += s.volume;
  }
  EXPECT_EQ(outer, 1);
  const auto enclosed = enclosed_volume_per_label(mesh);
  for (const auto& [label, v] : enclosed) {
    EXPECT_NEAR(volume[label], v, 1e-9 * std::max(1.0, v)) << "label " << label;
  }
  EXPECT_EQ(volume.size(), enclosed.size());
}

TEST(RegionSeeds, EmptySurfaceGivesNoSeed) {
  SurfaceMesh mesh;
  auto seeds = find_region_seeds(mesh);
  ASSERT_TRUE(seeds.ok());
  EXPECT_TRUE(seeds->empty());
}

TEST(RegionSeeds, CubeSplitIntoTwoLabels) {
  QuadSurface s;
  s.add_box({0, 0, 0}, {1, 1, 1}, 1, 0, false, /*skip +x*/ 1);
  s.add_box({1, 0, 0}, {2, 1, 1}, 2, 0, false, /*skip -x*/ 0);
  s.add_quad({1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}, 1, 2);  // normal +x, into label 2
  const auto seeds = seeds_of(s.mesh());
  ASSERT_EQ(seeds.size(), 3u);
  expect_consistent(s.mesh(), seeds);
  for (const auto& seed : seeds) {
    if (seed.label == 1) {
      EXPECT_TRUE(inside_box(seed.point, {0, 0, 0}, {1, 1, 1}));
      EXPECT_NEAR(seed.volume, 1.0, 1e-12);
    } else if (seed.label == 2) {
      EXPECT_TRUE(inside_box(seed.point, {1, 0, 0}, {2, 1, 1}));
    } else {
      EXPECT_TRUE(seed.outer);
      EXPECT_FALSE(inside_box(seed.point, {0, 0, 0}, {2, 1, 1}));
    }
  }
}

TEST(RegionSeeds, CubeWithCavityHasACavitySeed) {
  QuadSurface s;
  s.add_box({0, 0, 0}, {3, 3, 3}, 1, 0);
  s.add_box({1, 1, 1}, {2, 2, 2}, 1, 0, /*inward*/ true);
  const auto seeds = seeds_of(s.mesh());
  ASSERT_EQ(seeds.size(), 3u);
  expect_consistent(s.mesh(), seeds);
  int cavities = 0;
  for (const auto& seed : seeds) {
    if (seed.label == 1) {
      EXPECT_NEAR(seed.volume, 26.0, 1e-12);
      EXPECT_TRUE(inside_box(seed.point, {0, 0, 0}, {3, 3, 3}));
      EXPECT_FALSE(inside_box(seed.point, {1, 1, 1}, {2, 2, 2}));
    } else if (!seed.outer) {
      ++cavities;
      EXPECT_NEAR(seed.volume, 1.0, 1e-12);
      EXPECT_TRUE(inside_box(seed.point, {1, 1, 1}, {2, 2, 2}));
    }
  }
  EXPECT_EQ(cavities, 1);
}

TEST(RegionSeeds, IslandInsideCavityIsNestedCorrectly) {
  // Label 1 shell with a background cavity that holds a floating label-2 island.
  QuadSurface s;
  s.add_box({0, 0, 0}, {5, 5, 5}, 1, 0);
  s.add_box({1, 1, 1}, {4, 4, 4}, 1, 0, true);
  s.add_box({2, 2, 2}, {3, 3, 3}, 2, 0);
  const auto seeds = seeds_of(s.mesh());
  ASSERT_EQ(seeds.size(), 4u);  // label 1, cavity, label 2, outside
  expect_consistent(s.mesh(), seeds);
  for (const auto& seed : seeds) {
    if (seed.label == 0 && !seed.outer) EXPECT_NEAR(seed.volume, 27.0 - 1.0, 1e-12);
    if (seed.label == 1) EXPECT_NEAR(seed.volume, 125.0 - 27.0, 1e-12);
  }
}

TEST(RegionSeeds, CubesTouchingAlongAnEdgeAreTwoComponents) {
  QuadSurface s;
  s.add_box({0, 0, 0}, {1, 1, 1}, 1, 0);
  s.add_box({1, 1, 0}, {2, 2, 1}, 1, 0);
  const auto seeds = seeds_of(s.mesh());
  ASSERT_EQ(seeds.size(), 3u);
  expect_consistent(s.mesh(), seeds);
  int in_a = 0, in_b = 0;
  for (const auto& seed : seeds) {
    if (seed.label != 1) continue;
    EXPECT_NEAR(seed.volume, 1.0, 1e-12);
    in_a += inside_box(seed.point, {0, 0, 0}, {1, 1, 1});
    in_b += inside_box(seed.point, {1, 1, 0}, {2, 2, 1});
  }
  EXPECT_EQ(in_a, 1);
  EXPECT_EQ(in_b, 1);
}

TEST(RegionSeeds, OpenSurfaceIsAnError) {
  QuadSurface s;
  s.add_box({0, 0, 0}, {1, 1, 1}, 1, 0, false, 3);  // one face missing
  auto seeds = find_region_seeds(s.mesh());
  EXPECT_FALSE(seeds.ok());
  EXPECT_EQ(seeds.status().code(), StatusCode::kInvalidInput);
}

TEST(RegionSeeds, MislabelledInterfaceIsAnError) {
  QuadSurface s;
  s.add_box({0, 0, 0}, {1, 1, 1}, 1, 0, false, 1);
  s.add_box({1, 0, 0}, {2, 1, 1}, 2, 0, false, 0);
  s.add_quad({1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}, 2, 1);  // labels swapped
  const auto seeds = find_region_seeds(s.mesh());
  ASSERT_FALSE(seeds.ok());
  // Found by the wedge pass (core::side_components' mixed_side): both labels named.
  EXPECT_NE(seeds.status().message().find("meet in one component"), std::string::npos) << seeds.status().message();
  EXPECT_NE(seeds.status().message().find("labels 1 and 2"), std::string::npos) << seeds.status().message();
}

using testing::make_volume;

// Number of 6-connected components of each label (0 included, padded outside counted once).
std::map<Label, int> component_counts(const LabelVolume& v) {
  const std::int64_t nx = v.dims[0] + 2, ny = v.dims[1] + 2, nz = v.dims[2] + 2;
  auto at = [&](std::int64_t i, std::int64_t j, std::int64_t k) { return v.at(i - 1, j - 1, k - 1); };
  std::vector<char> seen(static_cast<std::size_t>(nx * ny * nz), 0);
  std::map<Label, int> counts;
  std::vector<std::array<std::int64_t, 3>> stack;
  for (std::int64_t k = 0; k < nz; ++k)
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i) {
        if (seen[i + nx * (j + ny * k)]) continue;
        const Label l = at(i, j, k);
        ++counts[l];
        stack.push_back({i, j, k});
        seen[i + nx * (j + ny * k)] = 1;
        while (!stack.empty()) {
          auto [a, b, c] = stack.back();
          stack.pop_back();
          const int d[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
          for (const auto& o : d) {
            const std::int64_t x = a + o[0], y = b + o[1], z = c + o[2];
            if (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz) continue;
            if (seen[x + nx * (y + ny * z)] || at(x, y, z) != l) continue;
            seen[x + nx * (y + ny * z)] = 1;
            stack.push_back({x, y, z});
          }
        }
      }
  return counts;
}

// The label of the voxel containing physical point p (spacing as given, origin 0, identity).
Label label_at_point(const LabelVolume& v, const Vec3& p) {
  const auto i = static_cast<std::int64_t>(std::floor(p[0] / v.spacing[0] + 0.5));
  const auto j = static_cast<std::int64_t>(std::floor(p[1] / v.spacing[1] + 0.5));
  const auto k = static_cast<std::int64_t>(std::floor(p[2] / v.spacing[2] + 0.5));
  return v.at(i, j, k);
}

void check_volume(const LabelVolume& v) {
  auto surface = extract_surface(v);
  ASSERT_TRUE(surface.ok()) << surface.status().message();
  const auto seeds = seeds_of(*surface);
  expect_consistent(*surface, seeds);
  std::map<Label, int> counts;
  for (const auto& s : seeds) {
    if (s.outer) continue;
    ++counts[s.label];
    EXPECT_EQ(label_at_point(v, s.point), s.label);
  }
  auto expected = component_counts(v);
  expected[0] -= 1;  // the outside
  if (expected[0] == 0) expected.erase(0);
  EXPECT_EQ(counts, expected);
}

TEST(RegionSeeds, EightLabelsInABlock) {
  check_volume(make_volume(2, 2, 2, [](auto i, auto j, auto k) { return Label(1 + i + 2 * j + 4 * k); }));
}

TEST(RegionSeeds, Checkerboard) {
  check_volume(make_volume(4, 4, 4, [](auto i, auto j, auto k) { return Label((i + j + k) % 2 ? 1 : 2); }));
  // Diagonal-only contacts: every other voxel label 1, the rest background.
  check_volume(make_volume(4, 4, 4, [](auto i, auto j, auto k) { return Label((i + j + k) % 2 ? 1 : 0); }));
}

TEST(RegionSeeds, ThinSheetAndHollowShellsAnisotropic) {
  check_volume(make_volume(5, 5, 1, [](auto, auto, auto) { return Label(3); }, {0.5, 0.7, 2.0}));
  // Nested one-voxel shells: 1 outside, cavity, 2 shell, cavity, 3 core.
  check_volume(make_volume(9, 9, 9, [](auto i, auto j, auto k) {
    const auto d = std::max({std::abs(i - 4), std::abs(j - 4), std::abs(k - 4)});
    return Label(d == 4 ? 1 : d == 2 ? 2 : d == 0 ? 3 : 0);
  }));
}

TEST(RegionSeeds, SeedDeepInAPocketIsStillNested) {
  // A label-1 block with a one-voxel-wide, six-voxel-deep well open at the top. All triangles
  // have the same area; putting the well's floor first makes the outside's seed sit at the
  // bottom of the well, from where no ray direction escapes without crossing the block.
  const LabelVolume v = make_volume(3, 3, 7, [](auto i, auto j, auto k) {
    return Label(i == 1 && j == 1 && k >= 1 ? 0 : 1);
  });
  auto surface = extract_surface(v);
  ASSERT_TRUE(surface.ok());
  SurfaceMesh& m = *surface;
  std::vector<std::size_t> order(m.triangles.size());
  for (std::size_t t = 0; t < order.size(); ++t) order[t] = t;
  auto on_floor = [&](std::size_t t) {
    for (auto v : m.triangles[t]) {
      const Vec3& p = m.points[v];
      if (std::abs(p[2] - 0.5) > 1e-12 || p[0] < 0.5 || p[0] > 1.5 || p[1] < 0.5 || p[1] > 1.5)
        return false;
    }
    return true;
  };
  std::stable_partition(order.begin(), order.end(), on_floor);
  ASSERT_TRUE(on_floor(order[0]));
  SurfaceMesh reordered = m;
  for (std::size_t t = 0; t < order.size(); ++t) {
    reordered.triangles[t] = m.triangles[order[t]];
    reordered.labels[t] = m.labels[order[t]];
  }
  const auto seeds = seeds_of(reordered);
  expect_consistent(reordered, seeds);
  ASSERT_EQ(seeds.size(), 2u);  // the block and the outside (the well is part of the outside)
  EXPECT_EQ(seeds[0].label, 1);
  EXPECT_NEAR(seeds[0].volume, 63.0 - 6.0, 1e-9);
}

TEST(RegionSeeds, RandomLabelsAgreeWithVoxelComponents) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    std::uniform_int_distribution<int> dist(0, 3);
    const LabelVolume v = make_volume(6, 5, 4, [&](auto, auto, auto) { return Label(dist(rng)); });
    SCOPED_TRACE(trial);
    check_volume(v);
  }
}

TEST(RegionSeeds, ThousandsOfComponents) {
  // Random labels 0..6 on 24^3 voxels: thousands of pieces touching through faces, edges and
  // corners, and many enclosed background pockets.
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> dist(0, 6);
  const LabelVolume v = make_volume(24, 24, 24, [&](auto, auto, auto) { return Label(dist(rng)); });
  check_volume(v);
  std::size_t pieces = 0;
  for (const auto& [label, n] : component_counts(v)) pieces += n;
  EXPECT_GT(pieces, 2000u);
}

}  // namespace
}  // namespace labelmesh::core
