# Fuzz targets for the input readers (scene JSON, OBJ, glTF, texture files); see README.md.
#
# SANDREF_FUZZ=ON (preset "fuzz", clang only): the project libraries are instrumented for
# libFuzzer with ASan and UBSan, and fuzz_scene, fuzz_obj, fuzz_gltf and fuzz_texture are linked against
# libFuzzer. Only the libraries the readers live in are built by default.
#
# SANDREF_FUZZ=OFF (every other preset): the same harness sources are linked with a small
# replay driver as fuzz_replay_<target>, and ctest replays every committed corpus and
# regression input through them ("fuzz: replay <target>").
option(SANDREF_FUZZ "Build the libFuzzer targets (needs clang; see fuzz/README.md)" OFF)

set(SANDREF_FUZZ_TARGETS scene obj gltf texture)
# The module library each reader lives in.
set(sandref_fuzz_lib_scene sandref_scene)
set(sandref_fuzz_lib_obj sandref_mesh)
set(sandref_fuzz_lib_gltf sandref_mesh)
set(sandref_fuzz_lib_texture sandref_texture)

if(SANDREF_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SANDREF_FUZZ needs clang (libFuzzer); use the 'fuzz' preset")
  endif()
  if(SANDREF_SANITIZE)
    message(FATAL_ERROR "SANDREF_FUZZ sets its own sanitizers; leave SANDREF_SANITIZE empty")
  endif()
  # Coverage instrumentation and the sanitizers go on every project library, so the readers
  # and the code they call are instrumented; only the fuzz executables link libFuzzer itself.
  # UBSan findings abort, so libFuzzer sees them as crashes and saves the input.
  target_compile_options(sandref_options INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer)
  target_link_options(sandref_options INTERFACE -fsanitize=address,undefined)
  # The shared flag list turns off g++'s -Wrestrict, which clang does not know and, with
  # -Werror, rejects; the list is g++'s, so clang is told to ignore warning names it lacks.
  target_compile_options(sandref_options INTERFACE -Wno-unknown-warning-option)

  # The renderer, the CLI and the benchmarks are not needed to fuzz the readers: keep them out
  # of the default build (they can still be built by name). tools/fuzz builds only the fuzz_*
  # targets by name, so it compiles just the libraries they link, whatever this list holds.
  foreach(t sandref_raster sandref_shading sandref_surface sandref_passes sandref_cli bench_raster
      bench_lighting)
    if(TARGET ${t})
      get_target_property(_type ${t} TYPE)
      if(NOT _type STREQUAL "INTERFACE_LIBRARY")
        set_target_properties(${t} PROPERTIES EXCLUDE_FROM_ALL TRUE)
      endif()
    endif()
  endforeach()

  foreach(t IN LISTS SANDREF_FUZZ_TARGETS)
    add_executable(fuzz_${t} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${t}.cpp)
    target_link_libraries(fuzz_${t} PRIVATE ${sandref_fuzz_lib_${t}} sandref_options)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endforeach()
elseif(SANDREF_BUILD_TESTS)
  # Seed folders besides corpus/<target>/ (tools/fuzz seeds from the same ones): the scene
  # reader's bad-input tests, kept once in tests/data/scene/bad/.
  set(sandref_fuzz_seeds_scene ${PROJECT_SOURCE_DIR}/tests/data/scene/bad)
  foreach(t IN LISTS SANDREF_FUZZ_TARGETS)
    add_executable(fuzz_replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp
      ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${t}.cpp)
    target_link_libraries(fuzz_replay_${t} PRIVATE ${sandref_fuzz_lib_${t}} sandref_options)
    add_test(NAME "fuzz: replay ${t}"
      COMMAND fuzz_replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t}
        ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t} ${sandref_fuzz_seeds_${t}}
      WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
    set_tests_properties("fuzz: replay ${t}" PROPERTIES TIMEOUT 600)
  endforeach()
endif()
