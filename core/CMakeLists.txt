# core: the paper's method. Standard library and TBB only.
find_package(TBB REQUIRED)
file(GLOB LABELMESH_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(labelmesh_core ${LABELMESH_CORE_SOURCES})
add_library(labelmesh::core ALIAS labelmesh_core)
target_include_directories(labelmesh_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(labelmesh_core PUBLIC Threads::Threads PRIVATE TBB::tbb)
