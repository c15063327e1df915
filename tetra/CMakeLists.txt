# tetra: the TetGen 1.5 adapter, the only code that includes tetgen.h (PRIVATE).
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
find_library(TETGEN_LIBRARY NAMES tet REQUIRED)
file(GLOB LABELMESH_TETRA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT LABELMESH_TETRA_SOURCES)  # module still empty: keep the build configurable
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp "")
  set(LABELMESH_TETRA_SOURCES ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp)
endif()
add_library(labelmesh_tetra ${LABELMESH_TETRA_SOURCES})
add_library(labelmesh::tetra ALIAS labelmesh_tetra)
target_include_directories(labelmesh_tetra PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                           PRIVATE ${TETGEN_INCLUDE_DIR})
target_compile_definitions(labelmesh_tetra PRIVATE TETLIBRARY)
target_link_libraries(labelmesh_tetra PUBLIC labelmesh_core PRIVATE ${TETGEN_LIBRARY})
# CGAL (header-only here) for the sliver pass (tetrahedral remeshing), PRIVATE like TetGen.
find_package(CGAL REQUIRED)
target_link_libraries(labelmesh_tetra PRIVATE CGAL::CGAL)
