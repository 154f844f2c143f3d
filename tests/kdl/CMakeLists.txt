# orocos-kdl as an independent oracle for the kinematics module (forward kinematics, Jacobian, dJ/dq,
# joint-space inertia). KDL exports old-style variables only: wrapped here, for this test alone.
find_package(orocos_kdl REQUIRED)
add_executable(test_kdl test_kdl.cpp)
manip_warnings(test_kdl)
target_include_directories(test_kdl SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(test_kdl PRIVATE manip_test_models ${orocos_kdl_LIBRARIES})
gtest_discover_tests(test_kdl PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
