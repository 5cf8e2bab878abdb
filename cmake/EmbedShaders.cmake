# Script mode: cmake -DOUT=<header> -DSHADERS="<a>|<b>|..." -P EmbedShaders.cmake
# Writes every shader file of SHADERS into OUT as a raw string constant named after the file
# (common.glsl -> kShader_common_glsl), so the executable carries its shaders and reads no file
# at run time.
string(REPLACE "|" ";" SHADERS "${SHADERS}")
set(text "// Generated from shaders/ by cmake/EmbedShaders.cmake; do not edit.\n#pragma once\n\n")
string(APPEND text "namespace sandref::gl::shaders {\n\n")
foreach(f IN LISTS SHADERS)
  get_filename_component(name "${f}" NAME)
  string(MAKE_C_IDENTIFIER "${name}" id)
  file(READ "${f}" body)
  if(body MATCHES "\\)glsl\"")
    message(FATAL_ERROR "${f}: contains the raw-string terminator )glsl\"")
  endif()
  string(APPEND text "inline constexpr const char* kShader_${id} = R\"glsl(${body})glsl\";\n\n")
endforeach()
string(APPEND text "} // namespace sandref::gl::shaders\n")
# Rewrite only on change, so an unchanged shader set rebuilds nothing.
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
  if(old STREQUAL text)
    return()
  endif()
endif()
file(WRITE "${OUT}" "${text}")
