# End-to-end tests of the built executables: each tests/cli/test_*.cpp is its own GoogleTest program
# (so one tool's suite never blocks another's), labelled "cli". Tests find the tools through
# MANIP_TOOLS_DIR and write only under their own temporary folders.
file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS cli_tests)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  manip_warnings(${name})
  target_link_libraries(${name} PRIVATE manip_test_support manip)
  if(TARGET manip_formats)
    target_link_libraries(${name} PRIVATE manip_formats)
  endif()
  target_compile_definitions(${name} PRIVATE MANIP_TOOLS_DIR="${PROJECT_BINARY_DIR}/tools/")
  if(MANIP_TOOLS)
    add_dependencies(${name} ${MANIP_TOOLS})
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS cli DISCOVERY_TIMEOUT 60)
endforeach()
