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
# Anchors for bench/compare.sh: CGAL Mesh_3 on the labelled image (CGAL and TBB are dependencies
# already), and meshoptimizer's simplifier when its Debian package is installed (optional:
# apt-get install libmeshoptimizer-dev).
find_package(CGAL REQUIRED)
find_package(TBB REQUIRED)
add_executable(labelmesh_mesh3_anchor mesh3_anchor.cpp)
target_compile_definitions(labelmesh_mesh3_anchor PRIVATE CGAL_LINKED_WITH_TBB CGAL_CONCURRENT_MESH_3)
target_link_libraries(labelmesh_mesh3_anchor PRIVATE labelmesh_io labelmesh_tetra CGAL::CGAL TBB::tbb TBB::tbbmalloc)
find_path(MESHOPTIMIZER_INCLUDE_DIR meshoptimizer.h)
find_library(MESHOPTIMIZER_LIBRARY meshoptimizer)
if(MESHOPTIMIZER_INCLUDE_DIR AND MESHOPTIMIZER_LIBRARY)
  add_executable(labelmesh_meshopt_anchor meshopt_anchor.cpp)
  target_include_directories(labelmesh_meshopt_anchor PRIVATE ${MESHOPTIMIZER_INCLUDE_DIR})
  target_link_libraries(labelmesh_meshopt_anchor PRIVATE labelmesh_io ${MESHOPTIMIZER_LIBRARY})
endif()
