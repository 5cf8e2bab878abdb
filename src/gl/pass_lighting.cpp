// The lighting pass of the GL port (frame_passes.h; spec §2): one full-screen triangle over the
// G-buffer with the frame's camera, the materials' shading parameters and the lights.
#include <cstdint>
#include <cstring>
#include <vector>

#include "frame_passes.h"
#include "gl_internal.h"
#include "sandref/gl/context.h"

namespace sandref::gl {

namespace {

// std140 / std430 images of shaders/lighting.frag's blocks.
struct FrameParamsBlock {
    float invViewProj[16];
    float eye[4];
    float forward[4];
    float ambient[4];
    std::int32_t counts[4];
};
static_assert(sizeof(FrameParamsBlock) == 128);

struct MaterialBlock {
    std::int32_t switches[4];
    std::int32_t lobes[4];
    float diffuse[4];
    float exponents[4];
    float kcOcean[4];
    float kcGlint[4];
    float kcSparkle[4];
    float kcRim[4];
};
static_assert(sizeof(MaterialBlock) == 128);

struct LightBlock {
    float vector[4];
    float scale[4];
    float shape[4];
};
static_assert(sizeof(LightBlock) == 48);

} // namespace

LightingTargets lightingPass(const Context& ctx, Objects& obj, const Scene& scene,
                             const HostFrame& host, const GeometryTargets& g, bool rowsDown) {
    const int W = scene.render.width, H = scene.render.height;
    const float zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    LightingTargets t;
    for (GLuint& c : t.colour) {
        c = obj.texture(GL_RGBA32F, W, H);
    }
    t.fbo = obj.framebuffer({t.colour.begin(), t.colour.end()}, 0, "lighting targets");
    const GLuint lightProg = ctx.program(static_cast<int>(Program::Lighting));
    const Vec3& bg = scene.render.background;
    const float background[4] = {bg.x, bg.y, bg.z, 0.0f};
    glClearNamedFramebufferfv(t.fbo, GL_COLOR, 0, background);
    for (GLint i = 1; i < 7; ++i) {
        glClearNamedFramebufferfv(t.fbo, GL_COLOR, i, zero);
    }
    FrameParamsBlock fp{};
    const Mat4 invViewProj = inverseViewProj<float>(host.cam);
    std::memcpy(fp.invViewProj, &invViewProj[0][0], sizeof fp.invViewProj);
    put3(fp.eye, host.cam.eye, static_cast<float>(W));
    put3(fp.forward, host.cam.forward, static_cast<float>(H));
    put3(fp.ambient, scene.ambient);
    fp.counts[0] = static_cast<std::int32_t>(scene.lights.size());
    fp.counts[1] = rowsDown ? 1 : 0;
    fp.counts[2] = host.needs.gbuffer.roughness ? 1 : 0;
    std::vector<MaterialBlock> mats;
    for (const ShadingParams& s : host.needs.shading) {
        MaterialBlock b{};
        b.switches[0] = s.sand ? 1 : 0;
        b.switches[1] = s.diffuse.enabled ? 1 : 0;
        b.switches[2] = static_cast<std::int32_t>(s.diffuse.model);
        b.switches[3] = s.maskSpecByNdotL ? 1 : 0;
        b.lobes[0] = s.ocean.enabled ? 1 : 0;
        b.lobes[1] = s.glint.enabled ? 1 : 0;
        b.lobes[2] = s.sparkle.enabled ? 1 : 0;
        b.lobes[3] = s.rim.enabled ? 1 : 0;
        b.diffuse[0] = s.diffuse.ys;
        b.diffuse[1] = s.diffuse.gain;
        b.diffuse[2] = s.diffuse.sigmaMax;
        b.exponents[0] = s.ocean.exponent;
        b.exponents[1] = s.glint.exponent;
        b.exponents[2] = s.sparkle.exponent;
        b.exponents[3] = s.rim.power;
        // k C formed once, in float, as the reference's pixelTerms does (spec §2).
        put3(b.kcOcean, s.ocean.strength * s.ocean.color);
        put3(b.kcGlint, s.glint.strength * s.glint.color);
        put3(b.kcSparkle, s.sparkle.strength * s.sparkle.color);
        put3(b.kcRim, s.rim.strength * s.rim.color);
        mats.push_back(b);
    }
    std::vector<LightBlock> lights;
    for (const Light& l : scene.lights) {
        LightBlock b{};
        const bool point = l.type == LightType::Point;
        put3(b.vector, point ? l.position : l.direction);
        put3(b.scale, l.color * l.intensity, l.falloff == Falloff::InverseSquare ? 0.0f : 1.0f);
        b.shape[0] = l.range;
        b.shape[1] = point ? 1.0f : 0.0f;
        lights.push_back(b);
    }
    glBindBufferBase(GL_UNIFORM_BUFFER, 1, obj.buffer(&fp, sizeof fp));
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0,
                     obj.buffer(mats.data(), mats.size() * sizeof(MaterialBlock)));
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1,
                     obj.buffer(lights.data(), lights.size() * sizeof(LightBlock)));
    for (GLuint unit = 0; unit < 5; ++unit) {
        glBindSampler(unit, 0);
    }
    glBindTextureUnit(0, g.albedo);
    glBindTextureUnit(1, g.normal);
    glBindTextureUnit(2, g.surface);
    glBindTextureUnit(3, g.depth);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, t.fbo);
    glUseProgram(lightProg);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    checkGl("lighting pass");
    return t;
}

} // namespace sandref::gl
