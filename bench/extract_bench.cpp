// Benchmarks of the core stages on the liver phantom: extraction (Algorithms 1 and 2), node
// classification included, and constrained Taubin smoothing with the default options.
//   ./build/bench/labelmesh_bench --benchmark_filter='Extract|Smooth'
#include <benchmark/benchmark.h>

#include "labelmesh/core/extract_surface.h"
#include "labelmesh/core/phantom.h"
#include "labelmesh/core/smooth.h"

namespace {

using namespace labelmesh;

void BM_ExtractPhantom(benchmark::State& state) {
  const LabelVolume v = core::make_liver_phantom(static_cast<int>(state.range(0)));
  core::ExtractOptions o;
  o.threads = static_cast<int>(state.range(1));
  std::size_t triangles = 0;
  for (auto _ : state) {
    auto m = core::extract_surface(v, o);
    triangles = m->triangles.size();
    benchmark::DoNotOptimize(m->points.data());
  }
  state.counters["triangles"] = static_cast<double>(triangles);
  state.counters["voxels/s"] = benchmark::Counter(static_cast<double>(v.voxel_count()) * state.iterations(),
                                                  benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ExtractPhantom)->Args({128, 1})->Args({256, 1})->Args({256, 2})->Unit(benchmark::kMillisecond);

void BM_SmoothPhantom(benchmark::State& state) {
  const LabelVolume v = core::make_liver_phantom(static_cast<int>(state.range(0)));
  const SurfaceMesh raw = core::extract_surface(v).value();
  core::SmoothOptions o;
  o.threads = static_cast<int>(state.range(1));
  SurfaceMesh m = raw;
  for (auto _ : state) {
    state.PauseTiming();
    m.points = raw.points;
    state.ResumeTiming();
    benchmark::DoNotOptimize(core::smooth_surface(m, o).ok());
  }
  state.counters["vertices"] = static_cast<double>(raw.points.size());
}
BENCHMARK(BM_SmoothPhantom)->Args({256, 1})->Args({256, 2})->Unit(benchmark::kMillisecond);

}  // namespace
