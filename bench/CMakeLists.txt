find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(bench_sources)
  add_executable(labelmesh_bench ${bench_sources})
  target_link_libraries(labelmesh_bench PRIVATE labelmesh_core labelmesh_meshing labelmesh_tetra
                        benchmark::benchmark benchmark::benchmark_main)
endif()
