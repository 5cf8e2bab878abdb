// What the passes of the GL port's frame share (src/gl/frame_passes.h): the GL objects of one
// frame, deleted together, and the read-back of a render target.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <epoxy/gl.h>

#include "sandref/core/error.h"
#include "sandref/core/types.h"

namespace sandref::gl {

// GL objects of one frame, deleted together.
struct Objects {
    std::vector<GLuint> buffers, textures, framebuffers, samplers, vertexArrays;
    ~Objects() {
        glDeleteBuffers(static_cast<GLsizei>(buffers.size()), buffers.data());
        glDeleteTextures(static_cast<GLsizei>(textures.size()), textures.data());
        glDeleteFramebuffers(static_cast<GLsizei>(framebuffers.size()), framebuffers.data());
        glDeleteSamplers(static_cast<GLsizei>(samplers.size()), samplers.data());
        glDeleteVertexArrays(static_cast<GLsizei>(vertexArrays.size()), vertexArrays.data());
    }
    // A buffer of `bytes` (at least 16) holding `data` when it is not null.
    GLuint buffer(const void* data, std::size_t bytes) {
        GLuint b = 0;
        glCreateBuffers(1, &b);
        buffers.push_back(b);
        glNamedBufferStorage(b, static_cast<GLsizeiptr>(std::max<std::size_t>(bytes, 16)), nullptr,
                             GL_DYNAMIC_STORAGE_BIT);
        if (bytes > 0) {
            glNamedBufferSubData(b, 0, static_cast<GLsizeiptr>(bytes), data);
        }
        return b;
    }
    // A one-level w x h texture, nearest filtering.
    GLuint texture(GLenum internal, int w, int h) {
        GLuint t = 0;
        glCreateTextures(GL_TEXTURE_2D, 1, &t);
        textures.push_back(t);
        glTextureStorage2D(t, 1, internal, w, h);
        glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        return t;
    }
    // A framebuffer drawing into `colour` (attachments 0, 1, ...) and `depth` (0: none);
    // RenderError naming `what` when it is incomplete.
    GLuint framebuffer(const std::vector<GLuint>& colour, GLuint depth, const char* what) {
        GLuint f = 0;
        glCreateFramebuffers(1, &f);
        framebuffers.push_back(f);
        std::vector<GLenum> draw;
        for (std::size_t i = 0; i < colour.size(); ++i) {
            glNamedFramebufferTexture(f, GL_COLOR_ATTACHMENT0 + static_cast<GLenum>(i), colour[i],
                                      0);
            draw.push_back(GL_COLOR_ATTACHMENT0 + static_cast<GLenum>(i));
        }
        if (depth != 0) {
            glNamedFramebufferTexture(f, GL_DEPTH_ATTACHMENT, depth, 0);
        }
        glNamedFramebufferDrawBuffers(f, static_cast<GLsizei>(draw.size()), draw.data());
        if (glCheckNamedFramebufferStatus(f, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            throw RenderError(std::string(what) + ": framebuffer incomplete");
        }
        return f;
    }
};

// Reads colour attachment `index` (or the depth buffer when index < 0) of `fbo` as `comps`
// floats per pixel (4, or 1 for depth), rows top-down.
[[nodiscard]] std::vector<float> readFloats(GLuint fbo, int index, int w, int h, bool rowsDown);
// Reads colour attachment `index` as RGBA bytes, rows top-down.
[[nodiscard]] std::vector<std::uint8_t> readBytes(GLuint fbo, int index, int w, int h,
                                                  bool rowsDown);

// A vec4 of a shader block: v and w.
inline void put3(float* dst, const Vec3& v, float w = 0.0f) {
    dst[0] = v.x;
    dst[1] = v.y;
    dst[2] = v.z;
    dst[3] = w;
}

} // namespace sandref::gl
