// The read-back of the GL port's render targets (gl_objects.h).
#include "gl_objects.h"

#include <cstring>

#include "sandref/gl/context.h"

namespace sandref::gl {

std::vector<float> readFloats(GLuint fbo, int index, int w, int h, bool rowsDown) {
    const int comps = index < 0 ? 1 : 4;
    std::vector<float> raw(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) *
                           static_cast<std::size_t>(comps));
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    if (index >= 0) {
        glNamedFramebufferReadBuffer(fbo, GL_COLOR_ATTACHMENT0 + static_cast<GLenum>(index));
    }
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glReadPixels(0, 0, w, h, index < 0 ? GL_DEPTH_COMPONENT : GL_RGBA, GL_FLOAT, raw.data());
    checkGl("glReadPixels");
    if (rowsDown) {
        return raw; // GL_UPPER_LEFT: window row 0 is the top of the picture
    }
    // GL_LOWER_LEFT: the first row read is the bottom one; flip to top-down.
    std::vector<float> out(raw.size());
    const std::size_t row = static_cast<std::size_t>(w) * static_cast<std::size_t>(comps);
    for (int y = 0; y < h; ++y) {
        std::memcpy(out.data() + static_cast<std::size_t>(y) * row,
                    raw.data() + static_cast<std::size_t>(h - 1 - y) * row, row * sizeof(float));
    }
    return out;
}

std::vector<std::uint8_t> readBytes(GLuint fbo, int index, int w, int h, bool rowsDown) {
    std::vector<std::uint8_t> raw(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    glNamedFramebufferReadBuffer(fbo, GL_COLOR_ATTACHMENT0 + static_cast<GLenum>(index));
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, raw.data());
    checkGl("glReadPixels");
    if (rowsDown) {
        return raw;
    }
    std::vector<std::uint8_t> out(raw.size());
    const std::size_t row = static_cast<std::size_t>(w) * 4;
    for (int y = 0; y < h; ++y) {
        std::memcpy(out.data() + static_cast<std::size_t>(y) * row,
                    raw.data() + static_cast<std::size_t>(h - 1 - y) * row, row);
    }
    return out;
}

} // namespace sandref::gl
