// The liver phantom's surface and tets as the default pipeline hands them to the sliver pass
// (pipelines::run_pipeline with the sliver pass and the agreement off), once per phantom size
// (the benchmark's first argument). Null, with the benchmark skipped, when the pipeline fails.
// Shared by the tet benchmarks, with their tets-per-second counter.
#pragma once

#include <benchmark/benchmark.h>

#include <map>

#include "labelmesh/core/phantom.h"
#include "labelmesh/pipelines/pipeline.h"

namespace labelmesh::bench {

inline const labelmesh::pipelines::PipelineResult* phantom_tets(benchmark::State& state) {
  static std::map<int, labelmesh::pipelines::PipelineResult> cache;
  const int size = static_cast<int>(state.range(0));
  auto it = cache.find(size);
  if (it != cache.end()) return &it->second;
  labelmesh::pipelines::PipelineOptions options;
  options.sliver_pass = false;
  options.agreement = false;
  auto result = labelmesh::pipelines::run_pipeline(labelmesh::core::make_liver_phantom(size), {}, options);
  if (!result.ok()) {
    state.SkipWithError("the pipeline failed on the phantom");
    return nullptr;
  }
  return &cache.emplace(size, std::move(result).value()).first->second;
}

// Counter "tets_per_s": `tets` per iteration.
inline void count_tets_per_second(benchmark::State& state, std::size_t tets) {
  state.counters["tets_per_s"] =
      benchmark::Counter(static_cast<double>(tets), benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace labelmesh::bench
