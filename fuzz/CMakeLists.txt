# libFuzzer harnesses (LABELMESH_FUZZ=ON, clang): our real readers on arbitrary bytes.
# Run one:   build-fuzz/fuzz/fuzz_nifti -max_total_time=30 fuzz/corpus/nifti
# Seeds are in fuzz/corpus/<harness>/; crashes found become tests in tests/io/fuzz_regression_test.cpp.
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)

# Debian's ITK headers refuse clang; see itk_clang_prelude.h.
target_compile_options(labelmesh_io PRIVATE -include ${CMAKE_CURRENT_SOURCE_DIR}/itk_clang_prelude.h)

function(labelmesh_fuzzer name ext kind)
  add_executable(fuzz_${name} fuzz_file_reader.cpp)
  target_compile_definitions(fuzz_${name} PRIVATE LABELMESH_FUZZ_EXT="${ext}" ${kind})
  target_link_libraries(fuzz_${name} PRIVATE labelmesh_io)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/pipelines/include)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endfunction()

labelmesh_fuzzer(nifti ".nii" LABELMESH_FUZZ_IMAGE)
labelmesh_fuzzer(nrrd ".nrrd" LABELMESH_FUZZ_IMAGE)
labelmesh_fuzzer(seg_nrrd ".seg.nrrd" LABELMESH_FUZZ_IMAGE)
labelmesh_fuzzer(metaimage ".mha" LABELMESH_FUZZ_IMAGE)
labelmesh_fuzzer(label_table ".txt" LABELMESH_FUZZ_LABEL_TABLE)
# The config reader alone (pipelines/src/config.cpp), without the meshing libraries it does not use.
labelmesh_fuzzer(config ".toml" LABELMESH_FUZZ_CONFIG)
target_sources(fuzz_config PRIVATE ${PROJECT_SOURCE_DIR}/pipelines/src/config.cpp)
target_compile_definitions(fuzz_config PRIVATE LABELMESH_PRESET_DIR="${PROJECT_SOURCE_DIR}/pipelines/presets")
target_link_libraries(fuzz_config PRIVATE nlohmann_json::nlohmann_json PkgConfig::TOMLPP)

# Contact resolution and extraction on small volumes made from the bytes (core only).
add_executable(fuzz_contacts fuzz_contacts.cpp)
target_link_libraries(fuzz_contacts PRIVATE labelmesh_core)
target_include_directories(fuzz_contacts PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # contact_replay.h
target_link_options(fuzz_contacts PRIVATE -fsanitize=fuzzer)
