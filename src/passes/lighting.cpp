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

#include "sandref/core/parallel.h"
#include "sandref/core/tiles.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/lighting.h"
#include "sandref/shading/common.h"
#include "sandref/shading/shader.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/passes/lighting.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep

#include <hwy/highway.h>

#include "sandref/shading/shade-inl.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace lanes {

// Spec §2: the world position from the window depth per lane, each operation in the written
// order (the scalar form reconstructPosition is this at one lane). px, py: the pixel's column
// and its row counted bottom-up (GL window rows), as floats.
template <class D>
HWY_INLINE V3T<D> ReconstructPositionL(D d, const CameraSetup& cam, VT<D> px, VT<D> py,
                                       VT<D> depth) {
    using T = hn::TFromD<D>;
    const VT<D> W = hn::Set(d, static_cast<T>(cam.width));
    const VT<D> H = hn::Set(d, static_cast<T>(cam.height));
    const VT<D> half = hn::Set(d, T(0.5)), one = hn::Set(d, T(1)), two = hn::Set(d, T(2));
    const VT<D> nx = hn::Sub(hn::Div(hn::Mul(two, hn::Add(px, half)), W), one);
    const VT<D> ny = hn::Sub(hn::Div(hn::Mul(two, hn::Add(py, half)), H), one);
    const VT<D> nz = hn::Sub(hn::Mul(two, depth), one);
    // h = ((M[0] ndc.x + M[1] ndc.y) + M[2] ndc.z) + M[3], column by column, per component.
    const auto& M = [&]() -> const auto& {
        if constexpr (std::is_same_v<T, float>) {
            return cam.invViewProjF;
        } else {
            return cam.invViewProj; // the double pipeline's unrounded inverse
        }
    }
    ();
    VT<D> h[4];
    for (int c = 0; c < 4; ++c) {
        h[c] = hn::Add(
            hn::Add(hn::Add(hn::Mul(hn::Set(d, M[0][c]), nx), hn::Mul(hn::Set(d, M[1][c]), ny)),
                    hn::Mul(hn::Set(d, M[2][c]), nz)),
            hn::Set(d, M[3][c]));
    }
    return V3T<D>{hn::Div(h[0], h[3]), hn::Div(h[1], h[3]), hn::Div(h[2], h[3])};
}

// A point light's distance attenuation per lane (scene/scene.h, pointLightAttenuation, in
// the same order; the light's falloff and range are the same for every lane).
template <class D>
HWY_INLINE VT<D> AttenuationL(D d, const Light& light, VT<D> dist) {
    using T = hn::TFromD<D>;
    const VT<D> d2 = hn::Mul(dist, dist);
    const VT<D> minD2 = hn::Set(d, static_cast<T>(1e-4));
    const VT<D> d2Floored = hn::IfThenElse(hn::Gt(d2, minD2), d2, minD2);
    const VT<D> one = hn::Set(d, T(1));
    VT<D> a = light.falloff == Falloff::InverseSquare ? hn::Div(one, d2Floored) : one;
    if (light.range > 0.0f) {
        if (light.falloff == Falloff::InverseSquare) {
            const VT<D> r = hn::Div(dist, hn::Set(d, static_cast<T>(light.range)));
            const VT<D> r2 = hn::Mul(r, r);
            const VT<D> w = Sat(d, hn::Sub(one, hn::Mul(r2, r2))); // no light beyond range
            a = hn::Mul(a, hn::Mul(w, w));
        } else {
            a = hn::IfThenZeroElse(hn::Gt(dist, hn::Set(d, static_cast<T>(light.range))), a);
        }
    }
    return a;
}

// The lights reaching each lane's P, in order: f(L, E, reach) for each light that reaches at
// least one lane of `valid`. Zero irradiance, out of range, or a light on the surface: the
// lane is skipped and counted in `skipped`; `reaching` counts the (lane, light) pairs shaded.
template <class D, class F>
HWY_INLINE void ForEachLightL(D d, std::span<const FrameLight> lights, const V3T<D>& P, MT<D> valid,
                              std::uint64_t& reaching, std::uint64_t& skipped, const F& f) {
    using T = hn::TFromD<D>;
    const VT<D> z = hn::Zero(d);
    const std::uint64_t lanes = hn::CountTrue(d, valid);
    for (const FrameLight& fl : lights) {
        const Light& light = fl.light;
        const Vec3T<T>& CI = fl.ci<T>();
        if (light.type == LightType::Directional) {
            const Vec3T<T>& E = CI; // spec §2: C I per channel
            if (E.x == T(0) && E.y == T(0) && E.z == T(0)) {
                skipped += lanes;
                continue;
            }
            reaching += lanes;
            f(Set3(d, Vec3T<T>(light.direction)), Set3(d, E), valid);
            continue;
        }
        const V3T<D> dv = Sub3(Set3(d, Vec3T<T>(light.position)), P);
        const VT<D> dist = hn::Sqrt(Dot3(dv, dv));
        const VT<D> att = AttenuationL(d, light, dist);
        const V3T<D> E = MulS(Set3(d, CI), att); // spec §2: C I first
        const MT<D> black = hn::And(hn::And(hn::Eq(E.x, z), hn::Eq(E.y, z)), hn::Eq(E.z, z));
        const MT<D> reach = hn::And(valid, hn::AndNot(black, hn::Gt(dist, z)));
        const std::uint64_t n = hn::CountTrue(d, reach);
        reaching += n;
        skipped += lanes - n;
        if (n != 0) {
            f(DivS(dv, dist), E, reach);
        }
    }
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
HWY_INLINE LoadedL<D> LoadStaged(D d, const CameraSetup& cam, const GBufferViewT<T>& gb,
                                 const StagedPixels<T>& s) {
    LoadedL<D> l;
    l.P = gb.hasPosition() ? Load3(d, s.P)
                           : ReconstructPositionL(d, cam, hn::LoadU(d, s.px), hn::LoadU(d, s.pyUp),
                                                  hn::LoadU(d, s.depth));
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
HWY_INLINE LoadedL<D> LoadRun(D d, const CameraSetup& cam, const GBufferViewT<T>& gb, std::size_t i,
                              int x, int y) {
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
        const VT<D> py = hn::Set(d, static_cast<T>(cam.height - 1 - y));
        l.P = ReconstructPositionL(d, cam, px, py, LoadChannel(d, gb.windowDepth, i, 0.0f));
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
// (spec §2), V = viewVector, the lights that reach P, and the combination of shade-inl.h.
template <class D, class Recorder, typename T = hn::TFromD<D>>
HWY_INLINE ResultL<D> ShadeLoadedL(D d, const LightingFrame& lf, std::span<const FrameLight> lights,
                                   const MaterialTerms<T>& m, LoadedL<D>& l, std::size_t count,
                                   const Recorder& rec, LaneCounts& counts) {
    const CameraSetup& cam = lf.camera;
    const MT<D> valid = hn::FirstN(d, count);
    // V = safeNormalize(camPos - P, -camForward) (spec §2, spec §3); the eye and forward are
    // the camera's float values, widened for the double pipeline
    l.in.V =
        SafeNormalize(d, Sub3(Set3(d, Vec3T<T>(cam.eye)), l.P), Set3(d, -Vec3T<T>(cam.forward)));
    const V3T<D>& P = l.P;
    const auto each = [&](const auto& f) {
        ForEachLightL(d, lights, P, valid, counts.reaching, counts.skipped, f);
    };
    const ResultL<D> r = Shade(d, l.in, m, Vec3T<T>(lf.ambient), each, rec);
    counts.bad += hn::CountTrue(d, hn::And(valid, r.normalFallback));
    return r;
}

template <class D, class Recorder, typename T = hn::TFromD<D>>
HWY_INLINE ResultL<D> ShadeStagedL(D d, const LightingFrame& lf, std::span<const FrameLight> lights,
                                   const GBufferViewT<T>& gb, const MaterialTerms<T>& m,
                                   const StagedPixels<T>& s, std::size_t count, const Recorder& rec,
                                   V3T<D>& P, LaneCounts& counts) {
    LoadedL<D> l = LoadStaged(d, lf.camera, gb, s);
    const ResultL<D> r = ShadeLoadedL(d, lf, lights, m, l, count, rec, counts);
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
HWY_INLINE void ShadeRunInPlace(D d, const LightingFrame& lf, std::span<const FrameLight> lights,
                                const GBufferViewT<T>& gb, const MaterialTerms<T>& m, std::size_t i,
                                int x, int y, const TileOutputs<T>& o, LaneCounts& lc) {
    const std::size_t N = hn::Lanes(d);
    LoadedL<D> l = LoadRun(d, lf.camera, gb, i, x, y);
    const ResultL<D> r = ShadeLoadedL(d, lf, lights, m, l, N, NoTraceL{}, lc);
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
inline void ShadeTile(const LightingFrame& lf, std::span<const FrameLight> lights,
                      const GBufferViewT<T>& gb, const Rect& tile, LayerBuffersT<T>& out,
                      const Vec3* background, std::uint64_t* counts) {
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
        return lf.materials[k / 2u].template of<T>(k % 2u != 0);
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
            const ResultL<D> r = ShadeStagedL(d, lf, lights, gb, m, s, count, NoTraceL{}, P, lc);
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
    counts[0] += shadedInScan + n;
    counts[1] += lc.reaching;
    counts[2] += lc.skipped;
    counts[3] += lc.bad;
    counts[4] += sandShaded;
}

} // namespace lanes

void ShadeTileLanes(const LightingFrame& lf, const FrameLight* lights, std::size_t lightCount,
                    const GBufferView& gb, const Rect& tile, LayerBuffers& out,
                    const Vec3* background, std::uint64_t* counts) {
    lanes::ShadeTile(lf, std::span<const FrameLight>(lights, lightCount), gb, tile, out, background,
                     counts);
}
void ShadeTileLanesDouble(const LightingFrame& lf, const FrameLight* lights, std::size_t lightCount,
                          const GBufferViewT<double>& gb, const Rect& tile,
                          LayerBuffersT<double>& out, const Vec3* background,
                          std::uint64_t* counts) {
    lanes::ShadeTile(lf, std::span<const FrameLight>(lights, lightCount), gb, tile, out, background,
                     counts);
}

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

void storeLightingCounts(const LightingCounts& c, RenderStats& stats) noexcept {
    stats.pixelsShaded = c.shaded;
    stats.lightEvaluations = c.evaluations;
    stats.lightsSkipped = c.skipped;
    stats.badNormals = c.badNormals;
    stats.tilesShaded = c.tiles;
    stats.tileLightsCulled = c.tileLightsCulled;
    stats.sandPixelsShaded = c.sand;
}

void allocateLayerBuffers(LayerBuffers& out, int width, int height, const FrameNeeds& needs,
                          bool wantLayerPlanes, bool wantPosition, const Vec3& background,
                          bool fill) {
    out.width = width;
    out.height = height;
    const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    // resizeForOverwrite keeps an earlier frame's memory; every value is then written by the
    // fill (here, or the caller's per tile), so nothing of that frame survives.
    resizeForOverwrite(out.beauty, 4 * n);
    for (std::size_t l = 0; l < out.layer.size(); ++l) {
        Buffer<float>& plane = out.layer[l];
        if ((wantLayerPlanes && needs.layer[l]) || needs.layerPlane[l]) {
            resizeForOverwrite(plane, 3 * n);
        } else {
            plane.clear();
            plane.shrink_to_fit(); // a layer this frame does not need holds no memory
        }
    }
    if (wantPosition || needs.positionPlane) {
        resizeForOverwrite(out.position, 3 * n);
    } else {
        out.position.clear();
        out.position.shrink_to_fit();
    }
    if (fill) {
        parallelFor(tbb::blocked_range<int>(0, height, 16), [&](const tbb::blocked_range<int>& r) {
            fillLayerRect(out, Rect{0, r.begin(), width, r.end()}, background);
        });
    }
}

template <typename T>
void fillLayerRect(LayerBuffersT<T>& out, const Rect& r, const Vec3& background) noexcept {
    for (int y = r.y0; y < r.y1; ++y) {
        const std::size_t i0 = out.index(r.x0, y);
        const std::size_t i1 = i0 + static_cast<std::size_t>(r.x1 - r.x0);
        T* beauty = out.beauty.data();
        for (std::size_t i = i0; i < i1; ++i) {
            beauty[4 * i] = T(background.x);
            beauty[4 * i + 1] = T(background.y);
            beauty[4 * i + 2] = T(background.z);
            beauty[4 * i + 3] = T(0);
        }
        for (Buffer<T>& plane : out.layer) {
            if (!plane.empty()) {
                std::fill(plane.data() + 3 * i0, plane.data() + 3 * i1, T(0));
            }
        }
        if (!out.position.empty()) {
            std::fill(out.position.data() + 3 * i0, out.position.data() + 3 * i1, T(0));
        }
    }
}
template void fillLayerRect(LayerBuffersT<float>&, const Rect&, const Vec3&) noexcept;
template void fillLayerRect(LayerBuffersT<double>&, const Rect&, const Vec3&) noexcept;

namespace {

template <typename T>
GBufferViewT<T> viewOf(const GBufferT<T>& gb) noexcept {
    GBufferViewT<T> v;
    v.width = gb.width;
    v.height = gb.height;
    v.originX = gb.originX;
    v.originY = gb.originY;
    v.material = gb.material.data();
    const auto one = [](const Buffer<T>& b) {
        return GBufferChannelT<T>{b.empty() ? nullptr : b.data(), 1};
    };
    const auto three = [](const Buffer<T>& b) {
        std::array<GBufferChannelT<T>, 3> c{};
        if (!b.empty()) {
            for (std::size_t k = 0; k < 3; ++k) {
                c[k] = GBufferChannelT<T>{b.data() + k, 3};
            }
        }
        return c;
    };
    v.windowDepth = one(gb.depth);
    v.normal = three(gb.normal);
    v.albedo = three(gb.albedo);
    v.roughness = one(gb.roughness);
    v.sparkle = one(gb.sparkle);
    return v;
}

} // namespace

GBufferView gbufferView(const GBuffer& gb) noexcept {
    return viewOf(gb);
}

GBufferViewT<double> gbufferView(const GBufferT<double>& gb) noexcept {
    return viewOf(gb);
}

std::vector<FrameLight> frameLights(const Scene& scene) {
    std::vector<FrameLight> out;
    out.reserve(scene.lights.size());
    for (const Light& light : scene.lights) {
        // spec §2: C I, in float and in double
        out.push_back(FrameLight{light, light.color * light.intensity,
                                 DVec3(light.color) * static_cast<double>(light.intensity)});
    }
    return out;
}

MaterialConstants materialConstants(const ShadingParams& p) {
    MaterialConstants mc;
    mc.sand = p.sand;
    ShadingParams asMask = p;
    for (int m = 0; m < 2; ++m) {
        asMask.sand = m == 1;
        mc.terms[static_cast<std::size_t>(m)] = materialTerms<float>(asMask);
        mc.termsDouble[static_cast<std::size_t>(m)] = materialTerms<double>(asMask);
    }
    return mc;
}

LightingFrame makeLightingFrame(const Scene& scene, const FrameNeeds& needs,
                                const CameraSetup& cam) {
    LightingFrame lf;
    lf.camera = cam;
    lf.ambient = scene.ambient;
    lf.lights = frameLights(scene);
    for (const ShadingParams& p : needs.shading) {
        lf.materials.push_back(materialConstants(p));
    }
    return lf;
}

namespace {
namespace hn = hwy::HWY_NAMESPACE;
namespace ln = HWY_NAMESPACE::lanes; // the static target's code, used at one lane
using D1 = hn::CappedTag<float, 1>;
} // namespace

HWY_EXPORT(ShadeTileLanes);
HWY_EXPORT(ShadeTileLanesDouble);

Vec3 reconstructPosition(const CameraSetup& cam, int x, int y, float depth) noexcept {
    const D1 d;
    const ln::V3T<D1> P = ln::ReconstructPositionL(
        d, cam, hn::Set(d, static_cast<float>(x)),
        hn::Set(d, static_cast<float>(cam.height - 1 - y)), hn::Set(d, depth));
    return ln::Lane0<D1>(P);
}

std::size_t gatherLights(std::span<const FrameLight> lights, const Vec3& P, LightSample<float>* out,
                         std::uint64_t& skipped) noexcept {
    const D1 d;
    std::uint64_t reaching = 0;
    std::size_t n = 0;
    ln::ForEachLightL(d, lights, ln::Set3(d, P), hn::FirstN(d, 1), reaching, skipped,
                      [&](const ln::V3T<D1>& L, const ln::V3T<D1>& E, ln::MT<D1>) {
                          out[n++] = LightSample<float>{ln::Lane0<D1>(L), ln::Lane0<D1>(E)};
                      });
    return n;
}

std::size_t gatherLights(const Scene& scene, const Vec3& P, LightSample<float>* out,
                         std::uint64_t& skipped) {
    const std::vector<FrameLight> lights = frameLights(scene);
    return gatherLights(lights, P, out, skipped);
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
    ln::V3T<D1> P;
    ln::ResultL<D1> r;
    if (trace != nullptr) {
        *trace = ShadeTrace<float>{};
        int traced = 0;
        r = ln::ShadeStagedL(d, lf, lf.lights, gb, m, s, 1,
                             ln::TraceRecorderL<float>{trace, &m, &traced}, P, counts);
        ln::SetTraceLightCount(*trace, static_cast<std::size_t>(counts.reaching));
    } else {
        r = ln::ShadeStagedL(d, lf, lf.lights, gb, m, s, 1, ln::NoTraceL{}, P, counts);
    }
    sp.P = ln::Lane0<D1>(P);
    sp.lightsReaching = static_cast<std::size_t>(counts.reaching);
    sp.lightsSkipped = counts.skipped;
    sp.result = ln::ToShadeResult(d, r);
    return sp;
}

namespace {

// Whether directional light `L` provably adds nothing to any covered pixel of `r`: every
// pixel's G-buffer normal N faces away from it by a margin (N.L < -1e-4 |N|, so the shading's
// dot of the normalised N is negative too) and, for a sand pixel, so does the contrast normal
// (N.x, ys N.y, N.z), and the material masks its lobes by N.L (maskSpecByNdotL). Then every
// diffuse model gives 0, Lambert gives 0 and the lobes are masked: the light's terms are +0
// and leave every sum's bits as they are. A missing or zero normal (shaded as +Y) never
// passes. Stops at the first pixel that does not pass.
template <typename T>
bool directionalBelowTile(const LightingFrame& lf, const GBufferViewT<T>& gb, const Rect& r,
                          const Vec3& Lf) noexcept {
    if (!GBufferViewT<T>::present(gb.normal)) {
        return false;
    }
    const bool storedMask = gb.sandMask.present();
    for (int y = r.y0; y < r.y1; ++y) {
        for (int x = r.x0; x < r.x1; ++x) {
            const std::size_t i = gb.index(x, y);
            const std::uint16_t mat = gb.material[i];
            if (mat == GBuffer::kNoMaterial) {
                continue;
            }
            const MaterialConstants& mc = lf.materials[mat];
            const bool sand = storedMask ? gb.sandMask.at(i) >= T(0.5) : mc.sand;
            const MaterialTerms<T>& m = mc.template of<T>(sand);
            const Vec3T<T> L(Lf);
            const Vec3T<T> N{gb.normal[0].at(i), gb.normal[1].at(i), gb.normal[2].at(i)};
            const T margin = static_cast<T>(-1e-4) * std::sqrt(dot3(N, N));
            if (!(dot3(N, L) < margin)) {
                return false;
            }
            if (m.sand) {
                const T contrast = contrastDot(N, L, m.ys);
                if (!(contrast < margin) || !m.maskSpec) {
                    return false;
                }
            }
        }
    }
    return true;
}

// The world-space box that holds every covered pixel's position in `r`: from the stored positions,
// or from the depth range and the tile's corners (the frustum slice of the tile between its nearest
// and farthest depth is the hull of those eight points). False when nothing in `r` is covered.
template <typename T>
bool tileBounds(const LightingFrame& lf, const GBufferViewT<T>& gb, const Rect& r, DVec3& lo,
                DVec3& hi) noexcept {
    bool covered = false;
    lo = DVec3(std::numeric_limits<double>::infinity());
    hi = -lo;
    T dmin = T(1), dmax = T(0);
    const bool stored = gb.hasPosition();
    for (int y = r.y0; y < r.y1; ++y) {
        for (int x = r.x0; x < r.x1; ++x) {
            const std::size_t i = gb.index(x, y);
            if (gb.material[i] == GBuffer::kNoMaterial) {
                continue;
            }
            covered = true;
            if (stored) {
                const DVec3 p{gb.position[0].at(i), gb.position[1].at(i), gb.position[2].at(i)};
                lo = glm::min(lo, p);
                hi = glm::max(hi, p);
            } else {
                const T z = gb.windowDepth.at(i);
                dmin = std::min(dmin, z);
                dmax = std::max(dmax, z);
            }
        }
    }
    if (!covered) {
        return false;
    }
    if (!stored) {
        const CameraSetup& cam = lf.camera;
        const DMat4 inv = glm::inverse(cam.viewProj);
        for (const int cx : {r.x0, r.x1}) {
            for (const int cy : {r.y0, r.y1}) {
                for (const T z : {dmin, dmax}) {
                    const DVec4 ndc{2.0 * cx / cam.width - 1.0, 1.0 - 2.0 * cy / cam.height,
                                    2.0 * static_cast<double>(z) - 1.0, 1.0};
                    const DVec4 h = inv * ndc;
                    const DVec3 p = DVec3(h) / h.w;
                    lo = glm::min(lo, p);
                    hi = glm::max(hi, p);
                }
            }
        }
    }
    return std::isfinite(lo.x + lo.y + lo.z + hi.x + hi.y + hi.z);
}

// The lights that may reach some covered pixel of `r`, in scene order, into `kept`; returns how
// many were culled. A point light with a
// range is culled when the tile's box lies beyond the range (with a margin for the float
// reconstruction of P: its attenuation is then exactly 0 in every pixel); a directional light
// when directionalBelowTile says so. Zero-irradiance lights are left to the per-pixel skip.
template <typename T>
std::uint64_t cullTileLights(const LightingFrame& lf, const GBufferViewT<T>& gb, const Rect& r,
                             std::vector<FrameLight>& kept) {
    kept.clear();
    std::uint64_t culled = 0;
    DVec3 lo, hi;
    bool haveBounds = false, boundsDone = false;
    for (const FrameLight& fl : lf.lights) {
        const Light& light = fl.light;
        const bool black = fl.CI.x == 0.0f && fl.CI.y == 0.0f && fl.CI.z == 0.0f;
        bool cull = false;
        if (!black && light.type == LightType::Point && light.range > 0.0f) {
            if (!boundsDone) {
                haveBounds = tileBounds(lf, gb, r, lo, hi);
                boundsDone = true;
            }
            if (haveBounds) {
                const DVec3 p(light.position);
                const DVec3 q = glm::clamp(p, lo, hi);
                const double scale = std::max({glm::length(lo), glm::length(hi), 1.0});
                cull = glm::length(p - q) >
                       static_cast<double>(light.range) * (1.0 + 1e-3) + 1e-3 * scale;
            }
        } else if (!black && light.type == LightType::Directional) {
            cull = directionalBelowTile(lf, gb, r, light.direction);
        }
        if (cull) {
            ++culled;
        } else {
            kept.push_back(fl);
        }
    }
    return culled;
}

template <typename T>
void shadeTileT(const LightingFrame& lf, const GBufferViewT<T>& gb, const Rect& r,
                LayerBuffersT<T>& out, LightingCounts& counts, const Vec3* background) {
    // shaded, light evaluations, skipped, bad normals, shaded with the sand terms (M = 1)
    std::uint64_t c[5] = {0, 0, 0, 0, 0};
    std::uint64_t culled = 0;
    std::span<const FrameLight> lights = lf.lights;
    thread_local std::vector<FrameLight> kept;
    if (lf.cullLightsPerTile && !lf.lights.empty()) {
        culled = cullTileLights(lf, gb, r, kept);
        lights = kept;
    }
    if constexpr (std::is_same_v<T, float>) {
        HWY_DYNAMIC_DISPATCH(ShadeTileLanes)
        (lf, lights.data(), lights.size(), gb, r, out, background, c);
    } else {
        HWY_DYNAMIC_DISPATCH(ShadeTileLanesDouble)
        (lf, lights.data(), lights.size(), gb, r, out, background, c);
    }
    if (c[0] == 0) {
        return; // a tile without coverage: nothing shaded, not counted
    }
    // A culled light's (pixel, light) pairs are skipped, as the per-pixel skip counts them.
    LightingCounts t{c[0], c[1], c[2] + culled * c[0], c[3], 1};
    t.tileLightsCulled = culled;
    t.sand = c[4];
    counts += t;
}

} // namespace

void shadeTile(const LightingFrame& lf, const GBufferView& gb, const Rect& r, LayerBuffers& out,
               LightingCounts& counts, const Vec3* background) {
    shadeTileT(lf, gb, r, out, counts, background);
}

void shadeTile(const LightingFrame& lf, const GBufferViewT<double>& gb, const Rect& r,
               LayerBuffersT<double>& out, LightingCounts& counts, const Vec3* background) {
    shadeTileT(lf, gb, r, out, counts, background);
}

std::size_t tileLightsKept(const LightingFrame& lf, const GBufferView& gb, const Rect& r) {
    if (!lf.cullLightsPerTile || lf.lights.empty()) {
        return lf.lights.size();
    }
    std::vector<FrameLight> kept;
    return lf.lights.size() - static_cast<std::size_t>(cullTileLights(lf, gb, r, kept));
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
