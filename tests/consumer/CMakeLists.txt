# Installs this build into a scratch prefix and builds a tiny outside project against it with
# find_package(manip), proving the installed package config, headers and libraries work.
add_test(NAME install.consumer_project
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/project
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/scratch -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(install.consumer_project PROPERTIES LABELS install TIMEOUT 600)
