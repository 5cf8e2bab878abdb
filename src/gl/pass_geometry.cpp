// The geometry pass of the GL port (frame_passes.h; spec §2, §8, §9): every draw of the scene's
// geometry into the G-buffer targets, with its material's parameters and maps.
#include <array>
#include <cstdint>
#include <utility>

#include "frame_passes.h"
#include "gl_internal.h"
#include "sandref/gl/context.h"

namespace sandref::gl {

namespace {

// Filter codes of shaders/geometry.frag.
int filterCode(Filter f) {
    switch (f) {
    case Filter::Nearest: return 0;
    case Filter::Bilinear: return 1;
    case Filter::Trilinear: return 2;
    case Filter::NearestLod0: return 3;
    }
    return 2;
}

// std140 image of shaders/geometry.frag's block.
struct DrawParamsBlock {
    float albedo[4];
    float invTile[4];
    float normals[4];
    float mapping[4];
    std::int32_t maps[4];
    std::int32_t flags[4];
};
static_assert(sizeof(DrawParamsBlock) == 96);

} // namespace

GeometryTargets geometryPass(const Context& ctx, Objects& obj, const Scene& scene,
                             const HostFrame& host, GLuint vao, const GpuTextureSet& gpu,
                             const GlOptions& opt) {
    const int W = scene.render.width, H = scene.render.height;
    const int maxAniso = ctx.info().maxAnisotropy;
    const auto sampler = [&](const Texture* tex, const SamplerDesc& sd) -> GLuint {
        if (tex == nullptr) {
            return 0;
        }
        const GLuint s = makeSampler(sd, tex->levels.size() > 1, maxAniso);
        obj.samplers.push_back(s);
        return s;
    };
    GeometryTargets t;
    if (opt.upperLeftOrigin) {
        glClipControl(GL_UPPER_LEFT, GL_NEGATIVE_ONE_TO_ONE);
    } else {
        glClipControl(GL_LOWER_LEFT, GL_NEGATIVE_ONE_TO_ONE);
    }
    t.albedo = obj.texture(GL_RGBA32F, W, H);
    t.normal = obj.texture(GL_RGBA32F, W, H);
    t.surface = obj.texture(GL_RGBA32F, W, H);
    t.geo = obj.texture(GL_RGBA32F, W, H);
    t.mapping = obj.texture(GL_RGBA32F, W, H);
    t.depth = obj.texture(GL_DEPTH_COMPONENT32F, W, H);
    t.fbo = obj.framebuffer({t.albedo, t.normal, t.surface, t.geo, t.mapping}, t.depth, "G-buffer");
    const GLuint geomProg = ctx.program(static_cast<int>(Program::Geometry));

    glViewport(0, 0, W, H);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, t.fbo);
    const float zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    const float noMaterial[4] = {0.0f, 0.0f, 0.0f, -1.0f};
    const float one = 1.0f;
    glClearNamedFramebufferfv(t.fbo, GL_COLOR, 0, zero);
    glClearNamedFramebufferfv(t.fbo, GL_COLOR, 1, noMaterial);
    glClearNamedFramebufferfv(t.fbo, GL_COLOR, 2, zero);
    glClearNamedFramebufferfv(t.fbo, GL_COLOR, 3, zero);
    glClearNamedFramebufferfv(t.fbo, GL_COLOR, 4, zero);
    glClearNamedFramebufferfv(t.fbo, GL_DEPTH, 0, &one);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glFrontFace(opt.frontFaceCcw ? GL_CCW : GL_CW);
    glUseProgram(geomProg);
    glBindVertexArray(vao);
    const GLuint drawUbo = obj.buffer(nullptr, sizeof(DrawParamsBlock));
    glBindBufferBase(GL_UNIFORM_BUFFER, 0, drawUbo);
    for (const raster::DrawRange& d : host.geo.draws) {
        if (d.triangleCount == 0) {
            continue;
        }
        const std::uint16_t matId = host.geo.triangleMaterial[d.firstTriangle];
        const Material& m = scene.materials[matId];
        const MaterialTextures& mt = host.textures.perMaterial[matId];
        DrawParamsBlock p{};
        put3(p.albedo, m.albedo, m.roughness);
        p.invTile[0] = 1.0f / m.glitter.map.tile; // spec §9.5: 1/S rounded to float once
        p.invTile[1] = 1.0f / m.detail.wavy.tile;
        p.invTile[2] = 1.0f / m.detail.small.tile;
        p.invTile[3] = 1.0f / m.sparkleMap.map.tile;
        p.normals[0] = m.glitter.strength;
        p.normals[1] = m.detail.strength;
        p.normals[2] = m.detail.steepnessPower;
        p.normals[3] = m.metalness;
        p.mapping[0] = m.uvScale;
        p.mapping[1] = 1.0f / m.uvScale;
        p.mapping[2] = host.needs.shading[matId].sand ? 1.0f : 0.0f;
        p.maps[0] = mt.glitter ? filterCode(m.glitter.sampler.filter) : -1;
        p.maps[1] = mt.wavy ? filterCode(m.detail.sampler.filter) : -1;
        p.maps[2] = mt.sparkle ? filterCode(m.sparkleMap.sampler.filter) : -1;
        p.maps[3] = mt.albedo ? filterCode(m.albedoTexture->sampler.filter) : -1;
        p.flags[0] = matId;
        p.flags[1] = m.mapping == Mapping::WorldXZ ? 0 : 1;
        p.flags[2] = scene.render.derivatives == Derivatives::Fine ? 1 : 0;
        glNamedBufferSubData(drawUbo, 0, sizeof p, &p);
        const std::array<std::pair<const Texture*, const SamplerDesc*>, 5> maps{{
            {mt.glitter, &m.glitter.sampler},
            {mt.wavy, &m.detail.sampler},
            {mt.small, &m.detail.sampler},
            {mt.sparkle, &m.sparkleMap.sampler},
            {mt.albedo, m.albedoTexture ? &m.albedoTexture->sampler : nullptr},
        }};
        for (GLuint unit = 0; unit < maps.size(); ++unit) {
            const auto& [tex, sd] = maps[unit];
            glBindTextureUnit(unit, tex ? gpu.nameOf(tex) : 0);
            glBindSampler(unit, tex ? sampler(tex, *sd) : 0);
        }
        if (d.cull == raster::CullMode::Back) {
            glEnable(GL_CULL_FACE);
            glCullFace(GL_BACK);
        } else {
            glDisable(GL_CULL_FACE);
        }
        glDrawElements(
            GL_TRIANGLES, static_cast<GLsizei>(3u * d.triangleCount), GL_UNSIGNED_INT,
            reinterpret_cast<const void*>(static_cast<std::uintptr_t>(
                3u * static_cast<std::size_t>(d.firstTriangle) * sizeof(std::uint32_t))));
    }
    glDisable(GL_CULL_FACE);
    glDisable(GL_DEPTH_TEST);
    checkGl("geometry pass");
    return t;
}

} // namespace sandref::gl
