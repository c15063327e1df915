find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
if(bench_sources)
  add_executable(labelmesh_bench ${bench_sources})
  target_link_libraries(labelmesh_bench PRIVATE labelmesh_core labelmesh_meshing labelmesh_tetra labelmesh_pipelines
                        benchmark::benchmark benchmark::benchmark_main)
endif()
# The smoothing truth table: analytic phantoms, raw / smoothed / final surface against the truth.
add_executable(labelmesh_truth_table truth_table.cpp)
target_link_libraries(labelmesh_truth_table PRIVATE labelmesh_core labelmesh_pipelines)
