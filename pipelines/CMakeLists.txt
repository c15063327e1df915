# pipelines: the pipeline as a library, the CLI, presets and reports.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
file(GLOB LABELMESH_PIPELINES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/report/*.cpp)  # report/: report.html, one file per concern
list(FILTER LABELMESH_PIPELINES_SOURCES EXCLUDE REGEX ".*/(main|batch_command)\\.cpp$")  # CLI only
if(NOT LABELMESH_PIPELINES_SOURCES)  # module still empty: keep the build configurable
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp "")
  set(LABELMESH_PIPELINES_SOURCES ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp)
endif()
add_library(labelmesh_pipelines ${LABELMESH_PIPELINES_SOURCES})
add_library(labelmesh::pipelines ALIAS labelmesh_pipelines)
target_include_directories(labelmesh_pipelines PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(labelmesh_pipelines PUBLIC
  LABELMESH_VERSION="${PROJECT_VERSION}"
  LABELMESH_PRESET_DIR="${CMAKE_CURRENT_SOURCE_DIR}/presets"
  LABELMESH_WORKFLOW_DIR="${CMAKE_CURRENT_SOURCE_DIR}/workflow")
target_link_libraries(labelmesh_pipelines PUBLIC labelmesh_core labelmesh_meshing labelmesh_tetra labelmesh_io
                      PRIVATE nlohmann_json::nlohmann_json PkgConfig::TOMLPP)
add_executable(labelmesh ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/batch_command.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/src/huge_pages.cpp)
target_link_libraries(labelmesh PRIVATE labelmesh_pipelines CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS labelmesh RUNTIME DESTINATION bin)
install(DIRECTORY presets/ DESTINATION share/labelmesh/presets)
install(DIRECTORY workflow/ DESTINATION share/labelmesh/workflow)
