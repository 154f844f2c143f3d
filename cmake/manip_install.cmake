# `cmake --install`: the tools, the headers, the libraries and a package config, so another project can
# find_package(manip) and link manip::manip (and manip::formats for the file formats).
include(CMakePackageConfigHelpers)

set(manip_export_targets ${MANIP_LIB_TARGETS} manip_urdfdom)
if(TARGET manip_formats)
  list(APPEND manip_export_targets manip_formats)
endif()
install(TARGETS ${manip_export_targets} EXPORT manipTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS ${MANIP_TOOLS} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY lib/manip formats/manip DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp")

set(manip_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/manip)
install(EXPORT manipTargets NAMESPACE manip:: DESTINATION ${manip_cmake_dir})
configure_package_config_file(cmake/manipConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/manipConfig.cmake
  INSTALL_DESTINATION ${manip_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/manipConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/manipConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/manipConfigVersion.cmake
  DESTINATION ${manip_cmake_dir})
