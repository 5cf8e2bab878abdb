// The GL port's frame (gl/renderer.h): host preparation through the reference's modules, then
// the geometry, lighting, bloom and Compose passes of shaders/, and the read-back.
#include "sandref/gl/renderer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include <epoxy/gl.h>

#include "gl_internal.h"
#include "sandref/core/error.h"
#include "sandref/gbuffer/gbuffer.h"
#include "sandref/gl/textures.h"
#include "sandref/mesh/geometry.h"
#include "sandref/passes/camera.h"
#include "sandref/passes/frame_output.h"
#include "sandref/passes/post.h"
#include "sandref/scene/needs.h"
#include "sandref/texture/texture_io.h"

namespace sandref::gl {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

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

// std140 / std430 images of the shaders' blocks.
struct DrawParamsBlock {
    float albedo[4];
    float invTile[4];
    float normals[4];
    float mapping[4];
    std::int32_t maps[4];
    std::int32_t flags[4];
};
static_assert(sizeof(DrawParamsBlock) == 96);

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

struct ComposeBlock {
    float tone[4];
    float filter[4];
    std::int32_t modes[4];
};
static_assert(sizeof(ComposeBlock) == 48);

void put3(float* dst, const Vec3& v, float w = 0.0f) {
    dst[0] = v.x;
    dst[1] = v.y;
    dst[2] = v.z;
    dst[3] = w;
}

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
    GLuint texture(GLenum internal, int w, int h) {
        GLuint t = 0;
        glCreateTextures(GL_TEXTURE_2D, 1, &t);
        textures.push_back(t);
        glTextureStorage2D(t, 1, internal, w, h);
        glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        return t;
    }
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

// Reads colour attachment `index` (or the depth buffer when index < 0) as `comps` floats per
// pixel, rows top-down.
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

// Moves every vertex in front of the camera onto the 24.8 sub-pixel grid of raster spec §4.3
// (round half away from zero, in y-down image space, as the reference snaps), keeping z and w.
// The driver then interpolates attributes from positions that already are the snapped ones, so
// its attribute convention becomes the reference's (spec §12.3) while coverage is unchanged.
// Vertices behind the eye or beyond the reference's guard band (2^14 pixels) are left as they
// are: clipping, not snapping, decides there.
void snapToSubpixelGrid(std::vector<Vec4>& clip, int width, int height) {
    const double W = width, H = height, guard = 16384.0;
    for (Vec4& v : clip) {
        const double w = static_cast<double>(v.w);
        if (!(w > 0.0)) {
            continue;
        }
        const double xw = (static_cast<double>(v.x) / w * 0.5 + 0.5) * W;
        const double yw = (0.5 - static_cast<double>(v.y) / w * 0.5) * H;
        if (!(std::fabs(xw) < guard && std::fabs(yw) < guard)) {
            continue;
        }
        const double xs = std::round(256.0 * xw) / 256.0;
        const double ys = std::round(256.0 * yw) / 256.0;
        v.x = static_cast<float>((xs / W * 2.0 - 1.0) * w);
        v.y = static_cast<float>((1.0 - ys / H * 2.0) * w);
    }
}

// Replaces the texels of every texture of `set` by the level files of the export in `dir`
// (GlOptions::textureDir).
void useExportedTextures(TextureSet& set, const std::string& dir) {
    const std::string manifest = dir + "/manifest.json";
    std::vector<Texture> exported = importTextures(dir);
    // The export's texture for `tex`: its name, generator parameters (seed, size, sigma, ...,
    // by name: the manifest lists them in its own order and writes float parameters in their
    // shortest decimal form, so they are compared as float), format, colour space and level
    // sizes. Two textures may share a name (two glitter maps of different parameters).
    const auto matches = [](const Texture& e, const Texture& tex) {
        bool same = e.name == tex.name && e.format == tex.format &&
                    e.colorSpace == tex.colorSpace && e.levels.size() == tex.levels.size() &&
                    e.generator == tex.generator &&
                    e.generatorParams.size() == tex.generatorParams.size();
        for (std::size_t l = 0; same && l < tex.levels.size(); ++l) {
            same = e.levels[l].width == tex.levels[l].width &&
                   e.levels[l].height == tex.levels[l].height;
        }
        for (const auto& param : tex.generatorParams) {
            const std::string& key = param.first;
            const auto value = param.second;
            const auto p = std::find_if(e.generatorParams.begin(), e.generatorParams.end(),
                                        [&](const auto& q) { return q.first == key; });
            same = same && p != e.generatorParams.end() &&
                   static_cast<float>(p->second) == static_cast<float>(value);
        }
        return same;
    };
    for (const auto& owned : set.owned) {
        Texture& tex = *owned;
        const auto named = [&](const Texture& e) { return e.name == tex.name; };
        if (std::find_if(exported.begin(), exported.end(), named) == exported.end()) {
            throw InputError(manifest + ": has no texture \"" + tex.name +
                             "\", which the scene needs");
        }
        const auto it = std::find_if(exported.begin(), exported.end(),
                                     [&](const Texture& e) { return matches(e, tex); });
        if (it == exported.end()) {
            throw InputError(manifest + ": texture \"" + tex.name +
                             "\" was exported with another generator, parameters, format, "
                             "colour space or level sizes than the scene's");
        }
        tex.levels = std::move(it->levels);
        exported.erase(it); // its levels are taken
    }
}

} // namespace

GlFrame renderGl(const Context& ctx, const Scene& scene, const GlOptions& opt) {
    const auto tStart = Clock::now();
    GlFrame out;
    const int W = scene.render.width, H = scene.render.height;

    // Host side: exactly the reference's geometry, textures and camera.
    auto t0 = Clock::now();
    const Geometry geo = buildGeometry(scene);
    const FrameNeeds needs = analyseNeeds(scene);
    TextureSet texSet = prepareTextures(scene, needs);
    if (!opt.textureDir.empty()) {
        useExportedTextures(texSet, opt.textureDir);
    }
    const CameraSetup cam = makeCameraSetup(scene.camera, W, H);
    std::vector<Vec4> clip = transformVertices(geo, cam);
    if (opt.snappedAttributes) {
        snapToSubpixelGrid(clip, W, H);
    }
    out.ms.prepare = msSince(t0);

    t0 = Clock::now();
    Objects obj;
    GLuint vao = 0;
    glCreateVertexArrays(1, &vao);
    obj.vertexArrays.push_back(vao);
    const auto attribute = [&](GLuint loc, const void* data, std::size_t count, int comps) {
        const GLuint b = obj.buffer(data, count * static_cast<std::size_t>(comps) * sizeof(float));
        glVertexArrayVertexBuffer(vao, loc, b, 0, comps * static_cast<GLsizei>(sizeof(float)));
        glVertexArrayAttribFormat(vao, loc, comps, GL_FLOAT, GL_FALSE, 0);
        glVertexArrayAttribBinding(vao, loc, loc);
        glEnableVertexArrayAttrib(vao, loc);
    };
    const std::size_t nv = geo.positions.size();
    attribute(0, clip.data(), nv, 4);
    attribute(1, geo.positions.data(), nv, 3);
    attribute(2, geo.normals.data(), nv, 3);
    // Meshes without UVs (height fields on worldXZ) have no tangents or UVs: zeros (w = 0 is
    // "no UV frame" to the geometry shader).
    const std::vector<Vec4> noTangents(geo.tangents.size() == nv ? 0 : nv, Vec4{0.0f});
    const std::vector<Vec2> noUvs(geo.uvs.size() == nv ? 0 : nv, Vec2{0.0f});
    attribute(3, geo.tangents.size() == nv ? geo.tangents.data() : noTangents.data(), nv, 4);
    attribute(4, geo.uvs.size() == nv ? geo.uvs.data() : noUvs.data(), nv, 2);
    glVertexArrayElementBuffer(
        vao, obj.buffer(geo.indices.data(), geo.indices.size() * sizeof(std::uint32_t)));

    GpuTextureSet gpuTex;
    gpuTex.upload(texSet);
    const int maxAniso = ctx.info().maxAnisotropy;
    const auto sampler = [&](const Texture* t, const SamplerDesc& sd) -> GLuint {
        if (t == nullptr) {
            return 0;
        }
        const GLuint s = makeSampler(sd, t->levels.size() > 1, maxAniso);
        obj.samplers.push_back(s);
        return s;
    };
    checkGl("uploading the scene");
    glFinish();
    out.ms.upload = msSince(t0);

    // --- Geometry pass (spec §2, §8, §9) ---
    t0 = Clock::now();
    if (opt.upperLeftOrigin) {
        glClipControl(GL_UPPER_LEFT, GL_NEGATIVE_ONE_TO_ONE);
    } else {
        glClipControl(GL_LOWER_LEFT, GL_NEGATIVE_ONE_TO_ONE);
    }
    const bool rowsDown = opt.upperLeftOrigin;
    const GLuint gAlbedo = obj.texture(GL_RGBA32F, W, H);
    const GLuint gNormal = obj.texture(GL_RGBA32F, W, H);
    const GLuint gSurface = obj.texture(GL_RGBA32F, W, H);
    const GLuint gGeo = obj.texture(GL_RGBA32F, W, H);
    const GLuint gMapping = obj.texture(GL_RGBA32F, W, H);
    const GLuint gDepth = obj.texture(GL_DEPTH_COMPONENT32F, W, H);
    const GLuint gFbo =
        obj.framebuffer({gAlbedo, gNormal, gSurface, gGeo, gMapping}, gDepth, "G-buffer");
    const GLuint geomProg = ctx.program(static_cast<int>(Program::Geometry));

    glViewport(0, 0, W, H);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, gFbo);
    const float zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    const float noMaterial[4] = {0.0f, 0.0f, 0.0f, -1.0f};
    const float one = 1.0f;
    glClearNamedFramebufferfv(gFbo, GL_COLOR, 0, zero);
    glClearNamedFramebufferfv(gFbo, GL_COLOR, 1, noMaterial);
    glClearNamedFramebufferfv(gFbo, GL_COLOR, 2, zero);
    glClearNamedFramebufferfv(gFbo, GL_COLOR, 3, zero);
    glClearNamedFramebufferfv(gFbo, GL_COLOR, 4, zero);
    glClearNamedFramebufferfv(gFbo, GL_DEPTH, 0, &one);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glFrontFace(opt.frontFaceCcw ? GL_CCW : GL_CW);
    glUseProgram(geomProg);
    glBindVertexArray(vao);
    const GLuint drawUbo = obj.buffer(nullptr, sizeof(DrawParamsBlock));
    glBindBufferBase(GL_UNIFORM_BUFFER, 0, drawUbo);
    for (const raster::DrawRange& d : geo.draws) {
        if (d.triangleCount == 0) {
            continue;
        }
        const std::uint16_t matId = geo.triangleMaterial[d.firstTriangle];
        const Material& m = scene.materials[matId];
        const MaterialTextures& mt = texSet.perMaterial[matId];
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
        p.mapping[2] = needs.shading[matId].sand ? 1.0f : 0.0f;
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
            glBindTextureUnit(unit, tex ? gpuTex.nameOf(tex) : 0);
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
    glFinish();
    out.ms.geometry = msSince(t0);

    // --- Lighting pass (spec §2) ---
    t0 = Clock::now();
    std::array<GLuint, 7> lTex{};
    for (GLuint& t : lTex) {
        t = obj.texture(GL_RGBA32F, W, H);
    }
    const GLuint lFbo = obj.framebuffer({lTex.begin(), lTex.end()}, 0, "lighting targets");
    const GLuint lightProg = ctx.program(static_cast<int>(Program::Lighting));
    const Vec3& bg = scene.render.background;
    const float background[4] = {bg.x, bg.y, bg.z, 0.0f};
    glClearNamedFramebufferfv(lFbo, GL_COLOR, 0, background);
    for (GLint i = 1; i < 7; ++i) {
        glClearNamedFramebufferfv(lFbo, GL_COLOR, i, zero);
    }
    FrameParamsBlock fp{};
    std::memcpy(fp.invViewProj, &cam.invViewProjF[0][0], sizeof fp.invViewProj);
    put3(fp.eye, cam.eye, static_cast<float>(W));
    put3(fp.forward, cam.forward, static_cast<float>(H));
    put3(fp.ambient, scene.ambient);
    fp.counts[0] = static_cast<std::int32_t>(scene.lights.size());
    fp.counts[1] = rowsDown ? 1 : 0;
    fp.counts[2] = needs.gbuffer.roughness ? 1 : 0;
    std::vector<MaterialBlock> mats;
    for (const ShadingParams& s : needs.shading) {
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
    glBindTextureUnit(0, gAlbedo);
    glBindTextureUnit(1, gNormal);
    glBindTextureUnit(2, gSurface);
    glBindTextureUnit(3, gDepth);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, lFbo);
    glUseProgram(lightProg);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    checkGl("lighting pass");
    glFinish();
    out.ms.lighting = msSince(t0);

    // --- Post: bloom and Compose / Copy (spec §11) ---
    t0 = Clock::now();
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
        glBindTextureUnit(0, lTex[0]);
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
    glBindTextureUnit(0, lTex[0]);
    glBindTextureUnit(1, bloomTex);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, cFbo);
    glUseProgram(composeProg);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    checkGl("Compose");
    glFinish();
    out.ms.post = msSince(t0);

    // --- Read-back into the reference's frame layout ---
    t0 = Clock::now();
    const std::vector<float> g0 = readFloats(gFbo, 0, W, H, rowsDown);
    const std::vector<float> g1 = readFloats(gFbo, 1, W, H, rowsDown);
    const std::vector<float> g2 = readFloats(gFbo, 2, W, H, rowsDown);
    const std::vector<float> g3 = readFloats(gFbo, 3, W, H, rowsDown);
    const std::vector<float> g4 = readFloats(gFbo, 4, W, H, rowsDown);
    const std::vector<float> depth = readFloats(gFbo, -1, W, H, rowsDown);
    std::array<std::vector<float>, 7> lit;
    for (int i = 0; i < 7; ++i) {
        lit[static_cast<std::size_t>(i)] = readFloats(lFbo, i, W, H, rowsDown);
    }
    const std::vector<float> display = readFloats(cFbo, 0, W, H, rowsDown);
    const std::vector<std::uint8_t> srgb = readBytes(cFbo, 1, W, H, rowsDown);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glUseProgram(0);
    glBindVertexArray(0);
    out.ms.readback = msSince(t0);

    const std::size_t n = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
    Frame& f = out.frame;
    f.camera = cam;
    GBufferLayout all;
    all.viewDepth = all.geoNormal = all.normal = all.albedo = true;
    all.roughness = all.metalness = all.uv = all.sparkle = true;
    all.materialId = all.sandMask = true;
    GBuffer& gb = f.gbuffer;
    gb.allocate(W, H, all);
    f.layers.width = W;
    f.layers.height = H;
    f.layers.beauty.assign(4 * n, 0.0f);
    const bool wantLayers = scene.outputWanted(Output::Layers);
    for (std::size_t l = 0; l < f.layers.layer.size(); ++l) {
        if (wantLayers && needs.layer[l]) {
            f.layers.layer[l].assign(3 * n, 0.0f);
        }
    }
    f.display.assign(3 * n, 0.0f);
    f.srgb8.assign(3 * n, 0);
    f.layers.position.assign(3 * n, 0.0f);
    std::fill(gb.materialId.begin(), gb.materialId.end(), -1.0f);
    std::fill(gb.sandMask.begin(), gb.sandMask.end(), 0.0f);
    for (std::size_t i = 0; i < n; ++i) {
        for (int c = 0; c < 4; ++c) {
            f.layers.beauty[4 * i + static_cast<std::size_t>(c)] =
                lit[0][4 * i + static_cast<std::size_t>(c)];
        }
        for (int c = 0; c < 3; ++c) {
            const std::size_t k = static_cast<std::size_t>(c);
            for (std::size_t l = 0; l < f.layers.layer.size(); ++l) {
                if (!f.layers.layer[l].empty()) {
                    f.layers.layer[l][3 * i + k] = lit[1 + l][4 * i + k];
                }
            }
            f.display[3 * i + k] = display[4 * i + k];
            f.srgb8[3 * i + k] = srgb[4 * i + k];
        }
        gb.depth[i] = depth[i];
        const float id = g1[4 * i + 3];
        if (!(id >= 0.0f)) {
            continue; // nothing drawn: every plane keeps its empty value
        }
        gb.material[i] = static_cast<std::uint16_t>(id);
        gb.materialId[i] = id;
        for (int c = 0; c < 3; ++c) {
            const std::size_t k = static_cast<std::size_t>(c);
            gb.albedo[3 * i + k] = g0[4 * i + k];
            gb.normal[3 * i + k] = g1[4 * i + k];
            gb.geoNormal[3 * i + k] = g3[4 * i + k];
            f.layers.position[3 * i + k] = lit[6][4 * i + k];
        }
        gb.sandMask[i] = g0[4 * i + 3];
        gb.roughness[i] = g2[4 * i];
        gb.metalness[i] = g2[4 * i + 1];
        gb.sparkle[i] = g2[4 * i + 2];
        gb.viewDepth[i] = g2[4 * i + 3];
        gb.uv[2 * i] = g4[4 * i];
        gb.uv[2 * i + 1] = g4[4 * i + 1];
    }
    f.stats.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    out.ms.total = msSince(tStart);
    f.stats.ms.total = out.ms.total;
    return out;
}

std::vector<ExrChannel> gbufferChannels(const GlFrame& g) {
    const GBuffer& gb = g.frame.gbuffer;
    const Buffer<float>& P = g.frame.layers.position;
    return {{"windowDepth", gb.depth.data(), 1},
            {"P.X", P.data(), 3},
            {"P.Y", P.data() + 1, 3},
            {"P.Z", P.data() + 2, 3},
            {"materialId", gb.materialId.data(), 1},
            {"Nshade.X", gb.normal.data(), 3},
            {"Nshade.Y", gb.normal.data() + 1, 3},
            {"Nshade.Z", gb.normal.data() + 2, 3},
            {"albedo.R", gb.albedo.data(), 3},
            {"albedo.G", gb.albedo.data() + 1, 3},
            {"albedo.B", gb.albedo.data() + 2, 3},
            {"roughness", gb.roughness.data(), 1},
            {"metalness", gb.metalness.data(), 1},
            {"sparkleValue", gb.sparkle.data(), 1},
            {"sandMask", gb.sandMask.data(), 1},
            {"A", g.frame.layers.beauty.data() + 3, 4}};
}

} // namespace sandref::gl
