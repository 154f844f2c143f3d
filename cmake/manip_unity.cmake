# Unity builds (issue 20: CI under 15 minutes on 2 cores). manip_unity(TARGET) compiles TARGET's .cpp files
# in batches of up to MANIP_UNITY_BATCH files (CMake's UNITY_BUILD): each batch is one translation unit, so
# Eigen's and GoogleTest's headers are parsed, and every template the files share is instantiated and
# optimised, once per batch instead of once per file. scripts/test.sh (CI) and scripts/fuzz.sh build with
# -DMANIP_UNITY=ON; the default (OFF) compiles each file alone, which keeps edit-compile cycles and ccache hits
# per file and checks that every file includes what it uses.
#
# The files of a batch share one translation unit, and so their anonymous namespaces. The rule that keeps a
# file from changing the meaning of another one: a file is compiled alone (outside the batches, with a
# configure message naming it and why) when
#   1. it has a using-directive (`using namespace`) or a macro (#define), which would reach the files after
#      it, or
#   2. its anonymous namespace (or a `static` at file scope) defines a name that another file of the target
#      also defines (an internal helper `require_size` in two files would overload or redefine each other),
#      or that another file gives a type local to a function (`struct Case` in a test body: -Wshadow).
# The scan reads definitions at column 0, as clang-format writes them (a free function, a constant or a
# type, whose name comes before its `(`, `=`, `{`, `;` or `[`). Aliases (`using Name = ...`) are not
# scanned: the same alias twice is allowed, two different ones are a compile error. A collision the scan
# misses is a redefinition, which the compiler rejects. Prefer a name that says what the helper does, or
# one helper shared through a header, to the lost batching.
option(MANIP_UNITY "Compile the libraries, formats, tools/common and test programs in unity batches" OFF)
set(MANIP_UNITY_BATCH 8 CACHE STRING "Source files per unity batch")

# Sets out_internal to the names defined in path's anonymous namespaces or as file-scope statics, out_all to
# every name defined at column 0, and out_leak to its first using-directive or macro line (empty if none).
function(manip_unity_scan path out_internal out_all out_leak)
  file(STRINGS ${path} lines
       REGEX "^([A-Za-z_}]|#[ \t]*define|[ \t]+using[ \t]+namespace|[ \t]+(struct|class)[ \t]+[A-Za-z_])")
  set(anonymous OFF)
  set(internal "")
  set(all "")
  set(leak "")
  foreach(line IN LISTS lines)
    if(line MATCHES "^(#[ \t]*define|[ \t]*using[ \t]+namespace)")
      if(NOT leak)
        set(leak "${line}")
      endif()
      continue()
    elseif(line MATCHES "^namespace[ \t]*{")
      set(anonymous ON)
      continue()
    elseif(line MATCHES "^}[ \t]*//[ \t]*namespace[ \t]*$")
      set(anonymous OFF)
      continue()
    elseif(line MATCHES "^[ \t]+(struct|class)[ \t]+([A-Za-z_][A-Za-z0-9_]*)[ \t]*[{:]")
      list(APPEND all ${CMAKE_MATCH_2})  # a local type, which -Wshadow sets against another file's global one
      continue()
    elseif(line MATCHES "^[ \t]")
      continue()
    elseif(line MATCHES "^(TEST|TYPED_TEST|INSTANTIATE|namespace|template|return|typedef|static_assert|extern|}|using)")
      continue()
    endif()
    set(name "")
    if(line MATCHES "^(struct|class|enum class|enum struct|enum|union)[ \t]+([A-Za-z_][A-Za-z0-9_]*)")
      set(name ${CMAKE_MATCH_2})
    elseif(line MATCHES "^[A-Za-z_][^=;({]*[ \t*&]([A-Za-z_][A-Za-z0-9_]*)[ \t]*[(={;[]")
      set(name ${CMAKE_MATCH_1})
    endif()
    if(name STREQUAL "" OR name STREQUAL "operator")
      continue()
    endif()
    list(APPEND all ${name})
    if(anonymous OR line MATCHES "^static[ \t]")
      list(APPEND internal ${name})
    endif()
  endforeach()
  list(REMOVE_DUPLICATES internal)
  list(REMOVE_DUPLICATES all)
  set(${out_internal} "${internal}" PARENT_SCOPE)
  set(${out_all} "${all}" PARENT_SCOPE)
  set(${out_leak} "${leak}" PARENT_SCOPE)
endfunction()

# manip_unity(TARGET): unity batches for TARGET's .cpp sources, each file checked against the rule above.
function(manip_unity target)
  get_target_property(sources ${target} SOURCES)
  list(FILTER sources INCLUDE REGEX "\\.cpp$")
  list(LENGTH sources count)
  if(NOT MANIP_UNITY OR count LESS 2)
    return()
  endif()
  get_target_property(dir ${target} SOURCE_DIR)
  set(batched_internal "")  # names of the batched files so far
  set(batched_all "")
  foreach(src IN LISTS sources)
    cmake_path(ABSOLUTE_PATH src BASE_DIRECTORY ${dir} OUTPUT_VARIABLE path)
    cmake_path(RELATIVE_PATH path BASE_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE shown)
    manip_unity_scan(${path} internal all leak)
    set(why "")
    if(leak)
      set(why "'${leak}' would reach the files after it")
    else()
      foreach(name IN LISTS internal)
        if(name IN_LIST batched_all)
          set(why "its internal '${name}' is defined by another file of ${target}")
          break()
        endif()
      endforeach()
      foreach(name IN LISTS all)
        if(NOT why AND name IN_LIST batched_internal)
          set(why "'${name}' is an internal name of another file of ${target}")
        endif()
      endforeach()
    endif()
    if(why)
      message(STATUS "unity build of ${target}: ${shown} is compiled alone: ${why} (cmake/manip_unity.cmake)")
      set_source_files_properties(${path} TARGET_DIRECTORY ${target} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
    else()
      list(APPEND batched_internal ${internal})
      list(APPEND batched_all ${all})
    endif()
  endforeach()
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${MANIP_UNITY_BATCH})
endfunction()
