# One library per module (GUIDE section 1), so the module stack is enforced by the linker:
# a module can only include what it links. `manip::manip` is all of them.
add_library(manip_core INTERFACE)
target_include_directories(manip_core INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(manip_core INTERFACE Eigen3::Eigen)
target_compile_features(manip_core INTERFACE cxx_std_20)
set(MANIP_LIB_TARGETS manip_core)

# manip_module(NAME [DEPS target...]): library manip_NAME from lib/manip/NAME/*.cpp.
function(manip_module name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/manip/${name}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_library(manip_${name} ${sources})
  set_target_properties(manip_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME manip_${name})
  add_library(manip::${name} ALIAS manip_${name})
  manip_warnings(manip_${name})
  target_link_libraries(manip_${name} PUBLIC manip_core)
  foreach(dep IN LISTS ARG_DEPS)
    if(TARGET ${dep})
      target_link_libraries(manip_${name} PUBLIC ${dep})
    endif()
  endforeach()
  set(MANIP_LIB_TARGETS ${MANIP_LIB_TARGETS} manip_${name} PARENT_SCOPE)
endfunction()

manip_module(spd)
manip_module(kinematics DEPS manip_urdfdom)
manip_module(manipulability DEPS manip_kinematics manip_spd)
manip_module(learning DEPS manip_spd)
manip_module(control DEPS manip_manipulability manip_kinematics manip_spd)

add_library(manip INTERFACE)
add_library(manip::manip ALIAS manip)
target_link_libraries(manip INTERFACE ${MANIP_LIB_TARGETS})
set(MANIP_LIB_TARGETS ${MANIP_LIB_TARGETS} manip PARENT_SCOPE)
