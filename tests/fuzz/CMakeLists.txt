# libFuzzer targets for the readers of untrusted text: the model JSON reader and the CSV importer. libFuzzer
# needs clang, so they are built only in the separate clang build of scripts/fuzz.sh (-DMANIP_BUILD_FUZZ=ON);
# the main g++ build skips this folder. They compile the text readers of formats/ directly (no HDF5, no robot
# modules), link manip_spd for the SPD checks, and run under AddressSanitizer + UBSan (-DMANIP_SANITIZE=ON).
option(MANIP_BUILD_FUZZ "Build the libFuzzer targets (clang only; see scripts/fuzz.sh)" OFF)
if(NOT MANIP_BUILD_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "MANIP_BUILD_FUZZ needs clang++ for libFuzzer (CXX=clang++)")
endif()

set(formats ${PROJECT_SOURCE_DIR}/formats/manip/formats)
add_library(manip_fuzz_text_readers STATIC
  ${formats}/model_file.cpp ${formats}/csv_import.cpp ${formats}/validation.cpp ${formats}/atomic_file.cpp
  ${formats}/text_file.cpp)
manip_warnings(manip_fuzz_text_readers)
target_include_directories(manip_fuzz_text_readers PUBLIC ${PROJECT_SOURCE_DIR}/formats)
target_link_libraries(manip_fuzz_text_readers PUBLIC manip_spd nlohmann_json::nlohmann_json)

file(GLOB fuzzers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src IN LISTS fuzzers)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  manip_warnings(${name})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE manip_fuzz_text_readers)
endforeach()
