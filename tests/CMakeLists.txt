# Every folder under tests/ is one suite. A folder with its own CMakeLists.txt (bench, cli, consumer,
# fuzz) builds itself; any other folder NAME becomes the GoogleTest executable test_NAME, linked to the
# module it tests (manip_NAME, or manip_formats for formats), labelled "unit".
find_package(GTest REQUIRED)
include(GoogleTest)

# The tests' own code (set-up, comparisons, finite differences) is compiled at -O1 in the optimised builds;
# the code under test (lib/, formats/, tools/) keeps the build type's flags, and so do the benchmarks
# (tests/bench). test_kinematics.cpp: 21 CPU s at -O1, 29 at -O2, 30 at -O3 (g++ 12). At -O1 g++ 12 reports
# a false maybe-uninitialized in Eigen's destructor under std::optional (test_manip_fit_regress.cpp), and
# so does the sanitizer build (-O1, ASan) in std::regex's std::function (test_kinematics): in the tests'
# own code that warning stays a warning (a g++ option: clang, in the fuzz build, has no such warning and
# refuses the flag).
add_compile_options($<$<CONFIG:Release,RelWithDebInfo,MinSizeRel>:-O1>
  $<$<CXX_COMPILER_ID:GNU>:-Wno-error=maybe-uninitialized>)

add_library(manip_test_support INTERFACE)
target_compile_definitions(manip_test_support INTERFACE
  MANIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MANIP_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_include_directories(manip_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(manip_test_support INTERFACE GTest::gtest_main)

# Test helpers whose bodies instantiate Eigen's SVD, compiled once instead of in every test file that
# includes kinematics_test_models.hpp (it made each such file several seconds slower to compile).
add_library(manip_test_models STATIC support/kinematics_test_models.cpp)
manip_warnings(manip_test_models)
target_link_libraries(manip_test_models PUBLIC manip_kinematics manip_test_support)
set(suites_using_test_models kinematics manipulability)

# The counting allocator's replacements of operator new and malloc, once per test program that counts
# (support/counting_allocator.hpp): the suites outside the sanitizer tree, and test_release.
add_library(manip_counting_allocator OBJECT support/counting_allocator.cpp)
target_include_directories(manip_counting_allocator PUBLIC support)

# orocos-kdl, the independent peer of the kinematics module (tests/kdl, tests/bench/bench_kdl.cpp): it exports
# old-style variables only, wrapped here once with the KDL chain of a Robot (support/kdl_chain.hpp).
find_package(orocos_kdl REQUIRED)
add_library(manip_kdl_chain STATIC support/kdl_chain.cpp)
manip_warnings(manip_kdl_chain)
target_include_directories(manip_kdl_chain SYSTEM PUBLIC ${orocos_kdl_INCLUDE_DIRS})
target_include_directories(manip_kdl_chain PUBLIC support)
target_link_libraries(manip_kdl_chain PUBLIC manip_kinematics ${orocos_kdl_LIBRARIES})

# All unit-test executables, so the sanitizer build can build just them.
add_custom_target(unit_tests)
# Unit-test suites: the folders without their own CMakeLists.txt, and these two.
set(unit_suites_with_own_lists formats kdl)

# Unit-test files that run in the Release tree only (scripts/test.sh builds them into test_release there and
# leaves them out of the sanitizer tree): the allocation tests, which skip under the sanitizers (malloc is
# theirs), and the EM property tests over many data sets, 200 CPU s under the sanitizers against 6 s in
# Release, whose code the other learning tests run under the sanitizers.
set(release_tree_sources control/test_allocation.cpp learning/test_allocation.cpp
    manipulability/test_allocations.cpp learning/test_paper_em.cpp learning/test_em_properties.cpp)
list(TRANSFORM release_tree_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
if(NOT MANIP_UNIT_TESTS)
  add_executable(test_release ${release_tree_sources} control/test_support.cpp)
  manip_warnings(test_release)
  manip_unity(test_release)
  target_include_directories(test_release PRIVATE control learning)
  target_link_libraries(test_release PRIVATE manip manip_test_support manip_test_models manip_counting_allocator)
  gtest_discover_tests(test_release PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endif()

file(GLOB suites LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(suite IN LISTS suites)
  set(dir ${CMAKE_CURRENT_SOURCE_DIR}/${suite})
  if(NOT IS_DIRECTORY ${dir} OR suite STREQUAL "support")
    continue()
  endif()
  if(NOT MANIP_UNIT_TESTS AND (suite IN_LIST unit_suites_with_own_lists OR NOT EXISTS ${dir}/CMakeLists.txt))
    continue()
  endif()
  if(EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${suite})
    if(TARGET test_${suite})
      add_dependencies(unit_tests test_${suite})
    endif()
    continue()
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/*.cpp)
  if(MANIP_SANITIZE)
    list(REMOVE_ITEM sources ${release_tree_sources})
  endif()
  if(NOT sources)
    continue()
  endif()
  add_executable(test_${suite} ${sources})
  manip_warnings(test_${suite})
  manip_unity(test_${suite})
  if(TARGET manip_${suite})
    target_link_libraries(test_${suite} PRIVATE manip_${suite})
  else()
    target_link_libraries(test_${suite} PRIVATE manip)
  endif()
  target_link_libraries(test_${suite} PRIVATE manip_test_support)
  if(suite IN_LIST suites_using_test_models)
    target_link_libraries(test_${suite} PRIVATE manip_test_models)
  endif()
  if(NOT MANIP_SANITIZE)  # a suite with allocation tests (release_tree_sources) counts allocations
    target_link_libraries(test_${suite} PRIVATE manip_counting_allocator)
  endif()
  gtest_discover_tests(test_${suite} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
  add_dependencies(unit_tests test_${suite})
endforeach()
