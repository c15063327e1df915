// Benchmarks of meshing::simplify_surface on the liver phantom's surface (core::extract_surface,
// optionally core::smooth_surface), simplified to 10 %. Arguments: phantom size, smoothed (0/1),
// self-intersection check (0/1). Size 320 gives a raw surface of about 2 million triangles.
// Counters: input triangles, output triangles, and input triangles per second.
#include <benchmark/benchmark.h>

#include <map>
#include <tuple>

#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/phantom.h"
#include "labelmesh/core/smooth.h"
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

void BM_SimplifyLiver(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0));
  const bool smooth = state.range(1) != 0;
  const SurfaceMesh& input = phantom_surface(size, smooth);
  labelmesh::meshing::SimplifyOptions options;
  options.target_ratio = 0.1;
  options.check_self_intersections = state.range(2) != 0;
  std::int64_t after = 0;
  for (auto _ : state) {
    state.PauseTiming();
    SurfaceMesh mesh = input;
    state.ResumeTiming();
    auto report = labelmesh::meshing::simplify_surface(mesh, options);
    if (!report.ok()) {
      state.SkipWithError(report.status().message().c_str());
      return;
    }
    after = report->triangles_after;
    benchmark::DoNotOptimize(mesh.points.data());
  }
  const double n = static_cast<double>(input.triangles.size());
  state.counters["tris_in"] = n;
  state.counters["tris_out"] = static_cast<double>(after);
  state.counters["tris_per_s"] =
      benchmark::Counter(n * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_SimplifyLiver)
    ->ArgsProduct({{64, 128}, {0, 1}, {1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_SimplifyLiver)
    ->Args({320, 0, 1})
    ->Args({320, 1, 1})
    ->Args({320, 0, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
