// render(): every stage in order, with timings and counters.
#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sandref/core/parallel.h"
#include "sandref/core/srgb.h"
#include "sandref/core/tiles.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/frame_output.h"
#include "sandref/passes/lighting.h"
#include "sandref/passes/pixel_frame.h"
#include "sandref/passes/samples.h"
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

void rasterizeFrame(const Scene& scene, PreparedFrame& pf, RenderStats& st, const Rect& scissor) {
    rasterizeView(scene, pf.geometry, DVec2{0.0}, scissor, pf.camera, pf.raster, pf.tileHasCoverage,
                  st);
}

// sums (+)= w * (beauty and layers of `layers`) inside `r`, right after the tile is shaded
// (its values are in the cache). Each value's sum is taken in sample order, whatever the
// threads and tiles. `layers` is the frame's buffers (float) or a tile window of the double
// pipeline; the sums are the whole image, `width` pixels wide.
template <typename T>
void addTile(const LayerBuffersT<T>& layers, const Rect& r, int width, SampleSums& sums) {
    const auto add = [&](const T* v, double* acc, std::size_t c) {
        const std::size_t len = static_cast<std::size_t>(r.x1 - r.x0) * c;
        for (int y = r.y0; y < r.y1; ++y) {
            const T* src = v + layers.index(r.x0, y) * c;
            double* dst = acc + (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                                 static_cast<std::size_t>(r.x0)) *
                                    c;
            if (sums.first) {
                for (std::size_t i = 0; i < len; ++i) {
                    dst[i] = sums.weight * static_cast<double>(src[i]);
                }
            } else {
                for (std::size_t i = 0; i < len; ++i) {
                    dst[i] += sums.weight * static_cast<double>(src[i]);
                }
            }
        }
    };
    add(layers.beauty.data(), sums.beauty.data(), 4);
    for (std::size_t l = 0; l < sums.layer.size(); ++l) {
        if (!sums.layer[l].empty()) {
            add(layers.layer[l].data(), sums.layer[l].data(), 3);
        }
    }
}

// A tile of a supersampled frame whose first view gave every pixel the same lighting inputs
// (material, M, N, albedo, roughness, sparkle, bit for bit) and whose shading reads neither the
// position nor the view vector there (directional lights only; no rim, ocean, glint or sparkle
// term, a diffuse model without V). Every pixel then has the same values, kept here: a later
// view whose tile has the same inputs gets them without being shaded (docs/sampling.md, "Tiles
// that do not change").
struct ConstantTile {
    static constexpr std::size_t kValues = 4 + 3 * static_cast<std::size_t>(Layer::Count);
    bool valid = false;
    std::uint16_t material = GBuffer::kNoMaterial;
    std::array<std::uint64_t, 9> inputs{}; // M, then the inputs' bits widened to double
    std::array<double, kValues> values{};  // beauty, then each layer's RGB
};

// The lighting inputs of tile r when every pixel has the same ones (else false), into `key`.
template <typename T>
bool constantInputs(const GBufferViewT<T>& v, const LightingFrame& lf, const Rect& r,
                    ConstantTile& key) {
    using View = GBufferViewT<T>;
    bool first = true;
    for (int y = r.y0; y < r.y1; ++y) {
        for (int x = r.x0; x < r.x1; ++x) {
            const std::size_t i = v.index(x, y);
            const std::uint16_t mat = v.material[i];
            if (mat == GBuffer::kNoMaterial) {
                return false;
            }
            const auto ch = [i](const GBufferChannelT<T>& c, float absent) {
                return std::bit_cast<std::uint64_t>(c.present() ? static_cast<double>(c.at(i))
                                                                : static_cast<double>(absent));
            };
            const bool sand =
                v.sandMask.present() ? v.sandMask.at(i) >= T(0.5) : lf.materials[mat].sand;
            const std::array<std::uint64_t, 9> in{sand ? 1u : 0u,
                                                  ch(v.normal[0], View::kAbsentNormal),
                                                  ch(v.normal[1], View::kAbsentNormal),
                                                  ch(v.normal[2], View::kAbsentNormal),
                                                  ch(v.albedo[0], View::kAbsentAlbedo),
                                                  ch(v.albedo[1], View::kAbsentAlbedo),
                                                  ch(v.albedo[2], View::kAbsentAlbedo),
                                                  ch(v.roughness, View::kAbsentRoughness),
                                                  ch(v.sparkle, View::kAbsentSparkle)};
            if (first) {
                key.material = mat;
                key.inputs = in;
                first = false;
            } else if (mat != key.material || in != key.inputs) {
                return false;
            }
        }
    }
    return !first;
}

// Whether the shading of `key`'s material and mask reads neither P nor V.
bool positionFree(const LightingFrame& lf, const ConstantTile& key) {
    const MaterialTerms<float>& m = lf.materials[key.material].terms[key.inputs[0] != 0 ? 1 : 0];
    const bool viewFreeDiffuse =
        !m.diffuseOn || m.model == DiffuseModel::Contrast || m.model == DiffuseModel::Lambert;
    if (m.rimOn || m.oceanOn || m.glintOn || m.sparkleOn || !viewFreeDiffuse) {
        return false;
    }
    return std::all_of(lf.lights.begin(), lf.lights.end(),
                       [](const FrameLight& l) { return l.light.type == LightType::Directional; });
}

// The values of tile r's first pixel (all pixels of a constant tile have them) into `key`
// (store), or `key`'s values into every pixel of r.
template <typename T>
void tileValues(LayerBuffersT<T>& layers, const Rect& r, ConstantTile& key, bool store) {
    const auto each = [&](auto&& f) {
        std::size_t k = 0;
        f(layers.beauty, 4, k);
        k += 4;
        for (Buffer<T>& plane : layers.layer) {
            if (!plane.empty()) {
                f(plane, 3, k);
            }
            k += 3;
        }
    };
    if (store) {
        const std::size_t i = layers.index(r.x0, r.y0);
        each([&](Buffer<T>& p, std::size_t c, std::size_t k) {
            for (std::size_t j = 0; j < c; ++j) {
                key.values[k + j] = static_cast<double>(p[c * i + j]);
            }
        });
        return;
    }
    for (int y = r.y0; y < r.y1; ++y) {
        for (int x = r.x0; x < r.x1; ++x) {
            const std::size_t i = layers.index(x, y);
            each([&](Buffer<T>& p, std::size_t c, std::size_t k) {
                for (std::size_t j = 0; j < c; ++j) {
                    p[c * i + j] = static_cast<T>(key.values[k + j]);
                }
            });
        }
    }
}

// Shades tile r of view `v` into `layers`, or reuses a constant tile's values (ConstantTile):
// `constant` (null: no reuse) is the tile's record of the first view, made when `firstView`.
// Returns whether the shading was reused.
template <typename T>
bool shadeOrReuse(const LightingFrame& lf, const GBufferViewT<T>& v, const Rect& r,
                  LayerBuffersT<T>& layers, LightingCounts& counts, const Vec3& background,
                  ConstantTile* constant, bool firstView) {
    if (constant != nullptr && !firstView && constant->valid) {
        ConstantTile now;
        if (constantInputs(v, lf, r, now) && now.material == constant->material &&
            now.inputs == constant->inputs) {
            tileValues(layers, r, *constant, false);
            return true;
        }
    }
    shadeTile(lf, v, r, layers, counts, &background);
    if (constant != nullptr && firstView) {
        constant->valid = constantInputs(v, lf, r, *constant) && positionFree(lf, *constant);
        if (constant->valid) {
            tileValues(layers, r, *constant, true);
        }
    }
    return false;
}

// The double pipeline's buffers of one thread: the G-buffer and layer buffers of one tile, as
// windows at the tile's position (docs/accuracy.md, "The double pipeline").
struct DoubleTile {
    GBufferT<double> gbuffer;
    LayerBuffersT<double> layers;
};

// Sizes l as the window r of layer buffers with the planes `like` has (keeping its memory).
void sizeLayerWindow(LayerBuffersT<double>& l, const Rect& r, const LayerBuffers& like) {
    const int w = r.width(), h = r.height();
    l.width = w;
    l.height = h;
    l.originX = r.x0;
    l.originY = r.y0;
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    resizeForOverwrite(l.beauty, 4 * n);
    for (std::size_t k = 0; k < l.layer.size(); ++k) {
        if (like.layer[k].empty()) {
            l.layer[k].clear();
        } else {
            resizeForOverwrite(l.layer[k], 3 * n);
        }
    }
    if (like.position.empty()) {
        l.position.clear();
    } else {
        resizeForOverwrite(l.position, 3 * n);
    }
}

// Sizes t for tile r with the frame's G-buffer planes and layer planes (keeping its memory).
void sizeDoubleTile(DoubleTile& t, const Rect& r, const GBufferLayout& layout,
                    const LayerBuffers& like) {
    t.gbuffer.allocate(r.width(), r.height(), layout, /*fill=*/false);
    t.gbuffer.originX = r.x0;
    t.gbuffer.originY = r.y0;
    sizeLayerWindow(t.layers, r, like);
}

// Rect r of a double plane (c values per pixel, pixel (x, y) at from.index(x, y)) rounded to
// float into the same rect of a frame plane (at to.index(x, y)).
template <class From, class To>
void roundRect(const double* src, const From& from, float* dst, const To& to, std::size_t c,
               const Rect& r) {
    const std::size_t len = c * static_cast<std::size_t>(r.width());
    for (int y = r.y0; y < r.y1; ++y) {
        const double* s = src + c * from.index(r.x0, y);
        float* d = dst + c * to.index(r.x0, y);
        for (std::size_t i = 0; i < len; ++i) {
            d[i] = static_cast<float>(s[i]);
        }
    }
}

// The shading position of a double layer window, rounded into the frame's position plane
// inside r (when the frame stores one).
void roundPosition(const LayerBuffersT<double>& from, const Rect& r, LayerBuffers& to) {
    if (!to.position.empty()) {
        roundRect(from.position.data(), from, to.position.data(), to, 3, r);
    }
}

// A stored G-buffer's tile widened to double for the double lighting pass (`sandref relight`
// of a double scene): every present channel of window r copied into `values`, the material ids
// into `material`; the view reads them with r's origin.
struct WidenedTile {
    std::vector<double> values;
    std::vector<std::uint16_t> material;
    LayerBuffersT<double> layers;
};

GBufferViewT<double> widenTile(const GBufferView& v, const Rect& r, WidenedTile& t) {
    GBufferViewT<double> d;
    d.width = r.width();
    d.height = r.height();
    d.originX = r.x0;
    d.originY = r.y0;
    const std::size_t n = static_cast<std::size_t>(d.width) * static_cast<std::size_t>(d.height);
    t.material.resize(n);
    // The present channels, at most 13: depth, P, N, albedo (3 each), roughness, sparkle, M.
    std::array<std::pair<const GBufferChannel*, GBufferChannelT<double>*>, 13> ch{};
    std::size_t nch = 0;
    const auto add = [&](const GBufferChannel& c, GBufferChannelT<double>& dc) {
        if (c.present()) {
            ch[nch++] = {&c, &dc};
        }
    };
    add(v.windowDepth, d.windowDepth);
    for (std::size_t k = 0; k < 3; ++k) {
        add(v.position[k], d.position[k]);
        add(v.normal[k], d.normal[k]);
        add(v.albedo[k], d.albedo[k]);
    }
    add(v.roughness, d.roughness);
    add(v.sparkle, d.sparkle);
    add(v.sandMask, d.sandMask);
    t.values.resize(n * nch);
    for (std::size_t k = 0; k < nch; ++k) {
        *ch[k].second = GBufferChannelT<double>{t.values.data() + k * n, 1};
    }
    for (int y = r.y0; y < r.y1; ++y) {
        for (int x = r.x0; x < r.x1; ++x) {
            const std::size_t i = v.index(x, y), j = d.index(x, y);
            t.material[j] = v.material[i];
            for (std::size_t k = 0; k < nch; ++k) {
                t.values[k * n + j] = static_cast<double>(ch[k].first->at(i));
            }
        }
    }
    d.material = t.material.data();
    return d;
}

// The double tile's G-buffer planes and shading position, rounded to float once, into the
// frame's buffers inside r (the G-buffer outputs of the double pipeline).
void roundDoubleTile(const DoubleTile& t, const Rect& r, Frame& frame) {
    GBuffer& gb = frame.gbuffer;
    // The planes in forEachFloatPlane's order, the same for both (one layout).
    std::array<const double*, 16> from{};
    std::size_t k = 0;
    GBufferT<double>::forEachFloatPlane(t.gbuffer, gb.layout,
                                        [&](const Buffer<double>& v, bool on, std::size_t, double) {
                                            from[k++] = on ? v.data() : nullptr;
                                        });
    k = 0;
    GBuffer::forEachFloatPlane(gb, gb.layout, [&](Buffer<float>& v, bool on, std::size_t c, float) {
        if (on) {
            roundRect(from[k], t.gbuffer, v.data(), gb, c, r);
        }
        ++k;
    });
    const std::size_t w = static_cast<std::size_t>(r.width());
    for (int y = r.y0; y < r.y1; ++y) {
        std::copy_n(t.gbuffer.material.data() + t.gbuffer.index(r.x0, y), w,
                    gb.material.data() + gb.index(r.x0, y));
    }
    roundPosition(t.layers, r, frame.layers);
}

// Sizes the sums for the beauty and the layer planes `layers` has (keeping an earlier frame's
// memory, not filled: the first view stores into them).
void sizeSums(SampleSums& sums, const LayerBuffers& layers) {
    resizeForOverwrite(sums.beauty, layers.beauty.size());
    for (std::size_t l = 0; l < sums.layer.size(); ++l) {
        resizeForOverwrite(sums.layer[l], layers.layer[l].size());
    }
}

// The G-buffer resolve and the lighting pass of one view, tile by tile: each tile is shaded
// right after it is resolved, while its G-buffer is in the cache (docs/performance.md, "Resolve
// and lighting in one pass"). Each tile's two parts are timed; the loop's wall time is split
// between the two stages in proportion and added to st.ms.gbuffer and st.ms.lighting. Progress
// reports go from `progressBase` to progressBase + progressSpan. With `sums`, each shaded tile
// is added to them (addTile).
//
// With `doublePrecision`, each tile is resolved and shaded in double into the thread's
// DoubleTile (the frame's float buffers are not used) and added to `sums`; with `storeGBuffer`
// its G-buffer planes are also rounded into the frame's (roundDoubleTile).
void resolveAndShade(const ResolveContext& ctx, const std::vector<std::uint8_t>& tileHasCoverage,
                     const LightingFrame& lf, const Vec3& background, const RenderOptions& options,
                     double progressBase, double progressSpan, Frame& frame, LightingCounts& counts,
                     SampleSums* sums = nullptr, bool doublePrecision = false,
                     bool storeGBuffer = false,
                     std::vector<ConstantTile>* constantTiles = nullptr) {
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
        const auto tileWork = [&](auto& gbuf, auto& layers) {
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
        if (doublePrecision) {
            DoubleTile& dt = doubleTiles.local();
            sizeDoubleTile(dt, r, gb.layout, frame.layers);
            tileWork(dt.gbuffer, dt.layers);
            if (storeGBuffer) {
                roundDoubleTile(dt, r, frame);
            }
        } else {
            tileWork(gb, frame.layers);
        }
        if (options.progress) {
            options.progress(progressBase +
                             progressSpan * static_cast<double>(done.fetch_add(1) + 1) / nTiles);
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

// The frame's lighting constants for `camera`, with the per-tile light culling as `options`
// ask (on unless a comparison switches it off).
LightingFrame lightingFrame(const Scene& scene, const FrameNeeds& needs, const CameraSetup& camera,
                            const RenderOptions& options) {
    LightingFrame lf = makeLightingFrame(scene, needs, camera);
    lf.cullLightsPerTile = options.cullLightsPerTile;
    return lf;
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

// layers = sums / wsum, each value rounded to float once. With `keepMeans` (the double
// pipeline, whose post reads them) the sums are replaced by the means as well.
void storeSums(SampleSums& sums, double wsum, LayerBuffers& layers, bool keepMeans = false,
               const Rect& window = Rect{}) {
    const auto store = [&](Buffer<double>& acc, float* v) {
        if (!window.empty()) { // only the window's values (RenderOptions::window)
            const std::size_t c = acc.size() / (static_cast<std::size_t>(layers.width) *
                                                static_cast<std::size_t>(layers.height));
            for (int y = window.y0; y < window.y1; ++y) {
                for (int x = window.x0; x < window.x1; ++x) {
                    const std::size_t p =
                        static_cast<std::size_t>(y) * static_cast<std::size_t>(layers.width) +
                        static_cast<std::size_t>(x);
                    for (std::size_t i = c * p; i < c * (p + 1); ++i) {
                        const double mean = acc[i] / wsum;
                        v[i] = static_cast<float>(mean);
                        if (keepMeans) {
                            acc[i] = mean;
                        }
                    }
                }
            }
            return;
        }
        parallelFor(tbb::blocked_range<std::size_t>(0, acc.size(), 1u << 16),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i != r.end(); ++i) {
                            const double mean = acc[i] / wsum;
                            v[i] = static_cast<float>(mean);
                            if (keepMeans) {
                                acc[i] = mean;
                            }
                        }
                    });
    };
    store(sums.beauty, layers.beauty.data());
    for (std::size_t l = 0; l < sums.layer.size(); ++l) {
        if (!sums.layer[l].empty()) {
            store(sums.layer[l], layers.layer[l].data());
        }
    }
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
    const LightingFrame lf = lightingFrame(scene, needs, frame.camera, options);
    if (!dbl) {
        lightingPass(lf, gb, scene.render.tileSize, frame.layers, st);
    } else {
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

    rasterizeFrame(scene, pf, st, Rect{});
    return pf;
}

PreparedFrame prepareFrameFor(const Scene& scene, const Rect& scissor, RenderStats& st,
                              bool everyMaterial) {
    PreparedFrame pf;
    auto t0 = Clock::now();
    pf.geometry = buildGeometry(scene);
    st.ms.load = msSince(t0);
    st.skippedObjStatements = pf.geometry.skipped;
    pf.needs = analyseNeeds(scene);
    rasterizeFrame(scene, pf, st, scissor);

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
    const LightingFrame lf = lightingFrame(scene, pf.needs, pf.camera, options);
    st.ms.lighting += msSince(t0);

    LightingCounts counts;
    st.samplesPerPixel = n;
    st.viewsRendered = 1;
    const bool dbl = scene.render.precision == Precision::Double;
    st.precision = scene.render.precision;
    if (n == 1 && !dbl) {
        frame.sums = SampleSums{}; // a recycled frame's sums are not needed
        resolveAndShade(pf.resolveContext(scene), pf.tileHasCoverage, lf, background, options, 0.0,
                        1.0, frame, counts);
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
                resolveAndShade(pf.resolveContext(scene), pf.tileHasCoverage, lf, background,
                                options, 0.0, 1.0, frame, counts, &sums, dbl, wantGBuffer);
                continue;
            }
            rasterizeView(scene, pf.geometry, DVec2{smp.dx, smp.dy}, options.window, camera, raster,
                          coverage, st);
            resolveAndShade(ctx, coverage, lightingFrame(scene, pf.needs, camera, options),
                            background, options, i / views, 1.0 / views, frame, counts, &sums, dbl,
                            false, options.reuseConstantTiles ? &constantTiles : nullptr);
        }
        if (centre) {
            resolveAndShade(pf.resolveContext(scene), pf.tileHasCoverage, lf, background, options,
                            n / views, 1.0 / views, frame, counts, nullptr, dbl, dbl);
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
