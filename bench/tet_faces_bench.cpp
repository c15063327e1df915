// Benchmarks of the passes over every face of a tet mesh after the sliver pass's input
// (phantom_tets.h): meshing::tet_interface_surface (report.json "agreement": the interface
// surface and the tet regions) and tetra::measure_tets (report.json "tets"). Argument: phantom
// size. Counter: tets per second.
#include <benchmark/benchmark.h>

#include "labelmesh/meshing/agreement.h"
#include "labelmesh/tetra/tet_quality.h"
#include "phantom_tets.h"

namespace {

void BM_TetInterfaceSurfaceLiver(benchmark::State& state) {
  const auto* input = labelmesh::bench::phantom_tets(static_cast<int>(state.range(0)));
  if (!input) {
    state.SkipWithError("the pipeline failed on the phantom");
    return;
  }
  for (auto _ : state) {
    std::vector<std::pair<labelmesh::Label, std::int64_t>> components;
    const labelmesh::SurfaceMesh s = labelmesh::meshing::tet_interface_surface(input->tets, &components);
    benchmark::DoNotOptimize(s.triangles.data());
  }
  state.counters["tets_per_s"] = benchmark::Counter(static_cast<double>(input->tets.tets.size()),
                                                    benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_TetInterfaceSurfaceLiver)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MeasureTetsLiver(benchmark::State& state) {
  const auto* input = labelmesh::bench::phantom_tets(static_cast<int>(state.range(0)));
  if (!input) {
    state.SkipWithError("the pipeline failed on the phantom");
    return;
  }
  for (auto _ : state) {
    const auto m = labelmesh::tetra::measure_tets(input->tets);
    benchmark::DoNotOptimize(m.min_dihedral_deg);
  }
  state.counters["tets_per_s"] = benchmark::Counter(static_cast<double>(input->tets.tets.size()),
                                                    benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_MeasureTetsLiver)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
