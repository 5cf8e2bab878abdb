// renderPixel (`sandref probe`): one pixel of a frame from only what its 2x2 quad needs, and
// prepareFrameFor, the stages before the resolve restricted to a scissor.
#include "sandref/passes/pixel_frame.h"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "clock.h"
#include "sandref/core/srgb.h"
#include "sandref/passes/frame_output.h"
#include "sandref/passes/lighting.h"

namespace sandref {

using detail::Clock;
using detail::msSince;

PreparedFrame prepareFrameFor(const Scene& scene, const Rect& scissor, RenderStats& st,
                              bool everyMaterial) {
    PreparedFrame pf;
    auto t0 = Clock::now();
    pf.geometry = buildGeometry(scene);
    st.ms.load = msSince(t0);
    st.skippedObjStatements = pf.geometry.skipped;
    pf.needs = analyseNeeds(scene);
    rasterizeView(scene, pf.geometry, DVec2{0.0}, scissor, pf.camera, pf.raster, pf.tileHasCoverage,
                  st);

    // Textures only for the materials visible inside the scissor: the others' needs are
    // switched off for texture preparation only (their maps are never sampled).
    t0 = Clock::now();
    std::vector<bool> visible(scene.materials.size(), everyMaterial);
    const raster::VisBuffer& vis = pf.raster.vis;
    for (int y = std::max(0, scissor.y0); y < std::min(vis.height, scissor.y1); ++y) {
        for (int x = std::max(0, scissor.x0); x < std::min(vis.width, scissor.x1); ++x) {
            const std::uint32_t t = vis.triangle[static_cast<std::size_t>(y) * vis.width + x];
            if (t != raster::kNoTriangle) {
                visible[pf.geometry.triangleMaterial[pf.raster.triangles[t].sourceTriangle]] = true;
            }
        }
    }
    FrameNeeds texNeeds = pf.needs;
    for (std::size_t i = 0; i < visible.size(); ++i) {
        if (!visible[i]) {
            texNeeds.shading[i].sand = false;
            texNeeds.shading[i].glint.enabled = false;
            texNeeds.shading[i].sparkle.enabled = false;
        }
    }
    Scene texScene;
    const Scene* forTextures = &scene;
    if (std::find(visible.begin(), visible.end(), false) != visible.end()) {
        // Albedo textures are read whatever the needs say: drop them for invisible materials.
        texScene.materials = scene.materials;
        for (std::size_t i = 0; i < visible.size(); ++i) {
            if (!visible[i]) {
                texScene.materials[i].albedoTexture.reset();
            }
        }
        forTextures = &texScene;
    }
    pf.textures = prepareTextures(*forTextures, texNeeds);
    st.ms.textures = msSince(t0);
    st.texturesGenerated = static_cast<int>(pf.textures.owned.size());
    for (const auto& t : pf.textures.owned) {
        st.textureBytes += t->bytes();
    }
    return pf;
}

namespace {

// The value of every EXR channel of `frame` (exrChannels' names and order) at buffer index `i`.
std::vector<std::pair<std::string, float>> channelsAt(const Scene& scene, const Frame& frame,
                                                      std::size_t i) {
    std::vector<std::pair<std::string, float>> out;
    for (const ExrChannel& c : exrChannels(scene, frame)) {
        out.emplace_back(c.name, c.plane[i * static_cast<std::size_t>(c.stride)]);
    }
    return out;
}

// The pixel-centre view's G-buffer of the quad, as the frame resolves it.
void resolveQuad(const Scene& scene, const PreparedFrame& pf, const Rect& quad, GBuffer& gb) {
    gb.allocate(quad.width(), quad.height(), pf.needs.gbuffer);
    gb.originX = quad.x0;
    gb.originY = quad.y0;
    resolveTile(pf.resolveContext(scene), quad, gb);
}

// A frame's values at pixel (x, y) into `f`.
void takePixel(const Scene& scene, const Frame& frame, int x, int y, PixelFrame& f) {
    const std::size_t p =
        static_cast<std::size_t>(y) * static_cast<std::size_t>(frame.layers.width) +
        static_cast<std::size_t>(x);
    for (int c = 0; c < 4; ++c) {
        f.beauty[static_cast<std::size_t>(c)] = frame.layers.beauty[4 * p + c];
    }
    for (int c = 0; c < 3; ++c) {
        f.display[static_cast<std::size_t>(c)] = frame.display[3 * p + c];
        f.srgb8[static_cast<std::size_t>(c)] = frame.srgb8[3 * p + c];
    }
    f.channels = channelsAt(scene, frame, p);
}

} // namespace

PixelFrame renderPixel(const Scene& scene, int x, int y, ComposeProbe* probe) {
    PixelFrame f;
    const int W = scene.render.width, H = scene.render.height;
    // The pixel's quad: its other pixels are the helper pixels of its derivatives.
    const int qx = x & ~1, qy = y & ~1;
    const Rect quad{qx, qy, std::min(qx + 2, W), std::min(qy + 2, H)};
    const bool oneFloatView =
        scene.render.samplesPerPixel == 1 && scene.render.precision == Precision::Float;
    if (scene.render.compose.bloom.enabled || !oneFloatView) {
        RenderStats stats;
        RenderOptions opts;
        opts.composeProbe = probe;
        opts.keepDisplay = true;
        if (scene.render.compose.bloom.enabled) {
            f.method = "frame"; // bloom spreads light across the image: the whole frame
            f.prepared = prepareFrame(scene, stats);
        } else {
            // Supersampled or double: every view of the frame inside the quad only. A sample's
            // view may see other materials than the centre's, so every material's textures.
            f.method = "window";
            opts.window = quad;
            f.prepared = prepareFrameFor(scene, quad, stats, /*everyMaterial=*/true);
        }
        const Frame frame = renderPrepared(scene, f.prepared, opts, stats);
        takePixel(scene, frame, x, y, f);
        resolveQuad(scene, f.prepared, quad, f.gbuffer);
        return f;
    }
    f.method = "quad";
    RenderStats stats;
    f.prepared = prepareFrameFor(scene, quad, stats);
    const PreparedFrame& pf = f.prepared;
    resolveQuad(scene, pf, quad, f.gbuffer);

    // The lighting pass on the quad (a window of layer buffers) and post of the pixel: a frame
    // of the quad's size, whose channels are the EXR's.
    Frame win;
    win.gbuffer = f.gbuffer;
    const Vec3 bg = scene.render.background;
    allocateLayerBuffers(win.layers, quad.width(), quad.height(), pf.needs,
                         scene.outputWanted(Output::Layers), scene.outputWanted(Output::Position),
                         bg);
    win.layers.originX = quad.x0;
    win.layers.originY = quad.y0;
    LightingCounts counts;
    shadeTile(makeLightingFrame(scene, pf.needs, pf.camera), gbufferView(f.gbuffer), quad,
              win.layers, counts, &bg);
    const std::size_t i = win.layers.index(x, y);
    for (int c = 0; c < 4; ++c) {
        f.beauty[static_cast<std::size_t>(c)] = win.layers.beauty[4 * i + c];
    }
    // Compose and Copy are per pixel without bloom: a 1x1 image gives the frame's values.
    const float rgb[3] = {f.beauty[0], f.beauty[1], f.beauty[2]};
    ComposeProbe one;
    postProcess(scene.render.compose, 1, 1, rgb, f.display.data(), probe ? &one : nullptr);
    if (probe != nullptr) {
        probe->filled = one.filled;
        probe->trace = one.trace;
    }
    encodeSrgb8(f.display.data(), 1, f.srgb8.data());
    win.display.assign(3 * static_cast<std::size_t>(quad.width() * quad.height()), 0.0f);
    std::copy_n(f.display.data(), 3, win.display.data() + 3 * i);
    f.channels = channelsAt(scene, win, i);
    return f;
}

} // namespace sandref
