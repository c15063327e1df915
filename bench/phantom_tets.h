// The liver phantom's surface and tets as the default pipeline hands them to the sliver pass
// (pipelines::run_pipeline with the sliver pass and the agreement off), once per phantom size.
// Null when the pipeline fails. Shared by the tet benchmarks.
#pragma once

#include <map>

#include "labelmesh/core/phantom.h"
#include "labelmesh/pipelines/pipeline.h"

namespace labelmesh::bench {

inline const labelmesh::pipelines::PipelineResult* phantom_tets(int size) {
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

}  // namespace labelmesh::bench
