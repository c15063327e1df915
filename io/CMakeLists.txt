# io: ITK readers and mesh writers. ITK lives here (PRIVATE).
# ITK's package config loads its HDF5 module, whose FindHDF5 try-compiles C code.
enable_language(C)
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIONIFTI ITKIONRRD ITKIOMeta
             ITKIOGDCM ITKImageIntensity)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)  # libpng: PNG pictures in report.html (encode_png)
file(GLOB LABELMESH_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT LABELMESH_IO_SOURCES)  # module still empty: keep the build configurable
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp "")
  set(LABELMESH_IO_SOURCES ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp)
endif()
add_library(labelmesh_io ${LABELMESH_IO_SOURCES})
add_library(labelmesh::io ALIAS labelmesh_io)
target_include_directories(labelmesh_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${ITK_INCLUDE_DIRS})
# ITKniftiio: ITK's bundled nifti_io, for the header check before ITK reads a NIfTI file
# (src/nifti_itk_check.cpp); a dependency of ITKIONIFTI that ITK_LIBRARIES does not list.
target_link_libraries(labelmesh_io PUBLIC labelmesh_core PRIVATE ${ITK_LIBRARIES} ITKniftiio ZLIB::ZLIB PNG::PNG)

# The io tests build their fixtures with ITK writers (every pixel type, a DICOM series) and zlib
# (gzip-encoded .seg.nrrd). This interface target carries those dependencies to io_tests only;
# it is attached after tests/CMakeLists.txt has created io_tests (deferred call below).
add_library(labelmesh_io_test_deps INTERFACE)
target_include_directories(labelmesh_io_test_deps INTERFACE ${ITK_INCLUDE_DIRS})
target_link_libraries(labelmesh_io_test_deps INTERFACE ${ITK_LIBRARIES} ZLIB::ZLIB)
function(labelmesh_io_attach_test_deps)
  if(TARGET io_tests)
    target_link_libraries(io_tests PRIVATE labelmesh_io_test_deps)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL labelmesh_io_attach_test_deps)
