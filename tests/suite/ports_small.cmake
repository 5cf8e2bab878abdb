# The shipped port suite at its small size (docs/suites.md, "The port suite"):
#   cmake -DSANDREF=... -DSANDREF_GL=... -DSOURCE=... -DWORK=... -P ports_small.cmake
# runs `sandref suite run suites/ports.json --filter small` on a fresh cache and requires exit 0
# and one PASS per shipped scene and sampling mode, nothing else. Prints SANDREF_GL_SKIP (ctest:
# skipped) when sandref-gl cannot start an OpenGL 4.5 context (its exit status 3).
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
execute_process(COMMAND "${SANDREF_GL}" render "${SOURCE}/scenes/dunes.json" --width 16
                        --height 9 -q -o "${WORK}/probe.exr"
                RESULT_VARIABLE gl ERROR_VARIABLE gl_err)
if(gl EQUAL 3)
  message("SANDREF_GL_SKIP: ${gl_err}")
  return()
endif()
get_filename_component(gl_dir "${SANDREF_GL}" DIRECTORY)
execute_process(COMMAND ${CMAKE_COMMAND} -E env "PATH=${gl_dir}:$ENV{PATH}"
                        "${SANDREF}" suite run "${SOURCE}/suites/ports.json" --filter small
                        --out "${WORK}/run" --cache "${WORK}/cache" --jobs 2
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "sandref suite run exited ${rc}, expected 0")
endif()
file(GLOB scenes "${SOURCE}/scenes/*.json")
list(LENGTH scenes n_scenes)
math(EXPR want "${n_scenes} * 3")
file(READ "${WORK}/run/results.json" results)
foreach(k PASS FAIL XFAIL ERROR total)
  string(JSON n_${k} GET "${results}" counts ${k})
endforeach()
if(NOT n_PASS EQUAL want OR NOT n_total EQUAL want OR NOT n_FAIL EQUAL 0 OR NOT n_ERROR EQUAL 0
   OR NOT n_XFAIL EQUAL 0)
  message(FATAL_ERROR "expected ${want} cases, all PASS (${n_scenes} scenes x 3 modes); got "
                      "PASS ${n_PASS}, FAIL ${n_FAIL}, XFAIL ${n_XFAIL}, ERROR ${n_ERROR} of "
                      "${n_total}")
endif()
file(GLOB_RECURSE left "${WORK}/run/.*" "${WORK}/cache/.*")
if(left)
  message(FATAL_ERROR "temporaries left behind: ${left}")
endif()
message("ports.json small: ${n_PASS} of ${n_total} PASS")
