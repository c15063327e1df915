// Benchmarks of surface validation (self-intersections, degenerate triangles, open edges) on
// the raw and the smoothed surface of the built-in liver phantom.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <vector>

#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/phantom.h"
#include "labelmesh/core/smooth.h"
#include "labelmesh/meshing/validate.h"

namespace {

using namespace labelmesh;

// Raw (smoothed = false) or Taubin-smoothed surface of make_liver_phantom(size), cached.
const SurfaceMesh& phantom_surface(int size, bool smoothed) {
  static std::map<std::pair<int, bool>, SurfaceMesh> cache;
  auto it = cache.find({size, smoothed});
  if (it != cache.end()) return it->second;
  SurfaceMesh mesh = *core::extract_surface(core::make_liver_phantom(size));
  if (smoothed) {
    core::SmoothOptions options;
    (void)core::smooth_surface(mesh, options);
  }
  return cache.emplace(std::make_pair(size, smoothed), std::move(mesh)).first->second;
}

void BM_FindSelfIntersections(benchmark::State& state) {
  const SurfaceMesh& mesh = phantom_surface(static_cast<int>(state.range(0)), state.range(1) != 0);
  const int threads = static_cast<int>(state.range(2));
  std::size_t pairs = 0;
  for (auto _ : state) {
    pairs = meshing::find_self_intersections(mesh, threads).size();
    benchmark::DoNotOptimize(pairs);
  }
  state.counters["triangles"] = static_cast<double>(mesh.triangles.size());
  state.counters["pairs"] = static_cast<double>(pairs);
  state.counters["tri_per_s"] = benchmark::Counter(static_cast<double>(mesh.triangles.size()),
                                                   benchmark::Counter::kIsIterationInvariantRate);
}
// Args: phantom size, smoothed, threads.
BENCHMARK(BM_FindSelfIntersections)
    ->Args({64, 0, 1})
    ->Args({64, 1, 1})
    ->Args({128, 0, 1})
    ->Args({128, 1, 1})
    ->Args({128, 1, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
// About 5.2 M triangles (the performance target: well under a minute on one core). The phantom
// volume alone takes 0.5 GB; run with --benchmark_filter=Large.
BENCHMARK(BM_FindSelfIntersections)
    ->Name("Large/BM_FindSelfIntersections")
    ->Args({512, 0, 1})
    ->Args({512, 1, 1})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// A local re-check as the flips, the relaxation, the repair and the vertex separation make one
// per round: `state.range(1)` triangles spread over the whole smoothed surface, on
// `state.range(2)` threads.
void BM_FindSelfIntersectionsAmong(benchmark::State& state) {
  const SurfaceMesh& mesh = phantom_surface(static_cast<int>(state.range(0)), true);
  const auto n = static_cast<std::int64_t>(mesh.triangles.size());
  const std::int64_t k = std::max<std::int64_t>(1, state.range(1));
  std::vector<std::int32_t> subset;
  for (std::int64_t i = 0; i < k; ++i) subset.push_back(static_cast<std::int32_t>(i * n / k));
  std::size_t pairs = 0;
  for (auto _ : state) {
    pairs = meshing::find_self_intersections_among(mesh, subset, static_cast<int>(state.range(2))).size();
    benchmark::DoNotOptimize(pairs);
  }
  state.counters["triangles"] = static_cast<double>(n);
  state.counters["pairs"] = static_cast<double>(pairs);
}
// Args: phantom size, subset size, threads.
BENCHMARK(BM_FindSelfIntersectionsAmong)->Args({256, 2000, 1})->Args({256, 2000, 2})->Args({256, 50000, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ValidateSurface(benchmark::State& state) {
  const SurfaceMesh& mesh = phantom_surface(static_cast<int>(state.range(0)), true);
  meshing::ValidateOptions options;
  options.threads = 1;
  for (auto _ : state) {
    auto report = meshing::validate_surface(mesh, options);
    benchmark::DoNotOptimize(report.self_intersecting_pairs);
  }
  state.counters["triangles"] = static_cast<double>(mesh.triangles.size());
}
BENCHMARK(BM_ValidateSurface)->Arg(128)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
