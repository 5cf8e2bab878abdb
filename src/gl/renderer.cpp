// The GL port's frame (gl/renderer.h): renderGl runs the passes of frame_passes.h in order and
// times each up to a glFinish; the host preparation and the upload are here.
#include "sandref/gl/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <epoxy/gl.h>

#include "frame_passes.h"
#include "sandref/core/error.h"
#include "sandref/gl/context.h"
#include "sandref/passes/frame_output.h"
#include "sandref/texture/texture_io.h"

namespace sandref::gl {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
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

HostFrame prepareHost(const Scene& scene, const GlOptions& opt) {
    const int W = scene.render.width, H = scene.render.height;
    HostFrame h;
    h.geo = buildGeometry(scene);
    h.needs = analyseNeeds(scene);
    h.textures = prepareTextures(scene, h.needs);
    if (!opt.textureDir.empty()) {
        useExportedTextures(h.textures, opt.textureDir);
    }
    h.cam = makeCameraSetup(scene.camera, W, H);
    h.clip = transformVertices(h.geo, h.cam);
    if (opt.snappedAttributes) {
        snapToSubpixelGrid(h.clip, W, H);
    }
    return h;
}

GLuint uploadScene(Objects& obj, const HostFrame& host, GpuTextureSet& gpu) {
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
    const std::size_t nv = host.geo.positions.size();
    attribute(0, host.clip.data(), nv, 4);
    attribute(1, host.geo.positions.data(), nv, 3);
    attribute(2, host.geo.normals.data(), nv, 3);
    // Meshes without UVs (height fields on worldXZ) have no tangents or UVs: zeros (w = 0 is
    // "no UV frame" to the geometry shader).
    const std::vector<Vec4> noTangents(host.geo.tangents.size() == nv ? 0 : nv, Vec4{0.0f});
    const std::vector<Vec2> noUvs(host.geo.uvs.size() == nv ? 0 : nv, Vec2{0.0f});
    attribute(3, host.geo.tangents.size() == nv ? host.geo.tangents.data() : noTangents.data(), nv,
              4);
    attribute(4, host.geo.uvs.size() == nv ? host.geo.uvs.data() : noUvs.data(), nv, 2);
    glVertexArrayElementBuffer(
        vao, obj.buffer(host.geo.indices.data(), host.geo.indices.size() * sizeof(std::uint32_t)));

    gpu.upload(host.textures);
    checkGl("uploading the scene");
    return vao;
}

GlFrame renderGl(const Context& ctx, const Scene& scene, const GlOptions& opt) {
    const auto tStart = Clock::now();
    GlFrame out;
    const int W = scene.render.width, H = scene.render.height;
    const bool rowsDown = opt.upperLeftOrigin; // GL_UPPER_LEFT: row 0 is the top (GlOptions)

    auto t0 = Clock::now();
    const HostFrame host = prepareHost(scene, opt);
    out.ms.prepare = msSince(t0);

    t0 = Clock::now();
    Objects obj;
    GpuTextureSet gpu; // deleted before obj, as the frame's other objects
    const GLuint vao = uploadScene(obj, host, gpu);
    glFinish();
    out.ms.upload = msSince(t0);

    t0 = Clock::now();
    const GeometryTargets g = geometryPass(ctx, obj, scene, host, vao, gpu, opt);
    glFinish();
    out.ms.geometry = msSince(t0);

    t0 = Clock::now();
    const LightingTargets lit = lightingPass(ctx, obj, scene, host, g, rowsDown);
    glFinish();
    out.ms.lighting = msSince(t0);

    t0 = Clock::now();
    const GLuint composeFbo = postPass(ctx, obj, scene, lit);
    glFinish();
    out.ms.post = msSince(t0);

    t0 = Clock::now();
    const ReadBack r = readTargets(g, lit, composeFbo, W, H, rowsDown);
    out.ms.readback = msSince(t0);

    fillFrame(scene, host, r, out.frame);
    out.ms.total = msSince(tStart);
    out.frame.stats.ms.total = out.ms.total;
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
