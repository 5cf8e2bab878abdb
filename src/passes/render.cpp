// render(): every stage in order, with timings and counters. The film (film.h), tile reuse
// (tile_reuse.h), the double tile adapters (double_tiles.h) and the pixel frame
// (pixel_frame.cpp) are files of their own.
#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "clock.h"
#include "double_tiles.h"
#include "film.h"
#include "sandref/core/parallel.h"
#include "sandref/core/tiles.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/lighting.h"
#include "sandref/passes/samples.h"
#include "sandref/shading/compose.h"
#include "tile_reuse.h"

#include <tbb/enumerable_thread_specific.h>

namespace sandref {

using namespace detail; // the files of render() named above

namespace {

std::size_t layerBufferBytes(const LayerBuffers& layers) noexcept {
    std::size_t b = (layers.beauty.size() + layers.position.size()) * sizeof(float);
    for (const auto& p : layers.layer) {
        b += p.size() * sizeof(float);
    }
    return b;
}

// Post (Compose or Copy) and the 8-bit encode of frame.layers.beauty into frame.display and
// frame.srgb8; the post figure of frame.stats.
void postFrame(const Scene& scene, const RenderOptions& options, Frame& frame,
               const Buffer<double>* beautyDouble = nullptr) {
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
    if (!options.window.empty()) {
        // Only the pixels wanted (the region, else the window): Compose and Copy are per pixel
        // and a region's bloom reads its halo, which the window holds (regionWindow), so
        // postProcessRect gives the frame's values there (docs/regions.md).
        const Rect& wr = options.region.empty() ? options.window : options.region;
        float* display = keepDisplay ? frame.display.data() : nullptr;
        if (beautyDouble != nullptr) {
            postProcessRect(scene.render.compose, frame.layers.width, frame.layers.height, wr,
                            PostInputT<double>{beautyDouble->data(), 4}, display,
                            frame.srgb8.data());
        } else {
            postProcessRect(scene.render.compose, frame.layers.width, frame.layers.height, wr,
                            PostInput{frame.layers.beauty.data(), 4}, display, frame.srgb8.data());
            // The probe's Compose steps, traced on the pixel alone (renderPixel windows a frame
            // only without bloom, so the 1x1 image is the pixel's own post).
            ComposeProbe* probe = options.composeProbe;
            if (probe != nullptr && probe->x >= wr.x0 && probe->x < wr.x1 && probe->y >= wr.y0 &&
                probe->y < wr.y1) {
                const std::size_t p = static_cast<std::size_t>(probe->y) *
                                          static_cast<std::size_t>(frame.layers.width) +
                                      static_cast<std::size_t>(probe->x);
                ComposeProbe one;
                float rgb[3];
                postProcess(scene.render.compose, 1, 1,
                            PostInput{frame.layers.beauty.data() + 4 * p, 4}, rgb, nullptr, &one);
                probe->filled = one.filled;
                probe->trace = one.trace;
            }
        }
    } else if (beautyDouble !=
               nullptr) { // the double pipeline: post in double from the double beauty
        postProcess(scene.render.compose, frame.layers.width, frame.layers.height,
                    PostInputT<double>{beautyDouble->data(), 4},
                    keepDisplay ? frame.display.data() : nullptr, frame.srgb8.data());
    } else {
        postProcess(scene.render.compose, frame.layers.width, frame.layers.height,
                    PostInput{frame.layers.beauty.data(), 4},
                    keepDisplay ? frame.display.data() : nullptr, frame.srgb8.data(),
                    options.composeProbe);
    }
    frame.stats.ms.post = msSince(t0);
}

// A view's lighting frame at the frame's precision: the float pipeline's, or the double
// pipeline's (docs/accuracy.md), whose tiles are resolved and shaded in double (DoubleTile).
using AnyLightingFrame = std::variant<LightingFrame, LightingFrameD>;

// One view's resolve and lighting, as resolveAndShade takes it.
struct ViewPass {
    const ResolveContext* ctx = nullptr; // the view's visibility, textures and needs
    const std::vector<std::uint8_t>* tileHasCoverage = nullptr; // the view's, row-major tiles
    const AnyLightingFrame* lighting = nullptr; // the view's camera, and its precision
    Vec3 background{0.0f};
    const RenderOptions* options = nullptr;
    // The progress reports of the view go from progressBase to progressBase + progressSpan.
    double progressBase = 0.0, progressSpan = 1.0;
    SampleSums* sums = nullptr; // each shaded tile is added to them (addTile); null: none
    bool storeGBuffer = false;  // double: each tile's G-buffer rounded into the frame's
    // The first view's constant tiles (ConstantTile), one per tile; null: no reuse.
    std::vector<ConstantTile>* constantTiles = nullptr;
};

// The G-buffer resolve and the lighting pass of one view, tile by tile: each tile is shaded
// right after it is resolved, while its G-buffer is in the cache (docs/performance.md, "Resolve
// and lighting in one pass"). Each tile's two parts are timed; the loop's wall time is split
// between the two stages in proportion and added to st.ms.gbuffer and st.ms.lighting. With
// `sums`, each shaded tile is added to them (addTile).
//
// With a double lighting frame, each tile is resolved and shaded in double into the thread's
// DoubleTile (the frame's float buffers are not used) and added to `sums`; with `storeGBuffer`
// its G-buffer planes are also rounded into the frame's (roundDoubleTile).
void resolveAndShade(const ViewPass& v, Frame& frame, LightingCounts& counts) {
    const ResolveContext& ctx = *v.ctx;
    const std::vector<std::uint8_t>& tileHasCoverage = *v.tileHasCoverage;
    const Vec3& background = v.background;
    const RenderOptions& options = *v.options;
    SampleSums* sums = v.sums;
    std::vector<ConstantTile>* constantTiles = v.constantTiles;
    struct TileWork {
        Clock::duration resolve{}, shade{};
        LightingCounts counts;
        std::uint64_t reused = 0;
    };
    const Scene& scene = *ctx.scene;
    GBuffer& gb = frame.gbuffer;
    tbb::enumerable_thread_specific<TileWork> work;
    tbb::enumerable_thread_specific<DoubleTile> doubleTiles;
    const TileGrid grid(scene.render.width, scene.render.height, scene.render.tileSize);
    const int nTiles = grid.count();
    std::atomic<int> done{0};
    const auto t0 = Clock::now();
    const Rect& window = options.window;
    grid.parallelForEach([&](int t, const Rect& r) {
        if (!window.empty() &&
            (r.x1 <= window.x0 || window.x1 <= r.x0 || r.y1 <= window.y0 || window.y1 <= r.y0)) {
            return; // outside the window: not computed (RenderOptions::window)
        }
        TileWork& w = work.local();
        const bool covered = tileHasCoverage[static_cast<std::size_t>(t)] != 0;
        ConstantTile* constant = constantTiles != nullptr && sums != nullptr
                                     ? &(*constantTiles)[static_cast<std::size_t>(t)]
                                     : nullptr;
        const bool firstView = sums != nullptr && sums->first;
        if (!covered && constant != nullptr && firstView) {
            constant->valid = false;
        }
        // The tile's resolve into `gbuf` and its shading into `layers`: the frame's own buffers,
        // or the thread's double windows.
        const auto tileWork = [&](const auto& lf, auto& gbuf, auto& layers) {
            const auto a = Clock::now();
            // The nothing-drawn values, while the tile is about to be in cache; the resolve of a
            // covered tile writes the constant planes of all its pixels itself.
            gbuf.fillRect(r, /*constantPlanes=*/!covered);
            if (covered) {
                resolveRect(ctx, r, gbuf);
            }
            const auto b = Clock::now();
            if (covered) { // shadeTile writes the nothing-drawn values of its uncovered pixels
                w.reused += shadeOrReuse(lf, gbufferView(gbuf), r, layers, w.counts, background,
                                         constant, firstView)
                                ? 1
                                : 0;
            } else {
                fillLayerRect(layers, r, background);
            }
            if (sums != nullptr) {
                addTile(layers, r, scene.render.width, *sums);
            }
            w.resolve += b - a;
            w.shade += Clock::now() - b;
        };
        if (const auto* lfd = std::get_if<LightingFrameD>(v.lighting)) {
            DoubleTile& dt = doubleTiles.local();
            sizeDoubleTile(dt, r, gb.layout, frame.layers);
            tileWork(*lfd, dt.gbuffer, dt.layers);
            if (v.storeGBuffer) {
                roundDoubleTile(dt, r, frame);
            }
        } else {
            tileWork(std::get<LightingFrame>(*v.lighting), gb, frame.layers);
        }
        if (options.progress) {
            options.progress(v.progressBase +
                             v.progressSpan * static_cast<double>(done.fetch_add(1) + 1) / nTiles);
        }
    });
    const double loopMs = msSince(t0);
    Clock::duration resolveTime{}, shadeTime{};
    for (const TileWork& w : work) {
        resolveTime += w.resolve;
        shadeTime += w.shade;
        counts += w.counts;
        frame.stats.tileViewsReused += w.reused;
    }
    const auto seconds = [](Clock::duration d) { return std::chrono::duration<double>(d).count(); };
    const double busy = seconds(resolveTime + shadeTime);
    const double resolveShare = busy > 0.0 ? seconds(resolveTime) / busy : 1.0;
    frame.stats.ms.gbuffer += loopMs * resolveShare;
    frame.stats.ms.lighting += loopMs * (1.0 - resolveShare);
}

// The frame's lighting constants for `camera` in T, with the per-tile light culling as
// `options` ask (on unless a comparison switches it off).
template <typename T>
LightingFrameT<T> lightingFrame(const Scene& scene, const FrameNeeds& needs,
                                const CameraSetup& camera, const RenderOptions& options) {
    LightingFrameT<T> lf = makeLightingFrame<T>(scene, needs, camera);
    lf.cullLightsPerTile = options.cullLightsPerTile;
    return lf;
}

// The same at the scene's precision.
AnyLightingFrame viewLighting(const Scene& scene, const FrameNeeds& needs,
                              const CameraSetup& camera, const RenderOptions& options) {
    if (scene.render.precision == Precision::Double) {
        return lightingFrame<double>(scene, needs, camera, options);
    }
    return lightingFrame<float>(scene, needs, camera, options);
}

// Whether an output is one pixel's G-buffer value (depth, normals, ids, ...) rather than
// shaded light: a supersampled frame takes those from its pixel-centre view. The debug views
// read the G-buffer too (docs/debug-views.md).
bool wantsGBufferOutput(const Scene& scene) noexcept {
    if (!scene.render.debugViews.empty()) {
        return true;
    }
    for (int o = 0; o < static_cast<int>(Output::Count); ++o) {
        const auto out = static_cast<Output>(o);
        if (out != Output::Beauty && out != Output::Layers && out != Output::Compose &&
            scene.outputWanted(out)) {
            return true;
        }
    }
    return false;
}

} // namespace

void rasterizeView(const Scene& scene, const Geometry& geometry, DVec2 jitter, const Rect& scissor,
                   CameraSetup& camera, raster::RasterResult& result,
                   std::vector<std::uint8_t>& tileHasCoverage, RenderStats& st) {
    const int W = scene.render.width, H = scene.render.height, tile = scene.render.tileSize;
    auto t0 = Clock::now();
    camera = makeCameraSetup(scene.camera, W, H, jitter);
    const std::vector<Vec4> clip = transformVertices(geometry, camera);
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
    input.indices = geometry.indices;
    input.draws = geometry.draws;
    const TileGrid grid(W, H, tile);
    tileHasCoverage.assign(static_cast<std::size_t>(grid.count()), 0);
    // The rasterizer calls back only for tiles that received triangles.
    raster::rasterizeInto(input, result, [&](const Rect& r) {
        tileHasCoverage[static_cast<std::size_t>(grid.indexAt(r.x0, r.y0))] = 1;
    });
    st.raster = result.stats;
    st.ms.setup += transformMs + result.stats.setupMs;
    st.ms.binning += result.stats.binningMs;
    st.ms.raster += result.stats.rasterMs;
}

void shadeFrame(const Scene& scene, const FrameNeeds& needs, const GBufferView& gb,
                const RenderOptions& options, Frame& frame) {
    RenderStats& st = frame.stats;
    auto t0 = Clock::now();
    const bool dbl = scene.render.precision == Precision::Double;
    st.precision = scene.render.precision;
    allocateLayerBuffers(frame.layers, gb.width, gb.height, needs,
                         scene.outputWanted(Output::Layers), scene.outputWanted(Output::Position),
                         scene.render.background, /*fill=*/!dbl);
    if (!dbl) {
        lightingPass(lightingFrame<float>(scene, needs, frame.camera, options), gb,
                     scene.render.tileSize, frame.layers, st);
    } else {
        const LightingFrameD lf = lightingFrame<double>(scene, needs, frame.camera, options);
        // The double pipeline on a stored (float) G-buffer: each tile widened, shaded in double
        // lanes into the double sums, the post in double from them (docs/accuracy.md).
        SampleSums& sums = frame.sums;
        sizeSums(sums, frame.layers);
        sums.weight = 1.0;
        sums.first = true;
        const Vec3 background = scene.render.background;
        tbb::enumerable_thread_specific<WidenedTile> tiles;
        tbb::enumerable_thread_specific<LightingCounts> counts;
        const TileGrid grid(gb.width, gb.height, scene.render.tileSize);
        grid.parallelForEach([&](int, const Rect& r) {
            WidenedTile& t = tiles.local();
            const GBufferViewT<double> dv = widenTile(gb, r, t);
            sizeLayerWindow(t.layers, r, frame.layers);
            shadeTile(lf, dv, r, t.layers, counts.local(), &background);
            addTile(t.layers, r, gb.width, sums);
            roundPosition(t.layers, r, frame.layers);
        });
        LightingCounts sum;
        for (const LightingCounts& c : counts) {
            sum += c;
        }
        storeLightingCounts(sum, st);
        storeSums(sums, 1.0, frame.layers, true);
    }
    st.ms.lighting = msSince(t0);
    if (options.progress) {
        options.progress(1.0);
    }
    st.layerBufferBytes = layerBufferBytes(frame.layers);
    postFrame(scene, options, frame, dbl ? &frame.sums.beauty : nullptr);
}

PreparedFrame prepareFrame(const Scene& scene, RenderStats& st, PreparedFrame&& recycle) {
    PreparedFrame pf;
    pf.raster = std::move(recycle.raster);
    auto t0 = Clock::now();
    pf.geometry = buildGeometry(scene);
    st.ms.load = msSince(t0);
    st.skippedObjStatements = pf.geometry.skipped;

    t0 = Clock::now();
    pf.needs = analyseNeeds(scene);
    pf.textures = prepareTextures(scene, pf.needs);
    st.ms.textures = msSince(t0);
    st.texturesGenerated = static_cast<int>(pf.textures.owned.size());
    for (const auto& t : pf.textures.owned) {
        st.textureBytes += t->bytes();
    }

    rasterizeView(scene, pf.geometry, DVec2{0.0}, Rect{}, pf.camera, pf.raster, pf.tileHasCoverage,
                  st);
    return pf;
}

Rect regionWindow(const Scene& scene, const Rect& region) {
    const int W = scene.render.width, H = scene.render.height, t = scene.render.tileSize;
    const int halo = bloomHalo(scene.render.compose.bloom);
    // Out to whole tiles: every tile computed is computed whole, as in the full frame.
    const auto down = [t](int v) { return v / t * t; };
    const auto up = [t](int v) { return (v + t - 1) / t * t; };
    return Rect{down(std::max(0, region.x0 - halo)), down(std::max(0, region.y0 - halo)),
                std::min(W, up(std::min(W, region.x1 + halo))),
                std::min(H, up(std::min(H, region.y1 + halo)))};
}

Frame render(const Scene& scene, const RenderOptions& options) {
    PreparedFrame pf;
    return render(scene, options, pf);
}

Frame render(const Scene& scene, const RenderOptions& options, PreparedFrame& prepared) {
    const auto tStart = Clock::now();
    const ThreadLimit limit(options.threads);
    RenderStats stats;
    prepared = prepareFrame(scene, stats);
    Frame frame = renderPrepared(scene, prepared, options, stats);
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
    st.ms.gbuffer = 0.0;
    st.ms.lighting = 0.0;
    const int W = scene.render.width, H = scene.render.height;
    frame.camera = pf.camera;

    const int n = scene.render.samplesPerPixel;
    auto t0 = Clock::now();
    const GBuffer& gb = frame.gbuffer;
    frame.gbuffer.allocate(W, H, pf.needs.gbuffer, /*fill=*/false);
    st.ms.gbuffer += msSince(t0);
    t0 = Clock::now();
    const Vec3 background = scene.render.background;
    allocateLayerBuffers(frame.layers, W, H, pf.needs, scene.outputWanted(Output::Layers),
                         scene.outputWanted(Output::Position), background, /*fill=*/false);
    const AnyLightingFrame lf = viewLighting(scene, pf.needs, pf.camera, options);
    st.ms.lighting += msSince(t0);

    LightingCounts counts;
    st.samplesPerPixel = n;
    st.viewsRendered = 1;
    const bool dbl = scene.render.precision == Precision::Double;
    st.precision = scene.render.precision;
    if (n == 1 && !dbl) {
        frame.sums = SampleSums{}; // a recycled frame's sums are not needed
        const ResolveContext ctx = pf.resolveContext(scene);
        resolveAndShade(ViewPass{&ctx, &pf.tileHasCoverage, &lf, background, &options}, frame,
                        counts);
    } else {
        // Supersampling (docs/sampling.md): each sample is a whole view with the camera
        // shifted by its offset, resolved and shaded into the frame's buffers and added to
        // double sums with its filter weight. The G-buffer outputs are one pixel's values, not
        // light: they come from the pixel-centre view (prepareFrame's), shaded last.
        // Sized, not filled: the first view stores into them. An earlier frame's sums are
        // reused (bench runs, recycle).
        //
        // The double pipeline (docs/accuracy.md) takes the same path at any N, each tile in
        // double into the sums; at one sample the pixel-centre view is the only one.
        SampleSums& sums = frame.sums;
        sizeSums(sums, frame.layers);
        const std::vector<PixelSample> samples = pixelSamples(n, scene.render.pixelFilter);
        const bool wantGBuffer = wantsGBufferOutput(scene);
        const bool centre = wantGBuffer && n > 1;
        const double views = static_cast<double>(n + (centre ? 1 : 0));
        raster::RasterResult raster;
        std::vector<std::uint8_t> coverage;
        CameraSetup camera;
        const ResolveContext centreCtx = pf.resolveContext(scene);
        // The pixel-centre view (prepareFrame's): its visibility, camera and lighting frame.
        ViewPass centreView{&centreCtx, &pf.tileHasCoverage, &lf, background, &options};
        ResolveContext ctx = pf.resolveContext(scene);
        ctx.raster = &raster; // each sample's own visibility
        std::vector<ConstantTile> constantTiles;
        if (options.reuseConstantTiles) {
            constantTiles.resize(
                static_cast<std::size_t>(TileGrid(W, H, scene.render.tileSize).count()));
        }
        ctx.derivativeScale = sampleDerivativeScale(n, scene.render.pixelFilter);
        double wsum = 0.0;
        for (int i = 0; i < n; ++i) {
            const PixelSample& smp = samples[static_cast<std::size_t>(i)];
            sums.weight = smp.weight;
            sums.first = i == 0;
            wsum += smp.weight;
            if (n == 1) {
                // Double at one sample: the pixel centre, prepareFrame's view, which gives the
                // G-buffer outputs too.
                ViewPass view = centreView;
                view.sums = &sums;
                view.storeGBuffer = wantGBuffer;
                resolveAndShade(view, frame, counts);
                continue;
            }
            rasterizeView(scene, pf.geometry, DVec2{smp.dx, smp.dy}, options.window, camera, raster,
                          coverage, st);
            const AnyLightingFrame sampleLf = viewLighting(scene, pf.needs, camera, options);
            ViewPass view{&ctx, &coverage, &sampleLf, background, &options, i / views, 1.0 / views};
            view.sums = &sums;
            view.constantTiles = options.reuseConstantTiles ? &constantTiles : nullptr;
            resolveAndShade(view, frame, counts);
        }
        if (centre) {
            ViewPass view = centreView;
            view.progressBase = n / views;
            view.progressSpan = 1.0 / views;
            view.storeGBuffer = dbl;
            resolveAndShade(view, frame, counts);
        }
        t0 = Clock::now();
        storeSums(sums, wsum, frame.layers, dbl, options.window);
        st.ms.lighting += msSince(t0);
        st.viewsRendered = static_cast<int>(views);
        st.sampleSumBytes = sums.beauty.size() * sizeof(double);
        for (const auto& l : sums.layer) {
            st.sampleSumBytes += l.size() * sizeof(double);
        }
        st.raster = pf.raster.stats; // the counts of the pixel-centre view
    }
    st.gbufferBytes = gb.bytes();
    storeLightingCounts(counts, st);
    st.layerBufferBytes = layerBufferBytes(frame.layers);

    postFrame(scene, options, frame, dbl ? &frame.sums.beauty : nullptr);
    st.ms.total = before + msSince(tStart);
    return frame;
}

} // namespace sandref