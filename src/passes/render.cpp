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
#include "sandref/shading/compose.h"

#include <tbb/blocked_range.h>

namespace sandref {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The output-only planes derived from the material id (gbuffer/gbuffer.h): the id as a float
// and the sand mask M of the material.
void fillMaterialPlanes(const FrameNeeds& needs, GBuffer& gb) {
    const std::size_t n = gb.material.size();
    parallelFor(tbb::blocked_range<std::size_t>(0, n, 65536),
                [&](const tbb::blocked_range<std::size_t>& r) {
                    for (std::size_t i = r.begin(); i != r.end(); ++i) {
                        const std::uint16_t m = gb.material[i];
                        if (m == GBuffer::kNoMaterial) {
                            continue; // the planes hold -1 and 0 from the allocation
                        }
                        if (!gb.materialId.empty()) {
                            gb.materialId[i] = static_cast<float>(m);
                        }
                        if (!gb.sandMask.empty()) {
                            gb.sandMask[i] = needs.shading[m].sand ? 1.0f : 0.0f;
                        }
                    }
                });
}

} // namespace

void shadeFrame(const Scene& scene, const FrameNeeds& needs, const GBufferView& gb,
                const RenderOptions& options, Frame& frame) {
    RenderStats& st = frame.stats;
    const int W = gb.width, H = gb.height;
    auto t0 = Clock::now();
    allocateLayerBuffers(frame.layers, W, H, needs, scene.outputWanted(Output::Layers),
                         scene.outputWanted(Output::Position), scene.render.background);
    lightingPass(makeLightingFrame(scene, needs, frame.camera), gb, scene.render.tileSize,
                 frame.layers, st);
    st.ms.lighting = msSince(t0);
    if (options.progress) {
        options.progress(1.0);
    }
    st.layerBufferBytes = 0;
    for (const auto& p : frame.layers.layer) {
        st.layerBufferBytes += p.size() * sizeof(float);
    }
    st.layerBufferBytes +=
        (frame.layers.beauty.size() + frame.layers.position.size()) * sizeof(float);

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
}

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
    return pf;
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

    // G-buffer resolve over the tiles that have coverage.
    auto t0 = Clock::now();
    GBuffer& gb = frame.gbuffer;
    gb.allocate(W, H, pf.needs.gbuffer);
    const TileGrid grid(W, H, tile);
    const int nTiles = grid.count();
    std::atomic<int> done{0};
    const ResolveContext ctx = pf.resolveContext(scene);
    grid.parallelForEach([&](int t, const Rect& r) {
        if (pf.tileHasCoverage[static_cast<std::size_t>(t)]) {
            resolveTile(ctx, r, gb);
        }
        if (options.progress) {
            options.progress(0.5 * (done.fetch_add(1) + 1) / nTiles);
        }
    });
    if (!gb.materialId.empty() || !gb.sandMask.empty()) {
        fillMaterialPlanes(pf.needs, gb);
    }
    st.ms.gbuffer = msSince(t0);
    st.gbufferBytes = gb.bytes();

    shadeFrame(scene, pf.needs, gbufferView(gb), options, frame);
    st.ms.total = before + msSince(tStart);
    return frame;
}

} // namespace sandref
