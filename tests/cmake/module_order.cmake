# The module order of cmake/SandrefModules.cmake (docs/architecture.md, "Modules"):
#   cmake -DSOURCE=<checkout> -DWORK=<scratch folder> -P module_order.cmake
# runs sandref_check_order in a child cmake on files written here and requires:
#   - a module that includes a module above it: the configure fails with exactly one error,
#     which names both modules and the file;
#   - an include of something that is no module, and a module outside the order: each fails
#     with its own message;
#   - a module that includes only modules below it: no error;
# and that the module table of docs/architecture.md lists SANDREF_MODULE_ORDER, in its order.
# With -DCASE=<module>:<file> it is the child: the check of that one file.
if(DEFINED CASE)
  include("${SOURCE}/cmake/SandrefModules.cmake")
  set(PROJECT_SOURCE_DIR "${WORK}")
  string(REPLACE ":" ";" parts "${CASE}")
  list(GET parts 0 module)
  list(GET parts 1 file)
  sandref_check_order(${module} "${WORK}/${file}")
  return()
endif()

file(REMOVE_RECURSE "${WORK}")
file(WRITE "${WORK}/src/scene/up.cpp"
     "#include \"sandref/core/types.h\"\n#include \"sandref/passes/frame.h\"\n")
file(WRITE "${WORK}/src/scene/down.cpp"
     "#include \"sandref/core/types.h\"\n#include \"sandref/texture/texture.h\"\n"
     "#include \"sandref/scene/scene.h\"\n#include <nlohmann/json.hpp>\n")
file(WRITE "${WORK}/src/scene/nosuch.cpp" "#include \"sandref/nosuch/thing.h\"\n")

# Runs the child on module:file; sets rc and err in the caller.
function(check_case case)
  execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE=${SOURCE} -DWORK=${WORK} -DCASE=${case}
                          -P "${CMAKE_CURRENT_FUNCTION_LIST_FILE}"
                  RESULT_VARIABLE r ERROR_VARIABLE e OUTPUT_QUIET)
  set(rc "${r}" PARENT_SCOPE)
  set(err "${e}" PARENT_SCOPE)
endfunction()

# Requires a failed check whose only error says `want`.
function(expect_error case want)
  check_case(${case})
  string(REGEX MATCHALL "CMake Error" errors "${err}")
  list(LENGTH errors n)
  string(REGEX REPLACE "[ \t\r\n]+" " " flat "${err}") # CMake wraps long messages
  string(FIND "${flat}" "${want}" at)
  if(rc EQUAL 0 OR NOT n EQUAL 1 OR at LESS 0)
    message(FATAL_ERROR "${case}: expected exit != 0 and one error saying\n  ${want}\n"
            "got exit ${rc} and ${n} errors:\n${err}")
  endif()
endfunction()

expect_error(scene:src/scene/up.cpp
             "module 'scene' includes module 'passes' (src/scene/up.cpp), which is not below it")
expect_error(scene:src/scene/nosuch.cpp "module 'scene' includes module 'nosuch'")
expect_error(nosuch:src/scene/down.cpp "module 'nosuch' has no place in SANDREF_MODULE_ORDER")
check_case(scene:src/scene/down.cpp)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "scene including core, texture and itself: exit ${rc}\n${err}")
endif()

# The docs' table, top to bottom, is the order (the last row, cli, is the executable).
include("${SOURCE}/cmake/SandrefModules.cmake")
file(STRINGS "${SOURCE}/docs/architecture.md" rows REGEX "^\\| `[a-z_]+` \\|")
set(listed)
foreach(row IN LISTS rows)
  string(REGEX REPLACE "^\\| `([a-z_]+)` \\|.*" "\\1" m "${row}")
  if(NOT m STREQUAL "cli")
    list(APPEND listed ${m})
  endif()
endforeach()
if(NOT "${listed}" STREQUAL "${SANDREF_MODULE_ORDER}")
  message(FATAL_ERROR "docs/architecture.md lists the modules [${listed}], "
          "SANDREF_MODULE_ORDER is [${SANDREF_MODULE_ORDER}]")
endif()
message("module order: 4 cases as expected, docs/architecture.md lists the order")
