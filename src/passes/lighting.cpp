// Deferred lighting pass: G-buffer view -> accumulation buffers (beauty + one plane per layer).
// The per-pixel work is written once on Highway lanes (shading/shade-inl.h and the lane
// functions below) and compiled for every SIMD target; the pass runs it on full vectors of
// covered pixels of one material, `sandref probe` and shadeGBufferPixel at one lane
// (docs/shading.md, "Lanes").
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <type_traits>
#include <vector>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "light_culling.h"
#include "sandref/core/dispatch.h"
#include "sandref/core/parallel.h"
#include "sandref/core/tiles.h"
#include "sandref/passes/detail/lighting_internal.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/lighting.h"
#include "sandref/shading/common.h"
#include "sandref/shading/shader.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/passes/lighting.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep

#include <hwy/highway.h>

#include "sandref/shading/lights-inl.h"
#include "sandref/shading/shade-inl.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace lanes {

// Spec §2: the world position from the window depth per lane, each operation in the written
// order (the scalar form reconstructPosition is this at one lane). px, py: the pixel's column
// and its row counted bottom-up (GL window rows), as floats.
template <class D>
HWY_INLINE V3T<D> ReconstructPosition(D d, const CameraSetup& cam, const Mat4T<hn::TFromD<D>>& M,
                                      VT<D> px, VT<D> py, VT<D> depth) {
    using T = hn::TFromD<D>;
    const VT<D> W = hn::Set(d, static_cast<T>(cam.width));
    const VT<D> H = hn::Set(d, static_cast<T>(cam.height));
    const VT<D> half = hn::Set(d, T(0.5)), one = hn::Set(d, T(1)), two = hn::Set(d, T(2));
    const VT<D> nx = hn::Sub(hn::Div(hn::Mul(two, hn::Add(px, half)), W), one);
    const VT<D> ny = hn::Sub(hn::Div(hn::Mul(two, hn::Add(py, half)), H), one);
    const VT<D> nz = hn::Sub(hn::Mul(two, depth), one);
    // h = ((M[0] ndc.x + M[1] ndc.y) + M[2] ndc.z) + M[3], column by column, per component;
    // M is inverseViewProj<T>(cam).
    VT<D> h[4];
    for (int c = 0; c < 4; ++c) {
        h[c] = hn::Add(
            hn::Add(hn::Add(hn::Mul(hn::Set(d, M[0][c]), nx), hn::Mul(hn::Set(d, M[1][c]), ny)),
                    hn::Mul(hn::Set(d, M[2][c]), nz)),
            hn::Set(d, M[3][c]));
    }
    return V3T<D>{hn::Div(h[0], h[3]), hn::Div(h[1], h[3]), hn::Div(h[2], h[3])};
}

// The pixels of one vector, gathered from the G-buffer view (absent planes take their
// defaults). A lane past `count` repeats the last pixel and is not counted.
template <typename T>
struct StagedPixels {
    static constexpr std::size_t kMax = 64; // at least the lanes of every target
    std::size_t index[kMax];
    T px[kMax], pyUp[kMax]; // column, row counted bottom-up
    T depth[kMax];
    T P[3][kMax];
    T N[3][kMax];
    T A[3][kMax];
    T roughness[kMax], sparkle[kMax];
};
constexpr std::size_t kStagedMax = 64;

// Results of one vector, per lane.
template <typename T>
struct StagedResults {
    T total[3][kStagedMax];
    T layer[static_cast<int>(Layer::Count)][3][kStagedMax];
    T P[3][kStagedMax];
};

struct LaneCounts {
    std::uint64_t reaching = 0, skipped = 0, bad = 0;
};

// Copies `count` covered pixels (view indices `idx`, image coordinates xs/ys) into `s`, padded
// to `lanes`.
template <typename T>
inline void StagePixels(const GBufferViewT<T>& gb, const CameraSetup& cam, const std::uint32_t* idx,
                        const std::int32_t* xs, const std::int32_t* ys, std::size_t count,
                        std::size_t lanes, StagedPixels<T>& s) {
    using View = GBufferViewT<T>;
    const bool hasP = gb.hasPosition();
    const bool hasN = View::present(gb.normal), hasA = View::present(gb.albedo);
    for (std::size_t k = 0; k < lanes; ++k) {
        const std::size_t j = k < count ? k : count - 1;
        const std::size_t i = idx[j];
        s.index[k] = i;
        s.px[k] = static_cast<T>(xs[j]);
        s.pyUp[k] = static_cast<T>(cam.height - 1 - ys[j]);
        for (std::size_t c = 0; c < 3; ++c) {
            s.P[c][k] = hasP ? gb.position[c].at(i) : T(0);
            s.N[c][k] = hasN ? gb.normal[c].at(i) : T(View::kAbsentNormal);
            s.A[c][k] = hasA ? gb.albedo[c].at(i) : T(View::kAbsentAlbedo);
        }
        s.depth[k] = hasP ? T(0) : gb.windowDepth.at(i);
        s.roughness[k] = gb.roughness.present() ? gb.roughness.at(i) : T(View::kAbsentRoughness);
        s.sparkle[k] = gb.sparkle.present() ? gb.sparkle.at(i) : T(View::kAbsentSparkle);
    }
}

template <class D, typename T = hn::TFromD<D>>
HWY_INLINE V3T<D> Load3(D d, const T (&a)[3][kStagedMax]) {
    return V3T<D>{hn::LoadU(d, a[0]), hn::LoadU(d, a[1]), hn::LoadU(d, a[2])};
}
template <class D, typename T = hn::TFromD<D>>
HWY_INLINE void Store3(D d, const V3T<D>& v, T (&a)[3][kStagedMax]) {
    hn::StoreU(v.x, d, a[0]);
    hn::StoreU(v.y, d, a[1]);
    hn::StoreU(v.z, d, a[2]);
}

// The per-pixel inputs of one vector, as Shade takes them, with P.
template <class D>
struct LoadedL {
    V3T<D> P;
    InputL<D> in;
};

// Inputs of the staged pixels `s`.
template <class D, typename T = hn::TFromD<D>>
HWY_INLINE LoadedL<D> LoadStaged(D d, const LightingFrameT<T>& lf, const GBufferViewT<T>& gb,
                                 const StagedPixels<T>& s) {
    LoadedL<D> l;
    l.P = gb.hasPosition() ? Load3(d, s.P)
                           : ReconstructPosition(d, lf.camera, lf.invViewProj, hn::LoadU(d, s.px),
                                                 hn::LoadU(d, s.pyUp), hn::LoadU(d, s.depth));
    l.in.N = Load3(d, s.N);
    l.in.albedo = Load3(d, s.A);
    l.in.roughness = hn::LoadU(d, s.roughness);
    l.in.sparkle = hn::LoadU(d, s.sparkle);
    return l;
}

// One channel of Lanes(d) consecutive pixels from view index i (absent: `fallback`).
template <class D, typename T = hn::TFromD<D>>
HWY_INLINE VT<D> LoadChannel(D d, const GBufferChannelT<T>& c, std::size_t i, float fallback) {
    if (!c.present()) {
        return hn::Set(d, static_cast<T>(fallback));
    }
    if (c.stride == 1) {
        return hn::LoadU(d, c.data + i);
    }
    alignas(64) T lanes[HWY_MAX_BYTES / sizeof(T)];
    for (std::size_t k = 0; k < hn::Lanes(d); ++k) {
        lanes[k] = c.data[(i + k) * c.stride];
    }
    return hn::LoadU(d, lanes);
}

// A three-channel plane of Lanes(d) consecutive pixels; an interleaved xyz plane (the frame's
// own G-buffer) through one de-interleaving load.
template <class D, typename T = hn::TFromD<D>>
HWY_INLINE V3T<D> LoadPlane3(D d, const std::array<GBufferChannelT<T>, 3>& p, std::size_t i,
                             float fallback) {
    if (p[0].present() && p[0].stride == 3 && p[1].data == p[0].data + 1 &&
        p[2].data == p[0].data + 2 && p[1].stride == 3 && p[2].stride == 3) {
        V3T<D> v;
        hn::LoadInterleaved3(d, p[0].data + 3 * i, v.x, v.y, v.z);
        return v;
    }
    if (!GBufferViewT<T>::present(p)) {
        return Set3(d, Vec3T<T>(static_cast<T>(fallback)));
    }
    return {LoadChannel(d, p[0], i, fallback), LoadChannel(d, p[1], i, fallback),
            LoadChannel(d, p[2], i, fallback)};
}

// Inputs of Lanes(d) covered pixels at view indices i.. of one row, image coordinates from
// (x, y): the values StagePixels would copy, read in place.
template <class D, typename T = hn::TFromD<D>>
HWY_INLINE LoadedL<D> LoadRun(D d, const LightingFrameT<T>& lf, const GBufferViewT<T>& gb,
                              std::size_t i, int x, int y) {
    LoadedL<D> l;
    if (gb.hasPosition()) {
        l.P = LoadPlane3(d, gb.position, i, 0.0f);
    } else {
        // x + k per lane, exact in float (image coordinates are far below 2^24). The lane
        // offsets come from a constant table: Iota is built through memory on some targets,
        // and the store-to-load stall showed in the profile.
        alignas(64) static constexpr T kLaneOffsets[64] = {
            0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21,
            22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40, 41, 42, 43,
            44, 45, 46, 47, 48, 49, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59, 60, 61, 62, 63};
        static_assert(HWY_MAX_BYTES / sizeof(float) <= 64);
        const VT<D> px = hn::Add(hn::Set(d, static_cast<T>(x)), hn::Load(d, kLaneOffsets));
        const VT<D> py = hn::Set(d, static_cast<T>(lf.camera.height - 1 - y));
        l.P = ReconstructPosition(d, lf.camera, lf.invViewProj, px, py,
                                  LoadChannel(d, gb.windowDepth, i, 0.0f));
    }
    using View = GBufferViewT<T>;
    l.in.N = LoadPlane3(d, gb.normal, i, View::kAbsentNormal);
    l.in.albedo = LoadPlane3(d, gb.albedo, i, View::kAbsentAlbedo);
    l.in.roughness = LoadChannel(d, gb.roughness, i, View::kAbsentRoughness);
    l.in.sparkle = LoadChannel(d, gb.sparkle, i, View::kAbsentSparkle);
    return l;
}

// The lighting pass's work for one vector of pixels of one material with mask value `sand`
// (the one definition the pass and shadeGBufferPixel share): P stored or reconstructed
// (spec §2), V (ViewVector), the lights that reach P (ForEachLight, shading/lights-inl.h), and the
// combination of shade-inl.h.
template <class D, class Recorder, typename T = hn::TFromD<D>>
HWY_INLINE ResultL<D> ShadeLoaded(D d, const LightingFrameT<T>& lf,
                                  std::span<const FrameLightT<T>> lights, const MaterialTerms<T>& m,
                                  LoadedL<D>& l, std::size_t count, const Recorder& rec,
                                  LaneCounts& counts) {
    const CameraSetup& cam = lf.camera;
    const MT<D> valid = hn::FirstN(d, count);
    l.in.V = ViewVector(d, cam.eye, cam.forward, l.P); // spec §2, spec §3 (lights-inl.h)
    const V3T<D>& P = l.P;
    const auto each = [&](const auto& f) {
        ForEachLight(d, lights, P, valid, counts.reaching, counts.skipped, f);
    };
    const ResultL<D> r = Shade(d, l.in, m, Vec3T<T>(lf.ambient), each, rec);
    counts.bad += hn::CountTrue(d, hn::And(valid, r.normalFallback));
    return r;
}

template <class D, class Recorder, typename T = hn::TFromD<D>>
HWY_INLINE ResultL<D>
ShadeStaged(D d, const LightingFrameT<T>& lf, std::span<const FrameLightT<T>> lights,
            const GBufferViewT<T>& gb, const MaterialTerms<T>& m, const StagedPixels<T>& s,
            std::size_t count, const Recorder& rec, V3T<D>& P, LaneCounts& counts) {
    LoadedL<D> l = LoadStaged(d, lf, gb, s);
    const ResultL<D> r = ShadeLoaded(d, lf, lights, m, l, count, rec, counts);
    P = l.P;
    return r;
}

// Where ShadeTile writes its results.
template <typename T>
struct TileOutputs {
    std::array<T*, static_cast<int>(Layer::Count)> planes{}; // null: layer not stored
    T* beauty = nullptr;
    T* position = nullptr; // null: not stored
};

// Lanes(d) consecutive pixels of one row from view index i, image coordinates (x, y), all of
// one (material, M): read, shaded and written in place.
template <class D, typename T = hn::TFromD<D>>
HWY_INLINE void ShadeRunInPlace(D d, const LightingFrameT<T>& lf,
                                std::span<const FrameLightT<T>> lights, const GBufferViewT<T>& gb,
                                const MaterialTerms<T>& m, std::size_t i, int x, int y,
                                const TileOutputs<T>& o, LaneCounts& lc) {
    const std::size_t N = hn::Lanes(d);
    LoadedL<D> l = LoadRun(d, lf, gb, i, x, y);
    const ResultL<D> r = ShadeLoaded(d, lf, lights, m, l, N, NoTraceL{}, lc);
    hn::StoreInterleaved4(r.total.x, r.total.y, r.total.z, hn::Set(d, T(1)), d, o.beauty + 4 * i);
    for (std::size_t l2 = 0; l2 < o.planes.size(); ++l2) {
        if (o.planes[l2] != nullptr) {
            hn::StoreInterleaved3(r.layer[l2].x, r.layer[l2].y, r.layer[l2].z, d,
                                  o.planes[l2] + 3 * i);
        }
    }
    if (o.position != nullptr) {
        hn::StoreInterleaved3(l.P.x, l.P.y, l.P.z, d, o.position + 3 * i);
    }
}

// Shades the covered pixels of one tile. The scan shades each full vector of consecutive
// pixels of one row with one key (2 * material + M) in place as it meets it, the common case
// inside a surface; the other covered pixels are collected, grouped by key and shaded in
// vectors through the staging copy, or in place where a group holds such a run after all.
// Every pixel's values are the same either way (the lanes are independent). With
// `background`, the uncovered pixels get the nothing-drawn values on the scan.
template <typename T>
inline void ShadeTile(const LightingFrameT<T>& lf, std::span<const FrameLightT<T>> lights,
                      const GBufferViewT<T>& gb, const Rect& tile, LayerBuffersT<T>& out,
                      const Vec3* background, detail::TileCounts& counts) {
    using D = hn::ScalableTag<T>;
    const D d;
    const std::size_t N = hn::Lanes(d);
    const auto [x0, y0, x1, y1] = tile;
    TileOutputs<T> o;
    for (std::size_t l = 0; l < o.planes.size(); ++l) {
        o.planes[l] = out.layer[l].empty() ? nullptr : out.layer[l].data();
    }
    o.beauty = out.beauty.data();
    o.position = out.position.empty() ? nullptr : out.position.data();
    LaneCounts lc;
    std::uint64_t shadedInScan = 0, sandShaded = 0;
    constexpr std::uint32_t kUncovered = 0xFFFFFFFFu;
    const bool storedMask = gb.sandMask.present();
    const auto keyAt = [&](std::size_t i) {
        const std::uint16_t mat = gb.material[i];
        if (mat == GBuffer::kNoMaterial) {
            return kUncovered; // coverage comes from the G-buffer: no material, nothing drawn
        }
        const bool sand = storedMask ? gb.sandMask.at(i) >= T(0.5) : lf.materials[mat].sand;
        return 2u * mat + (sand ? 1u : 0u);
    };
    const auto termsOf = [&](std::uint32_t k) -> const MaterialTerms<T>& {
        return lf.materials[k / 2u].of(k % 2u != 0);
    };
    // The other covered pixels with their key, in scan order.
    std::vector<std::uint32_t> key, idx;
    std::vector<std::int32_t> xs, ys;
    const auto collect = [&](std::uint32_t k, std::size_t i, int x, int y) {
        key.push_back(k);
        idx.push_back(static_cast<std::uint32_t>(i));
        xs.push_back(x);
        ys.push_back(y);
    };
    bool oneKey = true;
    for (int y = y0; y < y1; ++y) {
        int x = x0;
        while (x < x1) {
            const std::size_t i = gb.index(x, y);
            const std::uint32_t k = keyAt(i);
            if (k == kUncovered) { // the run of uncovered pixels from x on
                int end = x + 1;
                while (end < x1 &&
                       gb.material[i + static_cast<std::size_t>(end - x)] == GBuffer::kNoMaterial) {
                    ++end;
                }
                if (background != nullptr) {
                    fillLayerRect(out, Rect{x, y, end, y + 1}, *background);
                }
                x = end;
                continue;
            }
            // The pixels from x on that share k, up to a vector's worth.
            std::size_t same = 1;
            const std::size_t room = static_cast<std::size_t>(x1 - x);
            while (same < N && same < room && keyAt(i + same) == k) {
                ++same;
            }
            if (same == N) {
                ShadeRunInPlace(d, lf, lights, gb, termsOf(k), i, x, y, o, lc);
                shadedInScan += N;
                sandShaded += (k & 1u) != 0 ? N : 0;
            } else {
                for (std::size_t j = 0; j < same; ++j) {
                    oneKey = oneKey && (key.empty() || key.front() == k);
                    collect(k, i + j, x + static_cast<int>(j), y);
                }
            }
            x += static_cast<int>(same);
        }
    }
    const std::size_t n = idx.size();
    if (!oneKey) { // group by key; the order within a group stays the scan order
        std::vector<std::uint32_t> order(n);
        for (std::size_t k = 0; k < n; ++k) {
            order[k] = static_cast<std::uint32_t>(k);
        }
        std::stable_sort(order.begin(), order.end(),
                         [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
        std::vector<std::uint32_t> k2(n), i2(n);
        std::vector<std::int32_t> x2(n), y2(n);
        for (std::size_t k = 0; k < n; ++k) {
            k2[k] = key[order[k]];
            i2[k] = idx[order[k]];
            x2[k] = xs[order[k]];
            y2[k] = ys[order[k]];
        }
        key.swap(k2);
        idx.swap(i2);
        xs.swap(x2);
        ys.swap(y2);
    }
    StagedPixels<T> s;
    StagedResults<T> res;
    std::size_t groupStart = 0;
    while (groupStart < n) {
        std::size_t groupEnd = groupStart + 1;
        while (groupEnd < n && key[groupEnd] == key[groupStart]) {
            ++groupEnd;
        }
        const MaterialTerms<T>& m = termsOf(key[groupStart]);
        sandShaded += (key[groupStart] & 1u) != 0 ? groupEnd - groupStart : 0;
        for (std::size_t c = groupStart; c < groupEnd; c += N) {
            const std::size_t count = std::min(N, groupEnd - c);
            const bool run =
                count == N && idx[c + N - 1] - idx[c] == N - 1 && ys[c] == ys[c + N - 1];
            if (run) {
                ShadeRunInPlace(d, lf, lights, gb, m, idx[c], xs[c], ys[c], o, lc);
                continue;
            }
            StagePixels(gb, lf.camera, &idx[c], &xs[c], &ys[c], count, N, s);
            V3T<D> P;
            const ResultL<D> r = ShadeStaged(d, lf, lights, gb, m, s, count, NoTraceL{}, P, lc);
            Store3(d, r.total, res.total);
            for (std::size_t l = 0; l < o.planes.size(); ++l) {
                if (o.planes[l] != nullptr) {
                    Store3(d, r.layer[l], res.layer[l]);
                }
            }
            if (o.position != nullptr) {
                Store3(d, P, res.P);
            }
            for (std::size_t j = 0; j < count; ++j) {
                const std::size_t i = s.index[j];
                o.beauty[4 * i] = res.total[0][j];
                o.beauty[4 * i + 1] = res.total[1][j];
                o.beauty[4 * i + 2] = res.total[2][j];
                o.beauty[4 * i + 3] = T(1);
                for (std::size_t l = 0; l < o.planes.size(); ++l) {
                    if (o.planes[l] != nullptr) {
                        o.planes[l][3 * i] = res.layer[l][0][j];
                        o.planes[l][3 * i + 1] = res.layer[l][1][j];
                        o.planes[l][3 * i + 2] = res.layer[l][2][j];
                    }
                }
                if (o.position != nullptr) {
                    o.position[3 * i] = res.P[0][j];
                    o.position[3 * i + 1] = res.P[1][j];
                    o.position[3 * i + 2] = res.P[2][j];
                }
            }
        }
        groupStart = groupEnd;
    }
    counts.shaded += shadedInScan + n;
    counts.evaluations += lc.reaching;
    counts.skipped += lc.skipped;
    counts.badNormals += lc.bad;
    counts.sand += sandShaded;
}

} // namespace lanes

// The tile kernel at either precision (core/dispatch.h).
template <typename T>
void ShadeTileLanes(const LightingFrameT<T>& lf, const FrameLightT<T>* lights,
                    std::size_t lightCount, const GBufferViewT<T>& gb, const Rect& tile,
                    LayerBuffersT<T>& out, const Vec3* background, detail::TileCounts& counts) {
    lanes::ShadeTile(lf, std::span<const FrameLightT<T>>(lights, lightCount), gb, tile, out,
                     background, counts);
}
SANDREF_PRECISION_KERNELS(ShadeTileLanes);

} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sandref {

LightingCounts& LightingCounts::operator+=(const LightingCounts& o) noexcept {
    shaded += o.shaded;
    evaluations += o.evaluations;
    skipped += o.skipped;
    badNormals += o.badNormals;
    tiles += o.tiles;
    tileLightsCulled += o.tileLightsCulled;
    sand += o.sand;
    return *this;
}

namespace detail {

LightingCounts tileLightingCounts(const TileCounts& c, std::uint64_t culled) noexcept {
    if (c.shaded == 0) {
        return {}; // a tile without coverage: nothing shaded, not counted
    }
    LightingCounts t;
    t.shaded = c.shaded;
    t.evaluations = c.evaluations;
    t.skipped = c.skipped + culled * c.shaded;
    t.badNormals = c.badNormals;
    t.tiles = 1;
    t.tileLightsCulled = culled;
    t.sand = c.sand;
    return t;
}

} // namespace detail

void storeLightingCounts(const LightingCounts& c, RenderStats& stats) noexcept {
    stats.pixelsShaded = c.shaded;
    stats.lightEvaluations = c.evaluations;
    stats.lightsSkipped = c.skipped;
    stats.badNormals = c.badNormals;
    stats.tilesShaded = c.tiles;
    stats.tileLightsCulled = c.tileLightsCulled;
    stats.sandPixelsShaded = c.sand;
}

namespace {
namespace hn = hwy::HWY_NAMESPACE;
namespace ln = HWY_NAMESPACE::lanes; // the static target's code, used at one lane
using D1 = hn::CappedTag<float, 1>;
} // namespace

SANDREF_EXPORT_BY_PRECISION(ShadeTileLanes);

Vec3 reconstructPosition(const CameraSetup& cam, int x, int y, float depth) noexcept {
    return reconstructPosition(cam, inverseViewProj<float>(cam), x, y, depth);
}

Vec3 reconstructPosition(const CameraSetup& cam, const Mat4& invViewProj, int x, int y,
                         float depth) noexcept {
    const D1 d;
    const ln::V3T<D1> P = ln::ReconstructPosition(
        d, cam, invViewProj, hn::Set(d, static_cast<float>(x)),
        hn::Set(d, static_cast<float>(cam.height - 1 - y)), hn::Set(d, depth));
    return ln::Lane0<D1>(P);
}

ShadedPixel shadeGBufferPixel(const LightingFrame& lf, const GBufferView& gb, int x, int y,
                              ShadeTrace<float>* trace) noexcept {
    const D1 d;
    ShadedPixel sp;
    const std::size_t i = gb.index(x, y);
    const MaterialConstants& mc = lf.materials[gb.material[i]];
    sp.sand = gb.sandMask.present() ? gb.sandMask.at(i) >= 0.5f : mc.sand;
    const MaterialTerms<float>& m = mc.terms[sp.sand ? 1 : 0];
    const std::uint32_t idx = static_cast<std::uint32_t>(i);
    ln::StagedPixels<float> s;
    ln::StagePixels(gb, lf.camera, &idx, &x, &y, 1, 1, s);
    ln::LaneCounts counts;
    const std::span<const FrameLight> lights = lf.lights;
    ln::V3T<D1> P;
    ln::ResultL<D1> r;
    if (trace != nullptr) {
        *trace = ShadeTrace<float>{};
        int traced = 0;
        r = ln::ShadeStaged(d, lf, lights, gb, m, s, 1,
                            ln::TraceRecorderL<float>{trace, &m, &traced}, P, counts);
        ln::SetTraceLightCount(*trace, static_cast<std::size_t>(counts.reaching));
    } else {
        r = ln::ShadeStaged(d, lf, lights, gb, m, s, 1, ln::NoTraceL{}, P, counts);
    }
    sp.P = ln::Lane0<D1>(P);
    sp.lightsReaching = static_cast<std::size_t>(counts.reaching);
    sp.lightsSkipped = counts.skipped;
    sp.result = ln::ToShadeResult(d, r);
    return sp;
}

namespace {

template <typename T>
void shadeTileT(const LightingFrameT<T>& lf, const GBufferViewT<T>& gb, const Rect& r,
                LayerBuffersT<T>& out, LightingCounts& counts, const Vec3* background) {
    detail::TileCounts c;
    std::uint64_t culled = 0;
    std::span<const FrameLightT<T>> lights = lf.lights;
    thread_local std::vector<FrameLightT<T>> kept;
    if (lf.cullLightsPerTile && !lf.lights.empty()) {
        culled = detail::cullTileLights(lf, gb, r, kept);
        lights = kept;
    }
    SANDREF_DISPATCH_BY_PRECISION(T, ShadeTileLanes)
    (lf, lights.data(), lights.size(), gb, r, out, background, c);
    counts += detail::tileLightingCounts(c, culled);
}

} // namespace

void shadeTile(const LightingFrame& lf, const GBufferView& gb, const Rect& r, LayerBuffers& out,
               LightingCounts& counts, const Vec3* background) {
    shadeTileT(lf, gb, r, out, counts, background);
}

void shadeTile(const LightingFrameD& lf, const GBufferViewT<double>& gb, const Rect& r,
               LayerBuffersT<double>& out, LightingCounts& counts, const Vec3* background) {
    shadeTileT(lf, gb, r, out, counts, background);
}

void lightingPass(const LightingFrame& lf, const GBufferView& gb, int tileSize, LayerBuffers& out,
                  RenderStats& stats) {
    const TileGrid grid(gb.width, gb.height, tileSize);
    tbb::enumerable_thread_specific<LightingCounts> counts;
    grid.parallelForEach(
        [&](int, const Rect& tile) { shadeTile(lf, gb, tile, out, counts.local()); });
    LightingCounts sum;
    for (const LightingCounts& c : counts) {
        sum += c; // integer sums: the same in any order
    }
    storeLightingCounts(sum, stats);
}
} // namespace sandref
#endif // HWY_ONCE
