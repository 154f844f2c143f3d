# orocos-kdl as an independent oracle for the kinematics module (forward kinematics, Jacobian, dJ/dq,
# joint-space inertia); manip_kdl_chain (tests/CMakeLists.txt) builds the KDL chain of a Robot.
add_executable(test_kdl test_kdl.cpp)
manip_warnings(test_kdl)
target_link_libraries(test_kdl PRIVATE manip_test_models manip_kdl_chain)
gtest_discover_tests(test_kdl PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
