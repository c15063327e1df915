# io: ITK readers and mesh writers. ITK lives here (PRIVATE).
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIONIFTI ITKIONRRD ITKIOMeta
             ITKIOGDCM ITKImageIntensity)
file(GLOB LABELMESH_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(labelmesh_io ${LABELMESH_IO_SOURCES})
add_library(labelmesh::io ALIAS labelmesh_io)
target_include_directories(labelmesh_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${ITK_INCLUDE_DIRS})
target_link_libraries(labelmesh_io PUBLIC labelmesh_core PRIVATE ${ITK_LIBRARIES})
