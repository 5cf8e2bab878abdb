# One static library per folder: src/<name>/ and include/sandref/<name>/ are module <name>,
# target sandref_<name>. sandref_module() declares what a module links; the layering rules
# below check, at configure time, that a module includes only modules below it and that the
# declaration is exactly what the module's files include (docs/architecture.md, "Modules").
# The checks read files only, so that tests/cmake/module_order.cmake can run them in script
# mode (cmake -P).

# The modules from the bottom up (docs/architecture.md, "Modules", lists them in this order):
# a module's files may include only modules before it here.
set(SANDREF_MODULE_ORDER core gbuffer raster image shading texture scene mesh surface passes
  compare relight gl cliopts)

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

# Fails the configure when a file of module `name` includes a module that is not below it in
# SANDREF_MODULE_ORDER, naming the file and both modules.
function(sandref_check_order name)
  list(FIND SANDREF_MODULE_ORDER ${name} rank)
  if(rank LESS 0)
    message(FATAL_ERROR "module '${name}' has no place in SANDREF_MODULE_ORDER "
            "(cmake/SandrefModules.cmake); add it there and to docs/architecture.md, \"Modules\"")
  endif()
  foreach(f IN LISTS ARGN)
    file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"sandref/")
    foreach(line IN LISTS lines)
      if(NOT line MATCHES "#[ \t]*include[ \t]*\"sandref/([A-Za-z0-9_]+)/")
        continue()
      endif()
      set(used ${CMAKE_MATCH_1})
      if(used STREQUAL name)
        continue()
      endif()
      list(FIND SANDREF_MODULE_ORDER ${used} usedRank)
      if(usedRank LESS 0 OR usedRank GREATER rank)
        file(RELATIVE_PATH shown "${PROJECT_SOURCE_DIR}" "${f}")
        string(REPLACE ";" " < " order "${SANDREF_MODULE_ORDER}")
        message(FATAL_ERROR "module '${name}' includes module '${used}' (${shown}), which is "
                "not below it: a module uses only the modules before it in ${order} "
                "(docs/architecture.md, \"Modules\")")
      endif()
    endforeach()
  endforeach()
endfunction()

# Fails the configure when the list `declared` is not the list `included` (both of targets),
# saying which files (`what`) include them and which list (`listed`) declares them.
function(sandref_check_declared name what included listed declared)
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
    message(FATAL_ERROR "module '${name}': ${what} [${included}] but ${listed} [${want}] "
            "(missing: [${missing}], not included: [${extra}]); make the declaration in "
            "CMakeLists.txt match the #includes")
  endif()
endfunction()

# sandref_module(<name> [PUBLIC <targets>...] [PRIVATE <targets>...]): the library of
# src/<name>/, public headers in include/sandref/<name>/. PUBLIC lists every module and
# external library the public headers include; PRIVATE those that only src/<name>/ includes,
# so that they do not reach the module's users. Nothing else may be listed.
function(sandref_module name)
  cmake_parse_arguments(M "" "" "PUBLIC;PRIVATE" ${ARGN})
  if(M_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "sandref_module(${name}): unexpected '${M_UNPARSED_ARGUMENTS}' "
            "(the dependencies follow PUBLIC or PRIVATE)")
  endif()
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  file(GLOB_RECURSE private_hdrs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.h)
  file(GLOB_RECURSE public_hdrs CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/include/sandref/${name}/*.h)
  set(target sandref_${name})
  add_library(${target} STATIC ${srcs})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/include)
  # Highway's per-target compilation re-includes a source file by its path from the root
  # (HWY_TARGET_INCLUDE "src/<module>/<file>.cpp").
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PUBLIC ${M_PUBLIC} sandref_options PRIVATE ${M_PRIVATE})
  sandref_check_order(${name} ${srcs} ${private_hdrs} ${public_hdrs})
  sandref_included_targets(public ${name} ${public_hdrs})
  sandref_included_targets(all ${name} ${srcs} ${private_hdrs} ${public_hdrs})
  set(private ${all})
  if(public)
    list(REMOVE_ITEM private ${public})
  endif()
  sandref_check_declared(${name} "its public headers (include/sandref/${name}/) include"
                         "${public}" "PUBLIC lists" "${M_PUBLIC}")
  sandref_check_declared(${name} "src/${name}/ alone includes" "${private}" "PRIVATE lists"
                         "${M_PRIVATE}")
endfunction()

# For an executable or plugin: fails the configure when `declared` is not exactly what its
# files include.
function(sandref_check_layering name declared)
  sandref_included_targets(included ${name} ${ARGN})
  sandref_check_declared(${name} "its files include" "${included}" "it links" "${declared}")
endfunction()
