// Shader compilation (src/gl/gl_internal.h). The sources are the files of shaders/, embedded
// into the binary by cmake/EmbedShaders.cmake.
#include <string>

#include <epoxy/gl.h>

#include "gl_internal.h"
#include "sandref/core/error.h"
#include "sandref_gl_shaders.h"

namespace sandref::gl {

namespace {

GLuint compile(GLenum stage, const char* file, const char* body) {
    const std::string src =
        std::string("#version 450 core\n") + shaders::kShader_common_glsl + "\n#line 1\n" + body;
    const char* p = src.c_str();
    const GLuint s = glCreateShader(stage);
    glShaderSource(s, 1, &p, nullptr);
    glCompileShader(s);
    GLint ok = GL_FALSE;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (ok != GL_TRUE) {
        GLint len = 0;
        glGetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
        std::string log(static_cast<std::size_t>(len > 0 ? len : 1), '\0');
        glGetShaderInfoLog(s, len, nullptr, log.data());
        glDeleteShader(s);
        for (char& c : log) {
            c = c == '\n' ? ' ' : c;
        }
        throw RenderError(std::string("shaders/") + file + ": does not compile: " + log.c_str());
    }
    return s;
}

} // namespace

unsigned buildProgram(Program p) {
    const char* vsName = "fullscreen.vert";
    const char* vs = shaders::kShader_fullscreen_vert;
    const char* fsName = nullptr;
    const char* fs = nullptr;
    switch (p) {
    case Program::Geometry:
        vsName = "geometry.vert";
        vs = shaders::kShader_geometry_vert;
        fsName = "geometry.frag";
        fs = shaders::kShader_geometry_frag;
        break;
    case Program::Lighting:
        fsName = "lighting.frag";
        fs = shaders::kShader_lighting_frag;
        break;
    case Program::Bloom:
        fsName = "bloom.frag";
        fs = shaders::kShader_bloom_frag;
        break;
    case Program::Compose:
        fsName = "compose.frag";
        fs = shaders::kShader_compose_frag;
        break;
    }
    const GLuint v = compile(GL_VERTEX_SHADER, vsName, vs);
    const GLuint f = compile(GL_FRAGMENT_SHADER, fsName, fs);
    const GLuint prog = glCreateProgram();
    glAttachShader(prog, v);
    glAttachShader(prog, f);
    glLinkProgram(prog);
    glDeleteShader(v);
    glDeleteShader(f);
    GLint ok = GL_FALSE;
    glGetProgramiv(prog, GL_LINK_STATUS, &ok);
    if (ok != GL_TRUE) {
        GLint len = 0;
        glGetProgramiv(prog, GL_INFO_LOG_LENGTH, &len);
        std::string log(static_cast<std::size_t>(len > 0 ? len : 1), '\0');
        glGetProgramInfoLog(prog, len, nullptr, log.data());
        glDeleteProgram(prog);
        throw RenderError(std::string("shaders/") + fsName + ": does not link: " + log.c_str());
    }
    return prog;
}

} // namespace sandref::gl
