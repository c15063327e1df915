# One GoogleTest executable per module: tests/<module>/*_test.cpp.
find_package(GTest REQUIRED)
include(GoogleTest)

set(LABELMESH_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)
find_program(LABELMESH_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)

foreach(module core meshing tetra io pipelines)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(sources)
    add_executable(${module}_tests ${sources})
    target_link_libraries(${module}_tests PRIVATE labelmesh_${module} GTest::gtest GTest::gtest_main)
    target_include_directories(${module}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${module}_tests PRIVATE
      LABELMESH_TEST_DATA_DIR="${LABELMESH_TEST_DATA_DIR}"
      LABELMESH_SYSTEM_PYTHON="${LABELMESH_SYSTEM_PYTHON}"
      LABELMESH_CLI="$<TARGET_FILE:labelmesh>")
    gtest_discover_tests(${module}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
  endif()
endforeach()

# The tet tests smooth and repair surfaces as the pipeline does.
if(TARGET tetra_tests)
  target_link_libraries(tetra_tests PRIVATE labelmesh_meshing)
  # ... and check the conformity predicate (tetra/src/conformity.h) on its own.
  target_include_directories(tetra_tests PRIVATE ${PROJECT_SOURCE_DIR}/tetra/src)
endif()

if(TARGET pipelines_tests)
  find_package(nlohmann_json REQUIRED)
  find_package(ZLIB REQUIRED)
  target_link_libraries(pipelines_tests PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB)
  add_dependencies(pipelines_tests labelmesh)
endif()

# The meshing tests check some internal parts (the broad phase of the self-intersection check)
# on their own.
if(TARGET meshing_tests)
  target_include_directories(meshing_tests PRIVATE ${PROJECT_SOURCE_DIR}/meshing/src)
endif()
