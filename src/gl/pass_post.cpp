// Bloom and Compose/Copy of the GL port (frame_passes.h; spec §11): the separable bloom of the
// beauty when enabled, then Compose (or Copy) into the display and sRGB targets.
#include <cstdint>
#include <vector>

#include "frame_passes.h"
#include "gl_internal.h"
#include "sandref/gl/context.h"
#include "sandref/passes/post.h"

namespace sandref::gl {

namespace {

// std140 image of shaders/compose.frag's block.
struct ComposeBlock {
    float tone[4];
    float filter[4];
    std::int32_t modes[4];
};
static_assert(sizeof(ComposeBlock) == 48);

} // namespace

GLuint postPass(const Context& ctx, Objects& obj, const Scene& scene, const LightingTargets& lit) {
    const int W = scene.render.width, H = scene.render.height;
    const ComposeParams& cp = scene.render.compose;
    GLuint bloomTex = 0;
    if (cp.bloom.enabled) {
        const GLuint bloomProg = ctx.program(static_cast<int>(Program::Bloom));
        const std::vector<float> kernel = bloomKernel(cp.bloom.radius);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2,
                         obj.buffer(kernel.data(), kernel.size() * sizeof(float)));
        const GLuint tmp = obj.texture(GL_RGBA32F, W, H);
        bloomTex = obj.texture(GL_RGBA32F, W, H);
        const GLuint tmpFbo = obj.framebuffer({tmp}, 0, "bloom");
        const GLuint bloomFbo = obj.framebuffer({bloomTex}, 0, "bloom");
        glUseProgram(bloomProg);
        glProgramUniform1i(bloomProg, glGetUniformLocation(bloomProg, "uRadius"),
                           static_cast<GLint>(kernel.size()) - 1);
        glProgramUniform1f(bloomProg, glGetUniformLocation(bloomProg, "uThreshold"),
                           cp.bloom.threshold);
        const GLint horizontal = glGetUniformLocation(bloomProg, "uHorizontal");
        const GLint scale = glGetUniformLocation(bloomProg, "uScale");
        glProgramUniform1i(bloomProg, horizontal, 1);
        glProgramUniform1f(bloomProg, scale, 1.0f);
        glBindTextureUnit(0, lit.colour[0]);
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, tmpFbo);
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glProgramUniform1i(bloomProg, horizontal, 0);
        glProgramUniform1f(bloomProg, scale, cp.bloom.strength);
        glBindTextureUnit(0, tmp);
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, bloomFbo);
        glDrawArrays(GL_TRIANGLES, 0, 3);
        checkGl("bloom");
    }
    const GLuint displayTex = obj.texture(GL_RGBA32F, W, H);
    const GLuint srgbTex = obj.texture(GL_RGBA8, W, H);
    const GLuint cFbo = obj.framebuffer({displayTex, srgbTex}, 0, "Compose targets");
    const GLuint composeProg = ctx.program(static_cast<int>(Program::Compose));
    ComposeBlock cb{};
    cb.tone[0] = cp.exposure;
    cb.tone[1] = cp.contrast;
    cb.tone[2] = cp.hueShift;
    cb.tone[3] = cp.saturation;
    put3(cb.filter, cp.filter);
    cb.modes[0] = cp.enabled ? 1 : 0;
    cb.modes[1] = cp.bloom.enabled ? 1 : 0;
    glBindBufferBase(GL_UNIFORM_BUFFER, 2, obj.buffer(&cb, sizeof cb));
    glBindTextureUnit(0, lit.colour[0]);
    glBindTextureUnit(1, bloomTex);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, cFbo);
    glUseProgram(composeProg);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    checkGl("Compose");
    return cFbo;
}

} // namespace sandref::gl
