// render(): every stage in order, with timings and counters.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <optional>

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include "sandref/core/srgb.h"
#include "sandref/shading/compose.h"
#include "sandref/passes/frame.h"
#include "sandref/core/parallel.h"

namespace sandref {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

} // namespace

PreparedFrame prepareFrame(const Scene& scene, RenderStats& st, PreparedFrame&& recycle) {
    PreparedFrame pf;
    pf.raster = std::move(recycle.raster);
    const int W = scene.render.width, H = scene.render.height, tile = scene.render.tileSize;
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

    t0 = Clock::now();
    pf.camera = makeCameraSetup(scene.camera, W, H);
    const std::vector<Vec4> clip = transformVertices(pf.geometry, pf.camera);
    const double transformMs = msSince(t0);

    raster::DrawInput input;
    input.width = W;
    input.height = H;
    input.tileSize = tile;
    input.clipPositions = clip;
    input.indices = pf.geometry.indices;
    input.draws = pf.geometry.draws;
    const int tilesX = (W + tile - 1) / tile, tilesY = (H + tile - 1) / tile;
    pf.tileHasCoverage.assign(static_cast<std::size_t>(tilesX * tilesY), 0);
    // The rasterizer calls back only for tiles that received triangles.
    raster::rasterizeInto(input, pf.raster, [&](const Rect& r) {
        pf.tileHasCoverage[static_cast<std::size_t>((r.y0 / tile) * tilesX + r.x0 / tile)] = 1;
    });
    st.raster = pf.raster.stats;
    st.ms.setup = transformMs + pf.raster.stats.setupMs;
    st.ms.binning = pf.raster.stats.binningMs;
    st.ms.raster = pf.raster.stats.rasterMs;
    return pf;
}

Frame render(const Scene& scene, const RenderOptions& options) {
    const auto tStart = Clock::now();
    std::optional<tbb::global_control> limit;
    if (options.threads > 0) {
        limit.emplace(tbb::global_control::max_allowed_parallelism,
                      static_cast<std::size_t>(options.threads));
    }
    RenderStats stats;
    const PreparedFrame pf = prepareFrame(scene, stats);
    Frame frame = renderPrepared(scene, pf, options, stats);
    frame.stats.ms.total = msSince(tStart);
    return frame;
}

Frame renderPrepared(const Scene& scene, const PreparedFrame& pf, const RenderOptions& options,
                     RenderStats stats, Frame&& recycle) {
    const auto tStart = Clock::now();
    const double before = stats.ms.load + stats.ms.textures + stats.ms.setup + stats.ms.binning +
                          stats.ms.raster;
    Frame frame = std::move(recycle);
    frame.stats = stats;
    RenderStats& st = frame.stats;
    st.threads = static_cast<int>(
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
    const int W = scene.render.width, H = scene.render.height, tile = scene.render.tileSize;
    frame.camera = pf.camera;

    // G-buffer resolve over the tiles that have coverage.
    auto t0 = Clock::now();
    GBuffer& gb = frame.gbuffer;
    gb.allocate(W, H, pf.needs.gbuffer);
    const int tilesX = (W + tile - 1) / tile, tilesY = (H + tile - 1) / tile;
    const int nTiles = tilesX * tilesY;
    std::atomic<int> done{0};
    const ResolveContext ctx = pf.resolveContext(scene);
    parallelFor(0, nTiles, [&](int t) {
        if (pf.tileHasCoverage[static_cast<std::size_t>(t)]) {
            const Rect r{(t % tilesX) * tile, (t / tilesX) * tile,
                         std::min(W, (t % tilesX + 1) * tile), std::min(H, (t / tilesX + 1) * tile)};
            resolveTile(ctx, r, gb);
        }
        if (options.progress) {
            options.progress(0.5 * (done.fetch_add(1) + 1) / nTiles);
        }
    });
    st.ms.gbuffer = msSince(t0);
    st.gbufferBytes = gb.bytes();

    t0 = Clock::now();
    allocateLayerBuffers(frame.layers, W, H, pf.needs, scene.outputWanted(EOutput::Layers),
                         scene.render.background);
    lightingPass(scene, pf.needs, frame.camera, gb, tile, pf.tileHasCoverage, frame.layers, st);
    st.ms.lighting = msSince(t0);
    if (options.progress) {
        options.progress(1.0);
    }
    for (const auto& p : frame.layers.layer) {
        st.layerBufferBytes += p.size() * sizeof(float);
    }
    st.layerBufferBytes += frame.layers.beauty.size() * sizeof(float);

    t0 = Clock::now();
    const std::size_t n = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
    Buffer<float> rgb(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
        rgb[3 * i] = frame.layers.beauty[4 * i];
        rgb[3 * i + 1] = frame.layers.beauty[4 * i + 1];
        rgb[3 * i + 2] = frame.layers.beauty[4 * i + 2];
    }
    frame.display.assign(3 * n, 0.0f);
    postProcess(scene.render.compose, W, H, rgb.data(), frame.display.data(), options.composeProbe);
    frame.srgb8.assign(3 * n, 0);
    encodeSrgb8(frame.display.data(), n, frame.srgb8.data());
    st.ms.post = msSince(t0);
    st.ms.total = before + msSince(tStart);
    return frame;
}

} // namespace sandref
