# One static library per folder: src/<name>/ and include/sandref/<name>/ are module <name>,
# target sandref_<name>. sandref_module() declares what a module links; the layering rule
# below checks, at configure time, that the declaration is exactly what the module's files
# include (docs/architecture.md, "Modules").

# What an #include names -> the target that provides it.
set(SANDREF_EXTERNAL_glm glm::glm)
set(SANDREF_EXTERNAL_tbb TBB::tbb)
set(SANDREF_EXTERNAL_OpenImageIO OpenImageIO::OpenImageIO)
set(SANDREF_EXTERNAL_nlohmann nlohmann_json::nlohmann_json)
set(SANDREF_EXTERNAL_openssl OpenSSL::Crypto)
set(SANDREF_EXTERNAL_CLI CLI11::CLI11)
set(SANDREF_EXTERNAL_tiny_obj_loader tinyobjloader::tinyobjloader)
set(SANDREF_EXTERNAL_tiny_gltf sandref_tinygltf)
set(SANDREF_EXTERNAL_hwy hwy::hwy)
set(SANDREF_EXTERNAL_OpenEXR OpenEXR::OpenEXR)
set(SANDREF_EXTERNAL_png PNG::PNG)
set(SANDREF_EXTERNAL_xxhash xxHash::xxhash)

# The module targets and external targets that `files` include, sorted, without `self`.
function(sandref_included_targets out self)
  set(found)
  foreach(f IN LISTS ARGN)
    file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
    foreach(line IN LISTS lines)
      if(line MATCHES "#[ \t]*include[ \t]*\"sandref/([A-Za-z0-9_]+)/")
        if(NOT CMAKE_MATCH_1 STREQUAL self)
          list(APPEND found sandref_${CMAKE_MATCH_1})
        endif()
      elseif(line MATCHES "#[ \t]*include[ \t]*<([A-Za-z0-9_]+)[/.]")
        if(DEFINED SANDREF_EXTERNAL_${CMAKE_MATCH_1})
          list(APPEND found ${SANDREF_EXTERNAL_${CMAKE_MATCH_1}})
        endif()
      endif()
    endforeach()
  endforeach()
  list(REMOVE_DUPLICATES found)
  list(SORT found)
  set(${out} "${found}" PARENT_SCOPE)
endfunction()

# sandref_module(<name> DEPS <targets>...): the library of src/<name>/, public headers in
# include/sandref/<name>/. DEPS must list every module and external library the module's
# files include, and nothing else.
function(sandref_module name)
  cmake_parse_arguments(M "" "" "DEPS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  file(GLOB_RECURSE hdrs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.h
       ${PROJECT_SOURCE_DIR}/include/sandref/${name}/*.h)
  set(target sandref_${name})
  add_library(${target} STATIC ${srcs})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/include)
  # Highway's per-target compilation re-includes a source file by its path from the root
  # (HWY_TARGET_INCLUDE "src/<module>/<file>.cpp").
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PUBLIC ${M_DEPS} sandref_options)
  sandref_check_layering(${name} "${M_DEPS}" ${srcs} ${hdrs})
endfunction()

# Fails the configure when `declared` is not exactly what the files include.
function(sandref_check_layering name declared)
  sandref_included_targets(included ${name} ${ARGN})
  set(want ${declared})
  list(REMOVE_DUPLICATES want)
  list(SORT want)
  if(NOT "${included}" STREQUAL "${want}")
    set(missing ${included})
    if(want)
      list(REMOVE_ITEM missing ${want})
    endif()
    set(extra ${want})
    if(included)
      list(REMOVE_ITEM extra ${included})
    endif()
    message(FATAL_ERROR "module '${name}': its files include [${included}] but it links "
            "[${want}] (missing: [${missing}], not included: [${extra}]); make the DEPS of "
            "sandref_module(${name}) in CMakeLists.txt match its #includes")
  endif()
endfunction()
