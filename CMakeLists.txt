cmake_minimum_required(VERSION 3.25)
project(sandref VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SANDREF_WARNINGS_AS_ERRORS "Treat warnings in project code as errors" ON)
option(SANDREF_BUILD_TESTS "Build the Catch2 test suite" ON)
set(SANDREF_SANITIZE "" CACHE STRING "Sanitizers to build with: '', 'address,undefined' or 'thread'")

find_package(glm REQUIRED)
find_package(OpenImageIO REQUIRED)
# Debian 12's OpenImageIO config lists /usr/include/opencv4 even when the OpenCV headers are not
# installed (they are not needed by OIIO's public headers); keep only folders that exist.
foreach(_t OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
  if(TARGET ${_t})
    get_target_property(_inc ${_t} INTERFACE_INCLUDE_DIRECTORIES)
    if(_inc)
      set(_keep)
      foreach(_d IN LISTS _inc)
        if(EXISTS "${_d}" OR _d MATCHES "\\$<")
          list(APPEND _keep "${_d}")
        endif()
      endforeach()
      set_target_properties(${_t} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_keep}")
    endif()
  endif()
endforeach()
find_package(tinyobjloader REQUIRED)
# glTF 2.0 meshes (module mesh: the scene's gltf meshes, `sandref export-mesh`). Debian's
# libtinygltf-dev also ships a shared build of the library with stb image support; sandref
# compiles the implementation itself in one file (src/mesh/gltf_impl.cpp) with image support
# off and Debian's nlohmann-json, so that no image decoder is reachable from a glTF file.
find_package(TinyGLTF REQUIRED)
find_path(SANDREF_TINYGLTF_INCLUDE tiny_gltf.h REQUIRED)
add_library(sandref_tinygltf INTERFACE)
target_include_directories(sandref_tinygltf SYSTEM INTERFACE ${SANDREF_TINYGLTF_INCLUDE})
target_link_libraries(sandref_tinygltf INTERFACE nlohmann_json::nlohmann_json)
target_compile_definitions(sandref_tinygltf INTERFACE TINYGLTF_NO_STB_IMAGE
  TINYGLTF_NO_STB_IMAGE_WRITE TINYGLTF_NO_EXTERNAL_IMAGE)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
# XXH3, the suite's pixel hash (docs/suites.md, "Hashes"): cmake/FindxxHash.cmake.
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
find_package(xxHash 0.8 REQUIRED)
# EXR and PNG output (module image); OpenImageIO reads images through a plugin loaded on demand.
find_package(OpenEXR 3 REQUIRED)
find_package(PNG REQUIRED)
# Google Highway: the SIMD kernels, compiled per target and dispatched at run time (core/simd.h).
find_package(hwy 1.0 REQUIRED)

# Flags for the project's own code: strict warnings, IEEE arithmetic without contraction
# (no FMA fusing, no fast-math, no -march=native), so images are reproducible bit for bit.
add_library(sandref_options INTERFACE)
target_compile_options(sandref_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough
  -ffp-contract=off -fno-fast-math
  # g++ 12 reports -Wrestrict false positives inside std::string concatenation at -O3
  # (GCC bug 105651); the warning is kept off rather than rewriting every string expression.
  -Wno-restrict)
if(NOT SANDREF_SANITIZE)
  # With -fsanitize=thread g++ 12 reports null dereferences inside libstdc++'s std::string.
  target_compile_options(sandref_options INTERFACE -Wnull-dereference)
endif()
if(SANDREF_WARNINGS_AS_ERRORS)
  target_compile_options(sandref_options INTERFACE -Werror)
endif()
target_compile_definitions(sandref_options INTERFACE
  SANDREF_VERSION="${PROJECT_VERSION}" GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)
# Sanitizer and fuzzing builds compile the SIMD kernels for two targets only (AVX2 and the
# portable SCALAR one): instrumented, each target costs minutes of compile time in the sampler
# alone, and these builds look for memory and undefined-behaviour errors, not for differences
# between targets (the release suite compares every target).
# SANDREF_SIMD_OMITTED names the same targets for core/simd.h's omittedSimdTargets(), so that
# the tests that run on every target report these as skipped (tests/support/simd.h).
if(SANDREF_SANITIZE OR SANDREF_FUZZ)
  set(omitted_targets "(HWY_SSSE3|HWY_SSE4|HWY_AVX3|HWY_AVX3_DL)")
  target_compile_definitions(sandref_options INTERFACE
    "HWY_DISABLED_TARGETS=${omitted_targets}" "SANDREF_SIMD_OMITTED=${omitted_targets}")
endif()
if(SANDREF_SANITIZE)
  # -fdebug-prefix-map: the debug information names files relative to the clone, so that an
  # object ccache made in another clone (docs/reliability.md, "Continuous integration") points
  # at the same files as one compiled here.
  target_compile_options(sandref_options INTERFACE -fsanitize=${SANDREF_SANITIZE} -fno-omit-frame-pointer
    -fno-sanitize-recover=all -fdebug-prefix-map=${PROJECT_SOURCE_DIR}=.)
  target_link_options(sandref_options INTERFACE -fsanitize=${SANDREF_SANITIZE})
endif()

# The modules, bottom to top (docs/architecture.md, "Modules"; SANDREF_MODULE_ORDER). PUBLIC
# lists what a module's public headers include, PRIVATE what only its src/ includes; both are
# checked against the #includes, and a module including one above it fails the configure
# (cmake/SandrefModules.cmake), so the layering cannot drift.
include(cmake/SandrefModules.cmake)
sandref_module(core PUBLIC glm::glm hwy::hwy TBB::tbb)
sandref_module(gbuffer PUBLIC sandref_core PRIVATE TBB::tbb)
sandref_module(raster PUBLIC sandref_core hwy::hwy PRIVATE TBB::tbb)
sandref_module(image PUBLIC sandref_core PRIVATE OpenEXR::OpenEXR PNG::PNG)
target_link_libraries(sandref_image PRIVATE ${CMAKE_DL_LIBS})
# The image reader plugin (include/sandref/image/image_read.h): the only code that links
# OpenImageIO, loaded the first time an image file is read.
add_library(sandref_image_oiio MODULE ${PROJECT_SOURCE_DIR}/src/image_oiio/oiio_reader.cpp)
set_target_properties(sandref_image_oiio PROPERTIES PREFIX "lib"
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_include_directories(sandref_image_oiio PRIVATE ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(sandref_image_oiio PRIVATE OpenImageIO::OpenImageIO sandref_options)
sandref_check_layering(image_oiio "OpenImageIO::OpenImageIO;sandref_image"
  ${PROJECT_SOURCE_DIR}/src/image_oiio/oiio_reader.cpp)
add_dependencies(sandref_image sandref_image_oiio)
# Only the file that reads it gets the build folder's path, so that the module's other files
# compile from the same command in any clone and hit ccache (docs/reliability.md, "Continuous
# integration").
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/image/image_read.cpp PROPERTIES
  COMPILE_DEFINITIONS "SANDREF_PLUGIN_BUILD_DIR=\"$<TARGET_FILE_DIR:sandref_image_oiio>\"")
sandref_module(shading PUBLIC sandref_core hwy::hwy)
sandref_module(texture PUBLIC sandref_core sandref_image PRIVATE hwy::hwy
  nlohmann_json::nlohmann_json TBB::tbb)
sandref_module(scene PUBLIC sandref_core sandref_gbuffer sandref_shading sandref_texture
  nlohmann_json::nlohmann_json PRIVATE OpenSSL::Crypto)
sandref_module(mesh PUBLIC sandref_core sandref_raster sandref_scene
  PRIVATE tinyobjloader::tinyobjloader sandref_tinygltf glm::glm TBB::tbb)
sandref_module(surface PUBLIC hwy::hwy sandref_core sandref_gbuffer sandref_mesh sandref_raster
  sandref_scene sandref_shading sandref_texture)
sandref_module(passes PUBLIC sandref_core sandref_gbuffer sandref_image sandref_mesh sandref_raster
  sandref_scene sandref_shading sandref_surface sandref_texture PRIVATE glm::glm hwy::hwy TBB::tbb)
sandref_module(compare PUBLIC sandref_core sandref_image nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto)
# Relighting a stored G-buffer (docs/relight.md): its import, schema, conventions and geometry
# check, the library `sandref relight` and `sandref probe --gbuffer` call.
sandref_module(relight PUBLIC sandref_core sandref_passes sandref_scene
  PRIVATE sandref_compare sandref_image sandref_mesh)

# The OpenGL 4.5 port (docs/gl-port.md), built when libepoxy and EGL are found (tools/deps.sh
# installs them): module gl and the sandref-gl tool. Its shaders (shaders/) are embedded into
# the library at build time, so the tool reads no file besides the scene.
find_package(PkgConfig)
if(PkgConfig_FOUND)
  pkg_check_modules(SANDREF_GLAPI IMPORTED_TARGET epoxy egl)
endif()
if(SANDREF_GLAPI_FOUND)
  set(SANDREF_EXTERNAL_epoxy PkgConfig::SANDREF_GLAPI)
  set(gl_shaders common.glsl fullscreen.vert geometry.vert geometry.frag lighting.frag
    bloom.frag compose.frag)
  list(TRANSFORM gl_shaders PREPEND ${PROJECT_SOURCE_DIR}/shaders/)
  string(REPLACE ";" "|" gl_shader_arg "${gl_shaders}")
  set(gl_header ${PROJECT_BINARY_DIR}/generated/sandref_gl_shaders.h)
  add_custom_command(OUTPUT ${gl_header}
    COMMAND ${CMAKE_COMMAND} -DOUT=${gl_header} -DSHADERS=${gl_shader_arg}
            -P ${PROJECT_SOURCE_DIR}/cmake/EmbedShaders.cmake
    DEPENDS ${gl_shaders} ${PROJECT_SOURCE_DIR}/cmake/EmbedShaders.cmake
    COMMENT "Embedding shaders/ into sandref_gl_shaders.h" VERBATIM)
  sandref_module(gl PUBLIC sandref_image sandref_passes sandref_scene sandref_texture
    PRIVATE sandref_core sandref_gbuffer sandref_mesh PkgConfig::SANDREF_GLAPI)
  target_sources(sandref_gl PRIVATE ${gl_header})
  target_include_directories(sandref_gl PRIVATE ${PROJECT_BINARY_DIR}/generated)
  set(gl_cli_srcs ${PROJECT_SOURCE_DIR}/src/gl_cli/main.cpp)
  set(gl_cli_deps sandref_cliopts sandref_core sandref_gl sandref_image sandref_passes
    CLI11::CLI11)
  add_executable(sandref_gl_cli ${gl_cli_srcs})
  target_link_libraries(sandref_gl_cli PRIVATE ${gl_cli_deps} sandref_options)
  set_target_properties(sandref_gl_cli PROPERTIES OUTPUT_NAME sandref-gl)
  sandref_check_layering(gl_cli "${gl_cli_deps}" ${gl_cli_srcs})
  # The full-render figures of docs/gl-port.md ("Measuring", tools/gl-measure).
  add_executable(gl_measure ${PROJECT_SOURCE_DIR}/tools/gl_measure.cpp)
  target_link_libraries(gl_measure PRIVATE sandref_compare sandref_options)
else()
  message(STATUS "libepoxy or EGL not found (pkg-config epoxy egl): sandref-gl is not built")
endif()

# The scene options of both command-line tools (sandref and sandref-gl): one definition.
sandref_module(cliopts PUBLIC sandref_scene CLI11::CLI11 PRIVATE sandref_core sandref_passes)

file(GLOB cli_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/cli/*.cpp)
file(GLOB cli_hdrs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/cli/*.h)
set(cli_deps sandref_cliopts sandref_compare sandref_core sandref_image sandref_mesh sandref_passes
  sandref_relight sandref_scene sandref_shading sandref_surface sandref_texture CLI11::CLI11
  nlohmann_json::nlohmann_json TBB::tbb xxHash::xxhash)
add_executable(sandref_cli ${cli_srcs})
target_link_libraries(sandref_cli PRIVATE ${cli_deps} sandref_options)
set_target_properties(sandref_cli PROPERTIES OUTPUT_NAME sandref)
sandref_check_layering(cli "${cli_deps}" ${cli_srcs} ${cli_hdrs})
# The tolerance profiles of `sandref diff --profile` (docs/compare.md, "Profiles"): copied
# beside the binary (build/<preset>/profiles/), installed to share/sandref/profiles; a build
# tree without the copy falls back to the source folder.
file(GLOB profile_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/profiles/*.json)
set(profile_copies)
foreach(f IN LISTS profile_files)
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/profiles/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${CMAKE_BINARY_DIR}/profiles/${name}
    DEPENDS ${f} VERBATIM)
  list(APPEND profile_copies ${CMAKE_BINARY_DIR}/profiles/${name})
endforeach()
add_custom_target(sandref_profiles DEPENDS ${profile_copies})
add_dependencies(sandref_cli sandref_profiles)
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/cli/cmd_diff.cpp PROPERTIES
  COMPILE_DEFINITIONS "SANDREF_PROFILE_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}/profiles\"")
include(GNUInstallDirs)
install(TARGETS sandref_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${profile_files} DESTINATION ${CMAKE_INSTALL_DATADIR}/sandref/profiles)

# Stage micro-benchmarks (tools/bench runs the whole-frame benchmark through `sandref bench`).
add_executable(bench_raster ${PROJECT_SOURCE_DIR}/tools/bench_raster.cpp)
target_link_libraries(bench_raster PRIVATE sandref_raster sandref_options)
add_executable(bench_lighting ${PROJECT_SOURCE_DIR}/tools/bench_lighting.cpp)
target_link_libraries(bench_lighting PRIVATE sandref_passes sandref_options)
# The float-against-double table of docs/accuracy.md (the accuracy test holds the same rows).
add_executable(term_accuracy ${PROJECT_SOURCE_DIR}/tools/term_accuracy.cpp)
target_link_libraries(term_accuracy PRIVATE sandref_shading sandref_options)
target_include_directories(term_accuracy PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_executable(frame_accuracy ${PROJECT_SOURCE_DIR}/tools/frame_accuracy.cpp)
target_link_libraries(frame_accuracy PRIVATE sandref_compare sandref_passes sandref_scene
                                             sandref_options)

if(SANDREF_BUILD_TESTS)
  find_package(Catch2 2.13 REQUIRED)
  include(CTest)
  include(Catch)
  add_library(sandref_catch_main STATIC ${PROJECT_SOURCE_DIR}/tests/catch_main.cpp)
  target_link_libraries(sandref_catch_main PUBLIC Catch2::Catch2)
  # The source tree and the tools' paths, for every test (tests/support/paths.h): compiled into
  # this one file, so that no other test file's command line names the clone's folder and a
  # clone elsewhere hits ccache (docs/reliability.md, "Continuous integration").
  set(test_cli "")
  if(TARGET sandref_cli)
    set(test_cli "$<TARGET_FILE:sandref_cli>")
  endif()
  set(test_gl_cli "")
  if(TARGET sandref_gl_cli)
    set(test_gl_cli "$<TARGET_FILE:sandref_gl_cli>")
  endif()
  add_library(sandref_test_paths STATIC ${PROJECT_SOURCE_DIR}/tests/support/paths.cpp)
  target_include_directories(sandref_test_paths PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(sandref_test_paths PRIVATE
    SANDREF_PATH_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SANDREF_PATH_CLI="${test_cli}"
    SANDREF_PATH_GL_CLI="${test_gl_cli}")
  target_link_libraries(sandref_test_paths PRIVATE sandref_options)
  target_compile_options(sandref_catch_main INTERFACE
    -include ${PROJECT_SOURCE_DIR}/tests/support/paths.h)
  target_link_libraries(sandref_catch_main PUBLIC sandref_test_paths)
  # One test executable per module: tests/unit/<module>/*.cpp -> test_<module>.
  function(sandref_tests module)
    file(GLOB srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/unit/${module}/*.cpp)
    if(srcs)
      add_executable(test_${module} ${srcs})
      target_link_libraries(test_${module} PRIVATE ${ARGN} sandref_catch_main sandref_options)
      # tests/ for the test-support headers (support/*.h), the root for a module's internal
      # headers that only its tests use (src/<module>/*.h, e.g. src/texture/sampler_lookups.h).
      target_include_directories(test_${module} PRIVATE ${PROJECT_SOURCE_DIR}/tests
        ${PROJECT_SOURCE_DIR})
      catch_discover_tests(test_${module} TEST_PREFIX "${module}: "
        WORKING_DIRECTORY ${PROJECT_BINARY_DIR} PROPERTIES TIMEOUT 600)
    endif()
  endfunction()
  sandref_tests(core sandref_core)
  sandref_tests(gbuffer sandref_gbuffer)
  sandref_tests(image sandref_image OpenImageIO::OpenImageIO)
  sandref_tests(raster sandref_raster)
  sandref_tests(shading sandref_shading sandref_passes sandref_compare)
  sandref_tests(texture sandref_texture OpenImageIO::OpenImageIO)
  sandref_tests(scene sandref_scene sandref_mesh)
  sandref_tests(mesh sandref_mesh)
  # The resolve's tests (tests/unit/surface/test_resolve_lanes.cpp) prepare whole frames.
  sandref_tests(surface sandref_surface sandref_passes)
  sandref_tests(passes sandref_passes sandref_compare)
  sandref_tests(compare sandref_compare)
  sandref_tests(relight sandref_relight)
  sandref_tests(cli sandref_passes sandref_compare OpenImageIO::OpenImageIO xxHash::xxhash)
  sandref_tests(stress sandref_passes)
  sandref_tests(docs)
  # The GL port's tests. Where no EGL/GL 4.5 context can be started they print
  # SANDREF_GL_SKIP and ctest reports them as skipped, never as passed.
  if(TARGET sandref_gl)
    file(GLOB gl_test_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/unit/gl/*.cpp)
    add_executable(test_gl ${gl_test_srcs})
    target_link_libraries(test_gl PRIVATE sandref_gl sandref_passes sandref_compare
      sandref_catch_main sandref_options)
    add_dependencies(test_gl sandref_cli sandref_gl_cli)
    target_include_directories(test_gl PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    catch_discover_tests(test_gl TEST_PREFIX "gl: " WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
      PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "SANDREF_GL_SKIP"
      ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/unit/gl/lsan.supp:print_suppressions=0")
    # suites/ports.json at its small size against sandref-gl (tests/suite/ports_small.cmake).
    add_test(NAME "suite: ports.json --filter small against sandref-gl"
      COMMAND ${CMAKE_COMMAND} -DSANDREF=$<TARGET_FILE:sandref_cli>
              -DSANDREF_GL=$<TARGET_FILE:sandref_gl_cli> -DSOURCE=${PROJECT_SOURCE_DIR}
              -DWORK=${PROJECT_BINARY_DIR}/suite-ports-small
              -P ${PROJECT_SOURCE_DIR}/tests/suite/ports_small.cmake)
    set_tests_properties("suite: ports.json --filter small against sandref-gl" PROPERTIES
      TIMEOUT 600 SKIP_REGULAR_EXPRESSION "SANDREF_GL_SKIP" LABELS suite)
  endif()
  # The HTML report of `sandref diff` in a real headless browser (tests/browser/test_report.py):
  # Debian's chromium, driven through chromium-driver by python3-selenium, which Debian installs
  # for its own interpreter, so /usr/bin/python3 is preferred to any other python3 on the PATH.
  # The script exits 77 (skipped) when Selenium, Chromium or the driver is missing.
  find_program(SANDREF_BROWSER_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(SANDREF_BROWSER_PYTHON NAMES python3)
  if(SANDREF_BROWSER_PYTHON)
    add_test(NAME "browser: the HTML report in headless Chromium"
      COMMAND ${SANDREF_BROWSER_PYTHON} ${PROJECT_SOURCE_DIR}/tests/browser/test_report.py
              $<TARGET_FILE:sandref_cli> ${PROJECT_SOURCE_DIR})
    set_tests_properties("browser: the HTML report in headless Chromium" PROPERTIES
      LABELS browser TIMEOUT 120 SKIP_RETURN_CODE 77)
    # The scale-out drivers against real daemons (tests/drivers/test_drivers.py,
    # docs/scale-out.md): Dask's LocalCluster, `dask scheduler` and `dask worker`, and GNU
    # parallel, all on 127.0.0.1, started and stopped by the test. Debian's python3-distributed
    # is installed for the same interpreter as Selenium. Each scenario keeps both cores busy, so
    # two never run at once; each exits 77 (skipped) when dask.distributed is missing.
    foreach(scenario two_workers regions killed_worker failing_task scheduler parallel bad_manifest)
      set(name "drivers: ${scenario}")
      add_test(NAME "${name}"
        COMMAND ${SANDREF_BROWSER_PYTHON} ${PROJECT_SOURCE_DIR}/tests/drivers/test_drivers.py
                ${scenario} $<TARGET_FILE:sandref_cli> ${PROJECT_SOURCE_DIR})
      set(labels drivers dask)
      if(scenario STREQUAL "parallel")
        set(labels drivers parallel)
      endif()
      set_tests_properties("${name}" PROPERTIES LABELS "${labels}" TIMEOUT 300
        SKIP_RETURN_CODE 77 RESOURCE_LOCK sandref_drivers)
    endforeach()
  endif()
  # The module order of cmake/SandrefModules.cmake and docs/architecture.md.
  add_test(NAME "cmake: module order" COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR}
    -DWORK=${PROJECT_BINARY_DIR}/module-order -P ${PROJECT_SOURCE_DIR}/tests/cmake/module_order.cmake)
  # Tests that run the command-line tool need it built first.
  foreach(t test_cli test_passes test_stress)
    if(TARGET ${t})
      add_dependencies(${t} sandref_cli)
    endif()
  endforeach()
endif()

add_subdirectory(fuzz)
