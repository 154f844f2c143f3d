# libFuzzer targets for the readers of untrusted input: the model JSON reader, the CSV importer, the
# trajectory-file (HDF5) reader and the URDF loader. libFuzzer needs clang, so they are built only in the
# clang sanitizer tree of scripts/build-sanitize.sh (-DMANIP_BUILD_FUZZ=ON, target fuzz_targets), which also
# builds the unit tests there; the main g++ build skips this folder. The two text readers compile their
# formats/ sources directly (no HDF5, no robot modules) and link manip_spd for the SPD checks; all run under
# AddressSanitizer + UBSan (-DMANIP_SANITIZE=ON).
option(MANIP_BUILD_FUZZ "Build the libFuzzer targets (clang only; see scripts/build-sanitize.sh)" OFF)
if(NOT MANIP_BUILD_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "MANIP_BUILD_FUZZ needs clang++ for libFuzzer (CXX=clang++)")
endif()

# libFuzzer's coverage instrumentation (trace-cmp on every comparison) only where the targets parse: the
# formats and kinematics libraries. Everywhere else it would only slow the sanitizer tree's unit tests (the EM
# tests of manip_learning ran 90 times slower than in Release with it).
target_compile_options(manip_formats PRIVATE -fsanitize=fuzzer-no-link)
target_compile_options(manip_kinematics PRIVATE -fsanitize=fuzzer-no-link)

set(formats ${PROJECT_SOURCE_DIR}/formats/manip/formats)
add_library(manip_fuzz_text_readers STATIC
  ${formats}/model_file.cpp ${formats}/csv_import.cpp ${formats}/csv_table.cpp ${formats}/validation.cpp ${formats}/atomic_file.cpp
  ${formats}/text_file.cpp)
manip_warnings(manip_fuzz_text_readers)
target_compile_options(manip_fuzz_text_readers PRIVATE -fsanitize=fuzzer-no-link)
target_include_directories(manip_fuzz_text_readers PUBLIC ${PROJECT_SOURCE_DIR}/formats)
target_link_libraries(manip_fuzz_text_readers PUBLIC manip_spd nlohmann_json::nlohmann_json)

add_custom_target(fuzz_targets)

# manip_fuzzer(NAME LIBRARIES...): the libFuzzer executable of NAME.cpp, part of fuzz_targets.
function(manip_fuzzer name)
  add_executable(${name} ${name}.cpp)
  manip_warnings(${name})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARGN})
  add_dependencies(fuzz_targets ${name})
endfunction()

manip_fuzzer(fuzz_model_reader manip_fuzz_text_readers)
manip_fuzzer(fuzz_csv_import manip_fuzz_text_readers)
# The binary and robot readers need their libraries: the HDF5 reader (manip_formats) and the URDF loader
# (manip_kinematics, urdfdom).
manip_fuzzer(fuzz_trajectory_reader manip_formats)
manip_fuzzer(fuzz_urdf_loader manip_kinematics)
