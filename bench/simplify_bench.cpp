// Benchmarks of meshing::simplify_surface on the liver phantom's surface (core::extract_surface,
// optionally core::smooth_surface), simplified to 10 %. Arguments: phantom size, smoothed (0/1),
// self-intersection check (0/1), the blocks' second pass (0/1; SimplifyOptions::second_pass).
// Size 320 gives a raw surface of about 2 million triangles. Counters: input triangles, output
// triangles, input triangles per second, and the symmetric Hausdorff distance to the input (mm).
// BM_SimplifyLiverGuarded: the smoothed surface with the pipeline's deviation guard as well
// (max_deviation 0.35 voxel, the default --max-deviation-voxels), repeated for a median: the
// figure to compare builds by, on a shared machine.
// BM_HausdorffLiver: meshing::hausdorff_distance between that surface and its 10 % simplification
// (arguments: phantom size, threads; 0 = hardware concurrency).
// BM_HausdorffLiverReusedIndex: the figure as the pipeline takes it (the smoothed surface against
// its 10 % simplification, arguments: phantom size, smoothed 0/1). The index of the larger
// surface is built before the timed loop, as the pipeline builds it once for the undo of far moves
// and reuses it; the timed part is both directions, with the smaller surface's index built inside.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <map>
#include <tuple>

#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/phantom.h"
#include "labelmesh/core/smooth.h"
#include "labelmesh/meshing/distance.h"
#include "labelmesh/meshing/simplify.h"

namespace {

using labelmesh::SurfaceMesh;

const SurfaceMesh& phantom_surface(int size, bool smooth) {
  static std::map<std::tuple<int, bool>, SurfaceMesh> cache;
  auto it = cache.find({size, smooth});
  if (it != cache.end()) return it->second;
  auto extracted = labelmesh::core::extract_surface(labelmesh::core::make_liver_phantom(size));
  SurfaceMesh mesh = extracted.ok() ? std::move(extracted).value() : SurfaceMesh{};
  if (smooth) (void)labelmesh::core::smooth_surface(mesh, labelmesh::core::SmoothOptions{});
  return cache.emplace(std::make_tuple(size, smooth), std::move(mesh)).first->second;
}

// The timed loop of both simplify benchmarks: each iteration simplifies a copy of `input` (the
// copy untimed); `result` holds the last one. False (and the benchmark skipped) when it fails.
bool time_simplify(benchmark::State& state, const SurfaceMesh& input,
                   const labelmesh::meshing::SimplifyOptions& options, SurfaceMesh& result) {
  for (auto _ : state) {
    state.PauseTiming();
    result = input;
    state.ResumeTiming();
    auto report = labelmesh::meshing::simplify_surface(result, options);
    if (!report.ok()) {
      state.SkipWithError(report.status().message().c_str());
      return false;
    }
    benchmark::DoNotOptimize(result.points.data());
  }
  state.counters["tris_in"] = static_cast<double>(input.triangles.size());
  state.counters["tris_out"] = static_cast<double>(result.triangles.size());
  return true;
}

void BM_SimplifyLiver(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0));
  const bool smooth = state.range(1) != 0;
  const SurfaceMesh& input = phantom_surface(size, smooth);
  labelmesh::meshing::SimplifyOptions options;
  options.target_ratio = 0.1;
  options.check_self_intersections = state.range(2) != 0;
  options.second_pass = state.range(3) != 0;
  SurfaceMesh result;
  if (!time_simplify(state, input, options, result)) return;
  state.counters["hausdorff"] = labelmesh::meshing::hausdorff_distance(input, result).symmetric;
  const double n = static_cast<double>(input.triangles.size());
  state.counters["tris_per_s"] =
      benchmark::Counter(n * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_SimplifyLiverGuarded(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0));
  labelmesh::meshing::SimplifyOptions options;
  options.target_ratio = 0.1;
  options.max_deviation = 0.35 * 200.0 / size;  // the phantom spans 200 mm: spacing 200 / size
  SurfaceMesh result;
  time_simplify(state, phantom_surface(size, true), options, result);
}

// `input` simplified to 10 % with the default options (empty when that fails).
SurfaceMesh simplified_tenth(const SurfaceMesh& input) {
  SurfaceMesh simplified = input;
  labelmesh::meshing::SimplifyOptions options;
  options.target_ratio = 0.1;
  if (!labelmesh::meshing::simplify_surface(simplified, options).ok()) return {};
  return simplified;
}

void BM_HausdorffLiver(benchmark::State& state) {
  const SurfaceMesh& input = phantom_surface(static_cast<int>(state.range(0)), false);
  const SurfaceMesh simplified = simplified_tenth(input);
  if (simplified.triangles.empty()) {
    state.SkipWithError("simplify_surface failed");
    return;
  }
  labelmesh::meshing::HausdorffOptions hausdorff;
  hausdorff.threads = static_cast<int>(state.range(1));
  double d = 0;
  for (auto _ : state) d = labelmesh::meshing::hausdorff_distance(input, simplified, hausdorff).symmetric;
  state.counters["tris_a"] = static_cast<double>(input.triangles.size());
  state.counters["tris_b"] = static_cast<double>(simplified.triangles.size());
  state.counters["hausdorff"] = d;
}

void BM_HausdorffLiverReusedIndex(benchmark::State& state) {
  const SurfaceMesh& input = phantom_surface(static_cast<int>(state.range(0)), state.range(1) != 0);
  const SurfaceMesh simplified = simplified_tenth(input);
  if (simplified.triangles.empty()) {
    state.SkipWithError("simplify_surface failed");
    return;
  }
  const labelmesh::meshing::DistanceIndex input_index(input, 0);
  double d = 0;
  for (auto _ : state) {
    const double b_to_a = labelmesh::meshing::directed_hausdorff(simplified, input_index);
    const double a_to_b =
        labelmesh::meshing::directed_hausdorff(input, labelmesh::meshing::DistanceIndex(simplified, 0));
    d = std::max(a_to_b, b_to_a);
  }
  state.counters["tris_a"] = static_cast<double>(input.triangles.size());
  state.counters["tris_b"] = static_cast<double>(simplified.triangles.size());
  state.counters["hausdorff"] = d;
}

BENCHMARK(BM_SimplifyLiver)
    ->ArgsProduct({{64, 128}, {0, 1}, {1}, {1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_SimplifyLiver)
    ->Args({320, 0, 1, 1})
    ->Args({320, 1, 1, 1})
    ->Args({320, 1, 1, 0})
    ->Args({320, 0, 0, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_SimplifyLiverGuarded)
    ->Arg(320)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true)
    ->UseRealTime();
BENCHMARK(BM_HausdorffLiver)
    ->Args({128, 0})
    ->Args({320, 1})
    ->Args({320, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_HausdorffLiverReusedIndex)
    ->Args({320, 0})
    ->Args({320, 1})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true)
    ->UseRealTime();

}  // namespace
