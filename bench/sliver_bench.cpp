// Benchmark of tetra::remove_slivers (the insertion method, the default) on the liver phantom's
// tets as the default pipeline hands them over: pipelines::run_pipeline with the sliver pass and
// the agreement off, once per phantom size, then the pass alone, timed. Argument: phantom size
// (256 gives about 0.8 M tets). Counters: tets, bad tets before and after (outside 15-160
// degrees), tets per second.
#include <benchmark/benchmark.h>

#include <map>

#include "labelmesh/core/phantom.h"
#include "labelmesh/pipelines/pipeline.h"
#include "labelmesh/tetra/sliver_pass.h"

namespace {

const labelmesh::pipelines::PipelineResult* phantom_tets(int size) {
  static std::map<int, labelmesh::pipelines::PipelineResult> cache;
  auto it = cache.find(size);
  if (it != cache.end()) return &it->second;
  labelmesh::pipelines::PipelineOptions options;
  options.sliver_pass = false;
  options.agreement = false;
  auto result = labelmesh::pipelines::run_pipeline(labelmesh::core::make_liver_phantom(size), {}, options);
  if (!result.ok()) return nullptr;
  return &cache.emplace(size, std::move(result).value()).first->second;
}

void BM_SliverPassLiver(benchmark::State& state) {
  const auto* input = phantom_tets(static_cast<int>(state.range(0)));
  if (!input) {
    state.SkipWithError("the pipeline failed on the phantom");
    return;
  }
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
  state.counters["tets_per_s"] =
      benchmark::Counter(static_cast<double>(report.tets_before), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SliverPassLiver)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
