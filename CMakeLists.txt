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
find_package(tinyobjloader REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)

# Flags for the project's own code: strict warnings, IEEE arithmetic without contraction
# (no FMA fusing, no fast-math, no -march=native), so images are reproducible bit for bit.
add_library(sandref_options INTERFACE)
target_compile_options(sandref_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough
  -ffp-contract=off -fno-fast-math)
if(SANDREF_WARNINGS_AS_ERRORS)
  target_compile_options(sandref_options INTERFACE -Werror)
endif()
target_compile_definitions(sandref_options INTERFACE
  SANDREF_VERSION="${PROJECT_VERSION}" GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)
if(SANDREF_SANITIZE)
  target_compile_options(sandref_options INTERFACE -fsanitize=${SANDREF_SANITIZE} -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  target_link_options(sandref_options INTERFACE -fsanitize=${SANDREF_SANITIZE})
endif()

# One static library per module, layered: core <- raster, texture, lighting, scene <- sandref.
function(sandref_module name)
  cmake_parse_arguments(M "" "" "DIRS;DEPS" ${ARGN})
  set(srcs)
  foreach(d ${M_DIRS})
    file(GLOB_RECURSE s CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${d}/*.cpp)
    list(APPEND srcs ${s})
  endforeach()
  add_library(${name} STATIC ${srcs})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/include)
  target_link_libraries(${name} PUBLIC ${M_DEPS} PRIVATE sandref_options)
  # Tests and tools inherit the same strict flags.
  target_link_libraries(${name} INTERFACE sandref_options)
endfunction()

sandref_module(sandref_core DIRS core gbuffer DEPS glm::glm TBB::tbb)
sandref_module(sandref_raster DIRS raster DEPS sandref_core)
sandref_module(sandref_texture DIRS texture DEPS sandref_core OpenImageIO::OpenImageIO)
sandref_module(sandref_lighting DIRS lighting post DEPS sandref_core)
sandref_module(sandref_scene DIRS scene mesh DEPS sandref_core nlohmann_json::nlohmann_json
  tinyobjloader::tinyobjloader OpenSSL::Crypto)
sandref_module(sandref DIRS render io DEPS sandref_raster sandref_texture sandref_lighting
  sandref_scene OpenImageIO::OpenImageIO)

add_executable(sandref_cli ${PROJECT_SOURCE_DIR}/src/cli/main.cpp)
file(GLOB cli_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/cli/*.cpp)
target_sources(sandref_cli PRIVATE ${cli_srcs})
target_link_libraries(sandref_cli PRIVATE sandref CLI11::CLI11 sandref_options)
set_target_properties(sandref_cli PROPERTIES OUTPUT_NAME sandref)

if(SANDREF_BUILD_TESTS)
  find_package(Catch2 2.13 REQUIRED)
  include(CTest)
  include(Catch)
  add_library(sandref_catch_main STATIC ${PROJECT_SOURCE_DIR}/tests/catch_main.cpp)
  target_link_libraries(sandref_catch_main PUBLIC Catch2::Catch2)
  # One test executable per module: tests/unit/<module>/*.cpp -> test_<module>.
  function(sandref_tests module)
    file(GLOB srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/unit/${module}/*.cpp)
    if(srcs)
      add_executable(test_${module} ${srcs})
      target_link_libraries(test_${module} PRIVATE ${ARGN} sandref_catch_main sandref_options)
      target_compile_definitions(test_${module} PRIVATE
        SANDREF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SANDREF_CLI="$<TARGET_FILE:sandref_cli>")
      catch_discover_tests(test_${module} TEST_PREFIX "${module}: "
        WORKING_DIRECTORY ${PROJECT_BINARY_DIR} PROPERTIES TIMEOUT 600)
    endif()
  endfunction()
  sandref_tests(core sandref_core)
  sandref_tests(raster sandref_raster)
  sandref_tests(texture sandref_texture)
  sandref_tests(lighting sandref_lighting)
  sandref_tests(scene sandref_scene)
  sandref_tests(render sandref)
  if(TARGET test_render)
    add_dependencies(test_render sandref_cli)
  endif()
endif()
