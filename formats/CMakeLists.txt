# Reading and writing the toolkit's files (HDF5, JSON, CSV): library manip_formats.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/manip/formats/*.cpp)
if(sources)
  add_library(manip_formats ${sources})
  set_target_properties(manip_formats PROPERTIES EXPORT_NAME formats)
  add_library(manip::formats ALIAS manip_formats)
  manip_warnings(manip_formats)
  manip_unity(manip_formats)
  target_include_directories(manip_formats PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_include_directories(manip_formats SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(manip_formats PUBLIC manip nlohmann_json::nlohmann_json
    PRIVATE ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
  target_compile_definitions(manip_formats PRIVATE ${HDF5_DEFINITIONS})
endif()
