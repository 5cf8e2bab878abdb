// render(): every stage in order, with timings and counters.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>

#include "sandref/core/parallel.h"
#include "sandref/core/srgb.h"
#include "sandref/core/tiles.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/lighting.h"
#include "sandref/passes/pixel_frame.h"
#include "sandref/shading/compose.h"

#include <tbb/enumerable_thread_specific.h>

namespace sandref {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::size_t layerBufferBytes(const LayerBuffers& layers) noexcept {
    std::size_t b = (layers.beauty.size() + layers.position.size()) * sizeof(float);
    for (const auto& p : layers.layer) {
        b += p.size() * sizeof(float);
    }
    return b;
}

// Post (Compose or Copy) and the 8-bit encode of frame.layers.beauty into frame.display and
// frame.srgb8; the post figure of frame.stats.
void postFrame(const Scene& scene, const RenderOptions& options, Frame& frame) {
    const auto t0 = Clock::now();
    const std::size_t n = static_cast<std::size_t>(frame.layers.width) *
                          static_cast<std::size_t>(frame.layers.height);
    // Every value of both is written by postProcess: no fill. The float display image is kept
    // only when something reads it (the compose channels, a probe, the caller); otherwise each
    // row passes through a scratch row on its way to the 8-bit encode.
    const bool keepDisplay = options.keepDisplay || options.composeProbe != nullptr ||
                             scene.outputWanted(Output::Compose);
    if (keepDisplay) {
        resizeForOverwrite(frame.display, 3 * n);
    } else {
        frame.display.clear();
        frame.display.shrink_to_fit();
    }
    resizeForOverwrite(frame.srgb8, 3 * n);
    postProcess(scene.render.compose, frame.layers.width, frame.layers.height,
                PostInput{frame.layers.beauty.data(), 4},
                keepDisplay ? frame.display.data() : nullptr, frame.srgb8.data(),
                options.composeProbe);
    frame.stats.ms.post = msSince(t0);
}

// The camera, vertex transform and rasterization of prepareFrame, inside `scissor` (empty: the
// whole image).
void rasterizeFrame(const Scene& scene, PreparedFrame& pf, RenderStats& st, const Rect& scissor) {
    const int W = scene.render.width, H = scene.render.height, tile = scene.render.tileSize;
    auto t0 = Clock::now();
    pf.camera = makeCameraSetup(scene.camera, W, H);
    const std::vector<Vec4> clip = transformVertices(pf.geometry, pf.camera);
    const double transformMs = msSince(t0);

    raster::DrawInput input;
    input.width = W;
    input.height = H;
    input.tileSize = tile;
    input.fillRule = scene.render.fillRule == FillRuleMode::BottomLeft
                         ? raster::FillRule::BottomLeft
                         : raster::FillRule::TopLeft;
    input.interpolation = scene.render.interpolation == InterpolationMode::Unsnapped
                              ? raster::Interpolation::Unsnapped
                              : raster::Interpolation::Snapped;
    input.scissor = scissor;
    input.clipPositions = clip;
    input.indices = pf.geometry.indices;
    input.draws = pf.geometry.draws;
    const TileGrid grid(W, H, tile);
    pf.tileHasCoverage.assign(static_cast<std::size_t>(grid.count()), 0);
    // The rasterizer calls back only for tiles that received triangles.
    raster::rasterizeInto(input, pf.raster, [&](const Rect& r) {
        pf.tileHasCoverage[static_cast<std::size_t>(grid.indexAt(r.x0, r.y0))] = 1;
    });
    st.raster = pf.raster.stats;
    st.ms.setup = transformMs + pf.raster.stats.setupMs;
    st.ms.binning = pf.raster.stats.binningMs;
    st.ms.raster = pf.raster.stats.rasterMs;
}

} // namespace

void shadeFrame(const Scene& scene, const FrameNeeds& needs, const GBufferView& gb,
                const RenderOptions& options, Frame& frame) {
    RenderStats& st = frame.stats;
    auto t0 = Clock::now();
    allocateLayerBuffers(frame.layers, gb.width, gb.height, needs,
                         scene.outputWanted(Output::Layers), scene.outputWanted(Output::Position),
                         scene.render.background);
    lightingPass(makeLightingFrame(scene, needs, frame.camera), gb, scene.render.tileSize,
                 frame.layers, st);
    st.ms.lighting = msSince(t0);
    if (options.progress) {
        options.progress(1.0);
    }
    st.layerBufferBytes = layerBufferBytes(frame.layers);
    postFrame(scene, options, frame);
}

PreparedFrame prepareFrame(const Scene& scene, RenderStats& st, PreparedFrame&& recycle) {
    PreparedFrame pf;
    pf.raster = std::move(recycle.raster);
    auto t0 = Clock::now();
    pf.geometry = buildGeometry(scene);
    st.ms.load = msSince(t0);

    t0 = Clock::now();
    pf.needs = analyseNeeds(scene);
    pf.textures = prepareTextures(scene, pf.needs);
    st.ms.textures = msSince(t0);
    st.texturesGenerated = static_cast<int>(pf.textures.owned.size());
    for (const auto& t : pf.textures.owned) {
        st.textureBytes += t->bytes();
    }

    rasterizeFrame(scene, pf, st, Rect{});
    return pf;
}

PreparedFrame prepareFrameFor(const Scene& scene, const Rect& scissor, RenderStats& st) {
    PreparedFrame pf;
    auto t0 = Clock::now();
    pf.geometry = buildGeometry(scene);
    st.ms.load = msSince(t0);
    pf.needs = analyseNeeds(scene);
    rasterizeFrame(scene, pf, st, scissor);

    // Textures only for the materials visible inside the scissor: the others' needs are
    // switched off for texture preparation only (their maps are never sampled).
    t0 = Clock::now();
    std::vector<bool> visible(scene.materials.size(), false);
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

PixelFrame renderPixel(const Scene& scene, int x, int y, ComposeProbe* probe) {
    PixelFrame f;
    const int W = scene.render.width, H = scene.render.height;
    const std::size_t p =
        static_cast<std::size_t>(y) * static_cast<std::size_t>(W) + static_cast<std::size_t>(x);
    if (scene.render.compose.bloom.enabled) {
        RenderStats stats;
        f.prepared = prepareFrame(scene, stats);
        RenderOptions opts;
        opts.composeProbe = probe;
        opts.keepDisplay = true;
        Frame frame = renderPrepared(scene, f.prepared, opts, stats);
        for (int c = 0; c < 4; ++c) {
            f.beauty[static_cast<std::size_t>(c)] = frame.layers.beauty[4 * p + c];
        }
        for (int c = 0; c < 3; ++c) {
            f.display[static_cast<std::size_t>(c)] = frame.display[3 * p + c];
            f.srgb8[static_cast<std::size_t>(c)] = frame.srgb8[3 * p + c];
        }
        f.gbuffer = std::move(frame.gbuffer);
        return f;
    }
    // The pixel's quad: its other pixels are the helper pixels of its derivatives.
    const int qx = x & ~1, qy = y & ~1;
    const Rect quad{qx, qy, std::min(qx + 2, W), std::min(qy + 2, H)};
    RenderStats stats;
    f.prepared = prepareFrameFor(scene, quad, stats);
    const PreparedFrame& pf = f.prepared;
    // A G-buffer window holding the quad only, with the frame's planes.
    f.gbuffer.allocate(quad.width(), quad.height(), pf.needs.gbuffer);
    f.gbuffer.originX = quad.x0;
    f.gbuffer.originY = quad.y0;
    resolveTile(pf.resolveContext(scene), quad, f.gbuffer);

    const Vec3 bg = scene.render.background;
    f.beauty = {bg.x, bg.y, bg.z, 0.0f};
    if (f.gbuffer.covered(f.gbuffer.index(x, y))) {
        const LightingFrame lf = makeLightingFrame(scene, pf.needs, pf.camera);
        const ShadedPixel sp = shadeGBufferPixel(lf, gbufferView(f.gbuffer), x, y, nullptr);
        f.beauty = {sp.result.total.x, sp.result.total.y, sp.result.total.z, 1.0f};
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
    return f;
}

Frame render(const Scene& scene, const RenderOptions& options) {
    const auto tStart = Clock::now();
    const ThreadLimit limit(options.threads);
    RenderStats stats;
    const PreparedFrame pf = prepareFrame(scene, stats);
    Frame frame = renderPrepared(scene, pf, options, stats);
    frame.stats.ms.total = msSince(tStart);
    return frame;
}

Frame renderPrepared(const Scene& scene, const PreparedFrame& pf, const RenderOptions& options,
                     RenderStats stats, Frame&& recycle) {
    const auto tStart = Clock::now();
    const double before =
        stats.ms.load + stats.ms.textures + stats.ms.setup + stats.ms.binning + stats.ms.raster;
    Frame frame = std::move(recycle);
    frame.stats = stats;
    RenderStats& st = frame.stats;
    st.threads = activeThreadCount();
    const int W = scene.render.width, H = scene.render.height, tile = scene.render.tileSize;
    frame.camera = pf.camera;

    // The G-buffer resolve and the lighting pass, tile by tile: each tile is shaded right after
    // it is resolved, while its G-buffer is in the cache (docs/performance.md, "Resolve and
    // lighting in one pass"). Each tile's two parts are timed; the loop's wall time is split
    // between the two stages in proportion.
    auto t0 = Clock::now();
    GBuffer& gb = frame.gbuffer;
    gb.allocate(W, H, pf.needs.gbuffer, /*fill=*/false);
    const double gbufferAllocMs = msSince(t0);
    t0 = Clock::now();
    const Vec3 background = scene.render.background;
    allocateLayerBuffers(frame.layers, W, H, pf.needs, scene.outputWanted(Output::Layers),
                         scene.outputWanted(Output::Position), background, /*fill=*/false);
    const LightingFrame lf = makeLightingFrame(scene, pf.needs, pf.camera);
    const GBufferView view = gbufferView(gb);
    const double lightingAllocMs = msSince(t0);

    struct TileWork {
        Clock::duration resolve{}, shade{};
        LightingCounts counts;
    };
    tbb::enumerable_thread_specific<TileWork> work;
    const TileGrid grid(W, H, tile);
    const int nTiles = grid.count();
    std::atomic<int> done{0};
    const ResolveContext ctx = pf.resolveContext(scene);
    t0 = Clock::now();
    grid.parallelForEach([&](int t, const Rect& r) {
        TileWork& w = work.local();
        const bool covered = pf.tileHasCoverage[static_cast<std::size_t>(t)] != 0;
        const auto a = Clock::now();
        gb.fillRect(r); // the nothing-drawn values, while the tile is about to be in the cache
        if (covered) {
            resolveTile(ctx, r, gb);
        }
        const auto b = Clock::now();
        if (covered) { // shadeTile writes the nothing-drawn values of its uncovered pixels
            shadeTile(lf, view, r, frame.layers, w.counts, &background);
        } else {
            fillLayerRect(frame.layers, r, background);
        }
        w.resolve += b - a;
        w.shade += Clock::now() - b;
        if (options.progress) {
            options.progress(static_cast<double>(done.fetch_add(1) + 1) / nTiles);
        }
    });
    const double loopMs = msSince(t0);
    Clock::duration resolveTime{}, shadeTime{};
    LightingCounts counts;
    for (const TileWork& w : work) {
        resolveTime += w.resolve;
        shadeTime += w.shade;
        counts += w.counts;
    }
    const auto seconds = [](Clock::duration d) { return std::chrono::duration<double>(d).count(); };
    const double busy = seconds(resolveTime + shadeTime);
    const double resolveShare = busy > 0.0 ? seconds(resolveTime) / busy : 1.0;
    st.ms.gbuffer = gbufferAllocMs + loopMs * resolveShare;
    st.ms.lighting = lightingAllocMs + loopMs * (1.0 - resolveShare);
    st.gbufferBytes = gb.bytes();
    storeLightingCounts(counts, st);
    st.layerBufferBytes = layerBufferBytes(frame.layers);

    postFrame(scene, options, frame);
    st.ms.total = before + msSince(tStart);
    return frame;
}

} // namespace sandref
