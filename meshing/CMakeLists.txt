# meshing: validation, repair, simplification. CGAL lives here (PRIVATE).
find_package(CGAL REQUIRED)
find_package(TBB REQUIRED)
file(GLOB LABELMESH_MESHING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/simplify/*.cpp)
if(NOT LABELMESH_MESHING_SOURCES)  # module still empty: keep the build configurable
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp "")
  set(LABELMESH_MESHING_SOURCES ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp)
endif()
add_library(labelmesh_meshing ${LABELMESH_MESHING_SOURCES})
add_library(labelmesh::meshing ALIAS labelmesh_meshing)
target_include_directories(labelmesh_meshing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(labelmesh_meshing PUBLIC labelmesh_core PRIVATE CGAL::CGAL TBB::tbb)
