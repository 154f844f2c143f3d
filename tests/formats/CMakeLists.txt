# Format round-trips and strict-reader tests. Own CMakeLists (instead of the automatic test_NAME rule) because
# the tests also write deliberately broken HDF5 files through the HDF5 C API, and run /usr/bin/python3 + h5py.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(test_formats ${sources})
manip_warnings(test_formats)
manip_unity(test_formats)
target_include_directories(test_formats SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(test_formats PRIVATE manip_formats manip_test_support ${HDF5_LIBRARIES})
target_compile_definitions(test_formats PRIVATE ${HDF5_DEFINITIONS} MANIP_PYTHON="/usr/bin/python3")
gtest_discover_tests(test_formats PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
