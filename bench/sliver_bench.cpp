// Benchmark of tetra::remove_slivers (the insertion method, the default) on the liver phantom's
// tets as the default pipeline hands them over (phantom_tets.h), the pass alone timed.
// Argument: phantom size (256 gives 0.55 M tets). Counters: tets, bad tets before and after
// (outside 15-160 degrees), tets per second.
#include <benchmark/benchmark.h>

#include "labelmesh/tetra/sliver_pass.h"
#include "phantom_tets.h"

namespace {

void BM_SliverPassLiver(benchmark::State& state) {
  const auto* input = labelmesh::bench::phantom_tets(state);
  if (!input) return;
  const labelmesh::tetra::SliverPassOptions options;
  labelmesh::tetra::SliverPassReport report;
  for (auto _ : state) {
    auto out = labelmesh::tetra::remove_slivers(input->surface, input->tets, options, &report);
    if (!out.ok()) {
      state.SkipWithError(out.status().message().c_str());
      return;
    }
    benchmark::DoNotOptimize(out->tets.data());
  }
  state.counters["tets"] = static_cast<double>(report.tets_before);
  state.counters["bad_before"] = static_cast<double>(report.bad_before);
  state.counters["bad_after"] = static_cast<double>(report.bad_after);
  labelmesh::bench::count_tets_per_second(state, input->tets.tets.size());
}
BENCHMARK(BM_SliverPassLiver)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
