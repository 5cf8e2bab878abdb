// The frame pipeline. Every stage takes plain values and returns plain values
// (docs/architecture.md):
//
//   Scene --buildGeometry (mesh)--> Geometry        --analyseNeeds (scene)--> FrameNeeds
//         --prepareTextures--> TextureSet           --makeCameraSetup--> CameraSetup
//   (Geometry, CameraSetup) --raster::rasterize--> visibility, per tile --resolveTile--> GBuffer
//   (GBufferView, LightingFrame) --shadeTile--> LayerBuffers (beauty + one plane per layer)
//   (passes/lighting.h; a frame resolves and shades each tile in one loop over the tiles;
//   lightingPass shades a whole view: the frame's G-buffer, or a stored one for `sandref relight`)
//   LayerBuffers.beauty --postProcess--> display RGB --encodeSrgb8--> PNG bytes
//
// render() runs all of them; the stages are public so tests and `sandref probe` can run any of
// them alone.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "sandref/core/buffer.h"
#include "sandref/core/types.h"
#include "sandref/gbuffer/gbuffer.h"
#include "sandref/mesh/geometry.h"
#include "sandref/passes/camera.h"
#include "sandref/passes/post.h"
#include "sandref/raster/raster.h"
#include "sandref/scene/needs.h"
#include "sandref/scene/scene.h"
#include "sandref/surface/surface.h"
#include "sandref/texture/texture_set.h"

namespace sandref {

struct StageTimes {
    double load = 0.0, textures = 0.0, setup = 0.0, binning = 0.0, raster = 0.0, gbuffer = 0.0,
           lighting = 0.0, post = 0.0, output = 0.0, total = 0.0; // milliseconds
};

struct RenderStats {
    raster::RasterStats raster;
    StageTimes ms;
    std::uint64_t pixelsShaded = 0;     // covered pixels through the lighting pass
    std::uint64_t tilesShaded = 0;      // tiles with coverage (others skipped)
    std::uint64_t lightEvaluations = 0; // (pixel, light) pairs shaded
    std::uint64_t lightsSkipped = 0;    // (pixel, light) pairs skipped: out of range / zero
                                        // (culled tiles' pixels included)
    std::uint64_t tileLightsCulled = 0; // (tile, light) pairs culled before shading the tile
    std::uint64_t sandPixelsShaded = 0; // pixels shaded with the sand terms (mask M = 1); the
                                        // others ran plain Lambert only (spec §2)
    std::uint64_t badNormals = 0;       // zero/NaN G-buffer normals replaced by +Y (spec §3)
    std::size_t gbufferBytes = 0;
    std::size_t layerBufferBytes = 0;
    std::size_t textureBytes = 0;
    int texturesGenerated = 0;
    int threads = 0;
    int samplesPerPixel = 1;                // render.samplesPerPixel
    Precision precision = Precision::Float; // render.precision
    // Views rasterized, resolved and shaded: the samples, and with samplesPerPixel > 1 and a
    // G-buffer output wanted, the pixel-centre view too. The counters above sum over them.
    int viewsRendered = 1;
    std::size_t sampleSumBytes = 0; // the double sums of a supersampled frame
    // (tile, view) pairs of a supersampled frame whose shading was reused: the tile's lighting
    // inputs were those of the first view, the same for every pixel, and its shading reads
    // neither P nor V (docs/sampling.md, "Tiles that do not change").
    std::uint64_t tileViewsReused = 0;
    // The OBJ statements skipped while loading the meshes (Geometry::skipped).
    std::vector<Geometry::SkippedInFile> skippedObjStatements;
};

// Accumulation buffers: beauty (RGBA, A = coverage) and one RGB plane per enabled layer.
// T: float, or double for the double pipeline's tile windows (docs/accuracy.md).
template <typename T>
struct LayerBuffersT {
    int width = 0, height = 0;
    // Image position of the stored window's top-left pixel (a frame's buffers: 0, 0; a tile
    // window of the double pipeline: the tile's). index() takes image coordinates either way.
    int originX = 0, originY = 0;
    Buffer<T> beauty;                                            // 4 per pixel
    std::array<Buffer<T>, static_cast<int>(Layer::Count)> layer; // 3 per pixel or empty
    Buffer<T> position; // 3 per pixel: the world position the lighting pass used, or empty
    [[nodiscard]] std::size_t index(int x, int y) const noexcept {
        return static_cast<std::size_t>(y - originY) * static_cast<std::size_t>(width) +
               static_cast<std::size_t>(x - originX);
    }
};
using LayerBuffers = LayerBuffersT<float>;

// The double sums of a supersampled frame (docs/sampling.md): beauty and every layer plane of
// the frame's LayerBuffers, and the view being added. Empty at one sample per pixel.
struct SampleSums {
    Buffer<double> beauty;
    std::array<Buffer<double>, static_cast<int>(Layer::Count)> layer;
    double weight = 0.0; // of the view being added
    bool first = true;   // the first view stores instead of adding (no zero fill)
};

struct Frame {
    GBuffer gbuffer;
    LayerBuffers layers;
    Buffer<float> display;      // 3 per pixel, post-processed (Compose or Copy), linear, before
                                // encode8 (the sRGB OETF and 8-bit rounding, spec §11); empty
                                // unless needed (RenderOptions::keepDisplay)
    Buffer<std::uint8_t> srgb8; // 3 per pixel, the PNG
    CameraSetup camera;
    RenderStats stats;
    SampleSums sums; // kept between frames of one size, like the other buffers
};

struct RenderOptions {
    int threads = 0; // 0 = all cores (applied by render(); renderPrepared leaves it to the caller)
    // Called from worker threads with the fraction of tiles done (resolve + lighting); must be
    // thread-safe. Null: no progress reports.
    std::function<void(double)> progress;
    ComposeProbe* composeProbe = nullptr; // records one pixel's Compose steps (sandref probe)
    // Frame::display is filled when this is set, a composeProbe is given or render.outputs has
    // "compose"; otherwise it is left empty (the PNG bytes need no full float image).
    bool keepDisplay = false;
    // LightingFrame::cullLightsPerTile: off only to compare (tests, benchmarks).
    bool cullLightsPerTile = true;
    // RenderStats::tileViewsReused: off only to compare (tests).
    bool reuseConstantTiles = true;
    // Only the pixels of this rectangle are computed (empty: the whole image): each view is
    // rasterized with it as the scissor, only the tiles it meets are resolved and shaded, and
    // only its pixels are averaged and post-processed; the other pixels of the frame's buffers
    // are left undefined. Bloom reads the pixels around each one, so with bloom on a window's
    // post needs a `region` inside it (renderPixel renders the whole frame then). For `sandref
    // probe` of a supersampled or double frame, and for region renders.
    Rect window;
    // With a window: only these pixels are post-processed (empty: the window's). A region
    // render (`sandref render --region`, docs/regions.md) sets window = regionWindow(scene,
    // region): bloom then reads the halo around the region, which the window holds.
    Rect region;
};

// The pixels a render of `region` computes (RenderOptions::window) so that the region's pixels
// equal the full frame's bit for bit: the region grown by bloom's reach (bloomHalo), clamped to
// the frame, then out to whole tiles of render.tileSize (docs/regions.md).
[[nodiscard]] Rect regionWindow(const Scene& scene, const Rect& region);

// The textures every material needs (FrameNeeds), generated or read from files.
[[nodiscard]] TextureSet prepareTextures(const Scene& scene, const FrameNeeds& needs);

// Fills the G-buffer inside `rect` from the visibility buffer (the geometry pass's fragment
// work per pixel is surface/surface.h).
void resolveTile(const ResolveContext& ctx, const Rect& rect, GBuffer& gb);

// The camera (shifted by `jitter`, passes/samples.h), vertex transform and rasterization of
// one view of `geometry`, inside `scissor` (empty: the whole image); adds its times to `st`.
// No textures and no resolve: the coverage and window depth alone are what `sandref relight`'s
// geometry check compares a stored G-buffer with.
void rasterizeView(const Scene& scene, const Geometry& geometry, DVec2 jitter, const Rect& scissor,
                   CameraSetup& camera, raster::RasterResult& result,
                   std::vector<std::uint8_t>& tileHasCoverage, RenderStats& st);

// Everything before the G-buffer resolve: geometry, textures, camera, visibility.
struct PreparedFrame {
    Geometry geometry;
    FrameNeeds needs;
    TextureSet textures;
    CameraSetup camera;
    raster::RasterResult raster;
    std::vector<std::uint8_t> tileHasCoverage; // row-major tiles of render.tileSize
    [[nodiscard]] ResolveContext resolveContext(const Scene& scene) const noexcept {
        return ResolveContext{&scene, &geometry, &textures,
                              &needs, &raster,   scene.render.derivatives};
    }
};

// Runs the stages up to and including rasterization; fills the matching fields of `stats`.
// `recycle` (optional) donates the buffers of an earlier frame of the same size, so repeated
// renders (benchmarks, interactive use) do not pay first-touch page faults again.
[[nodiscard]] PreparedFrame prepareFrame(const Scene& scene, RenderStats& stats,
                                         PreparedFrame&& recycle = {});

[[nodiscard]] Frame render(const Scene& scene, const RenderOptions& options = {});
// The same, keeping the stages before the resolve in `prepared` (the textures and visibility
// the debug views read, passes/debug_views.h).
[[nodiscard]] Frame render(const Scene& scene, const RenderOptions& options,
                           PreparedFrame& prepared);
// The stages after prepareFrame (G-buffer resolve, lighting, post); render() is
// prepareFrame + renderPrepared. `recycle` donates an earlier frame's buffers.
[[nodiscard]] Frame renderPrepared(const Scene& scene, const PreparedFrame& pf,
                                   const RenderOptions& options, RenderStats stats,
                                   Frame&& recycle = {});

template <typename T>
struct GBufferViewT; // passes/lighting.h
using GBufferView = GBufferViewT<float>;

// The lighting pass (passes/lighting.h) and post on a G-buffer view: what renderPrepared runs
// after its resolve, and what `sandref relight` runs on a stored G-buffer. Fills frame.layers (the
// layer and position planes that scene.render.outputs ask for), frame.display (Compose or Copy,
// before encode8), frame.srgb8 and the lighting and post figures of frame.stats; frame.camera must
// be set.
void shadeFrame(const Scene& scene, const FrameNeeds& needs, const GBufferView& gb,
                const RenderOptions& options, Frame& frame);

} // namespace sandref
