cmake_minimum_required(VERSION 3.25)
# C is enabled because FindHDF5 compiles a C probe.
project(manip VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MANIP_BUILD_TESTS "Build the tests" ON)
option(MANIP_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# OFF: of the unit-test suites only the files that cannot or need not run under the sanitizers
# (test_release, tests/CMakeLists.txt), for a tree whose other unit tests run in the sanitizer tree
# (scripts/test.sh: every test runs once).
option(MANIP_UNIT_TESTS "Build the unit-test suites" ON)
option(MANIP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(MANIP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(cmake/manip_warnings.cmake)
include(cmake/manip_unity.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(TBB REQUIRED)

# urdfdom exports old-style variables only: wrap them once.
add_library(manip_urdfdom INTERFACE)
target_include_directories(manip_urdfdom SYSTEM INTERFACE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(manip_urdfdom INTERFACE ${urdfdom_LIBRARIES})

add_subdirectory(lib)
add_subdirectory(formats)
add_subdirectory(tools)

if(MANIP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(cmake/manip_install.cmake)
