// GPU-rule sampling (raster spec §4.7-§4.11, spec §9.3-§9.4): integer-index
// wrap modes, nearest/bilinear at level 0, trilinear with the exact-length LOD, the
// EXT_texture_filter_anisotropic example scheme, and texel-exact nearest-lod0.
//
// The filtering (bilinear, trilinear, anisotropic) is written once on Highway vectors and
// compiled for every SIMD target (docs/performance.md, "Sampler (SIMD)"). The lanes are
// lookups: sampleBatch takes many lookups of one texture, groups them by their first mip level,
// and filters the same probe of every lookup of a group together, with the texels fetched by
// gathers. Each lane performs exactly the float operations of the one-probe formulas of
// docs/textures.md in their order (no fused multiply-add), the decoded texels are the
// decoder's (texel_decode.h) values, and each lookup's probes are summed one after another in
// probe order, so every target, SCALAR included, and any batch size return the same bits.
// sample() is a batch of one. The texel format, colour space and channel count are template
// parameters, so the inner loops carry no per-texel switch.
#include "sandref/texture/sampler.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "sampler_common.h"
#include "texel_decode.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/texture/sampler.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep

#include <hwy/highway.h>

#include "sandref/core/exp2log2-inl.h"
#include "sandref/core/lanes-inl.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace {
namespace hn = hwy::HWY_NAMESPACE;

static_assert(std::endian::native == std::endian::little,
              "texel words are split into channels assuming little-endian loads");

constexpr std::size_t kMaxLanes = HWY_MAX_BYTES / sizeof(float);

// The texel indices of the lanes of D: 32-bit integers, one per lane whatever D's type (for
// double lanes a half-width vector).
template <class D>
using IdxD = hn::Rebind<std::int32_t, D>;

// int32 <-> the lane type of D, exact for the values used (|i| <= 2^30): ConvertTo for float,
// the widening and truncating narrowing conversions for double.
template <class D, class VI>
HWY_INLINE hn::Vec<D> ToReal(D d, VI i) {
    if constexpr (sizeof(hn::TFromD<D>) == 4) {
        return hn::ConvertTo(d, i);
    } else {
        return hn::PromoteTo(d, i);
    }
}
template <class D>
HWY_INLINE hn::Vec<IdxD<D>> Truncate(D /*d*/, hn::Vec<D> x) {
    const IdxD<D> di;
    if constexpr (sizeof(hn::TFromD<D>) == 4) {
        return hn::ConvertTo(di, x);
    } else {
        return hn::DemoteTo(di, x);
    }
}

// log2 per lane: sandref's own for float (core/exp2log2-inl.h), the C library's for double.
template <class D>
HWY_INLINE hn::Vec<D> Log2R(D d, hn::Vec<D> x) {
    if constexpr (sizeof(hn::TFromD<D>) == 4) {
        return Log2(d, x);
    } else {
        return MapLanes(
            d, [](double v) { return std::log2(v); }, x);
    }
}

// std::clamp(v, lo, hi) per lane, including its NaN behaviour (NaN passes through).
template <class V>
HWY_INLINE V ClampStd(V v, V lo, V hi) {
    return hn::IfThenElse(hn::Lt(v, lo), lo, hn::IfThenElse(hn::Lt(hi, v), hi, v));
}

// detail::floorToInt per lane: NaN -> 0, clamp to +-2^30, floor. Returns the floor both as a
// lane value and as the index: within +-2^30 floor(x) is an integer that float (and double)
// holds exactly, so the two are the same number and x - floor needs no conversion back. NaN is
// replaced before the clamp, so Min and Max see no NaN and clamp as std::clamp does.
template <class D, class V = hn::Vec<D>>
struct FloorL {
    V value;
    hn::Vec<IdxD<D>> index;
};
// kInRange: the caller knows every lane is finite and within +-2^22 (kInRangeLimit), where the
// NaN replacement and the clamp change nothing, so they are left out, and where the float floor
// f converts to its integer without a conversion instruction: f + 1.5 2^23 is exact there (the
// sum lies in [2^23, 2^24), whose float spacing is 1) and its bits are the magic's plus f. (The
// vector conversion itself costs four more operations on AVX-512 for its overflow rule.)
inline constexpr float kInRangeLimit = 4194304.0f; // 2^22
template <bool kInRange, class D, class V = hn::Vec<D>>
HWY_INLINE FloorL<D> FloorToInt(D d, V x) {
    if constexpr (kInRange) {
        const V f = hn::Floor(x);
        if constexpr (sizeof(hn::TFromD<D>) == 4) {
            const IdxD<D> di;
            const V magic = hn::Set(d, 12582912.0f); // 1.5 2^23
            return {f, hn::Sub(hn::BitCast(di, hn::Add(f, magic)), hn::BitCast(di, magic))};
        } else {
            return {f, Truncate(d, f)};
        }
    } else {
        const V lim = hn::Set(d, detail::kFloorLimit);
        const V xc =
            hn::Min(hn::Max(hn::IfThenElse(hn::IsNaN(x), hn::Zero(d), x), hn::Neg(lim)), lim);
        const V f = hn::Floor(xc);
        return {f, Truncate(d, f)};
    }
}

// Optional fixed-point rounding of a weight in [0, 1] (0 bits: unchanged):
// std::round(t * 2^bits) / 2^bits, halfway cases away from zero, -0 and NaN kept.
template <class D, class V = hn::Vec<D>>
HWY_INLINE V Quantise(D d, V t, int bits) {
    if (bits <= 0) {
        return t;
    }
    const V scale = hn::Set(d, std::ldexp(1.0f, std::min(bits, 23))); // 23: float's fraction
    const V y = hn::Mul(t, scale);
    const V f = hn::Floor(y);
    V r = hn::IfThenElse(hn::Ge(hn::Sub(y, f), hn::Set(d, 0.5f)), hn::Add(f, hn::Set(d, 1.0f)), f);
    r = hn::IfThenElse(hn::Or(hn::Eq(y, hn::Zero(d)), hn::IsNaN(y)), y, r);
    return hn::Div(r, scale);
}

// detail::wrapIndex per lane; power-of-two repeat and clamp-to-edge in vector form, the modes
// with an integer modulo lane by lane through the scalar definition.
template <class DI, class VI = hn::Vec<DI>>
HWY_INLINE VI WrapLanes(DI di, VI i, int size, bool pow2, Wrap mode) {
    if (mode == Wrap::Repeat && pow2) {
        return hn::And(i, hn::Set(di, size - 1));
    }
    if (mode == Wrap::ClampToEdge) {
        return hn::Min(hn::Max(i, hn::Zero(di)), hn::Set(di, size - 1));
    }
    alignas(64) std::int32_t lanes[kMaxLanes];
    hn::Store(i, di, lanes);
    for (std::size_t k = 0; k < hn::Lanes(di); ++k) {
        lanes[k] = detail::wrapIndex(lanes[k], size, pow2, mode);
    }
    return hn::Load(di, lanes);
}

// The 32-bit little-endian words at word indices `index` of `bytes`. Every lane's index is a
// valid one (wrapped), so full-width gathers never read outside the level.
template <class DI, class VI = hn::Vec<DI>>
HWY_INLINE VI GatherWords(DI di, const std::uint8_t* bytes, VI index) {
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX2
    return hn::GatherIndex(di, reinterpret_cast<const std::int32_t*>(bytes), index);
#else
    alignas(64) std::int32_t idx[kMaxLanes];
    alignas(64) std::int32_t words[kMaxLanes];
    hn::Store(index, di, idx);
    for (std::size_t k = 0; k < hn::Lanes(di); ++k) {
        std::memcpy(&words[k], bytes + 4 * static_cast<std::size_t>(idx[k]), 4);
    }
    return hn::Load(di, words);
#endif
}

// 8-bit code -> float: c / 255 correctly rounded (= unorm8ToFloatTable), or the sRGB table.
template <bool Srgb, class D, class VI>
HWY_INLINE hn::Vec<D> Decode8(D d, VI code) {
    if constexpr (Srgb) {
        return hn::GatherIndex(d, srgb8ToLinearTable().data(), code);
    } else {
        return hn::Div(hn::ConvertTo(d, code), hn::Set(d, 255.0f));
    }
}

template <class D, class VI>
HWY_INLINE hn::Vec<D> Decode16(D d, VI code) {
    return hn::Div(hn::ConvertTo(d, code), hn::Set(d, 65535.0f)); // UNORM16, as load16 / 65535
}

// The decoded texels (detail::TexelDecoder's values) at texel indices `idx`, channels < kCh.
template <TexelFormat F, bool Srgb, int kCh, class D, class VI>
HWY_INLINE void Texels(D d, const std::uint8_t* data, VI idx, hn::Vec<D>* out) {
    const hn::RebindToSigned<D> di;
    if constexpr (F == TexelFormat::RGBA8) {
        const VI w = GatherWords(di, data, idx);
        const VI m = hn::Set(di, 0xff);
        out[0] = Decode8<Srgb>(d, hn::And(w, m));
        out[1] = Decode8<Srgb>(d, hn::And(hn::ShiftRight<8>(w), m));
        out[2] = Decode8<Srgb>(d, hn::And(hn::ShiftRight<16>(w), m));
        if constexpr (kCh == 4) {
            out[3] = Decode8<false>(d, hn::And(hn::ShiftRight<24>(w), m)); // alpha: linear
        }
    } else if constexpr (F == TexelFormat::R8) {
        alignas(64) std::int32_t lanes[kMaxLanes];
        hn::Store(idx, di, lanes);
        for (std::size_t k = 0; k < hn::Lanes(di); ++k) {
            lanes[k] = data[static_cast<std::size_t>(lanes[k])];
        }
        out[0] = Decode8<Srgb>(d, hn::Load(di, lanes));
        out[1] = hn::Zero(d);
        out[2] = hn::Zero(d);
        if constexpr (kCh == 4) {
            out[3] = hn::Set(d, 1.0f);
        }
    } else if constexpr (F == TexelFormat::RGBA16) {
        const VI w0 = GatherWords(di, data, hn::Add(idx, idx));
        const VI m = hn::Set(di, 0xffff);
        out[0] = Decode16(d, hn::And(w0, m));
        out[1] = Decode16(d, hn::And(hn::ShiftRight<16>(w0), m));
        const VI w1 = GatherWords(di, data, hn::Add(hn::Add(idx, idx), hn::Set(di, 1)));
        out[2] = Decode16(d, hn::And(w1, m));
        if constexpr (kCh == 4) {
            out[3] = Decode16(d, hn::And(hn::ShiftRight<16>(w1), m));
        }
    } else { // RGBA32F
        const VI base = hn::ShiftLeft<2>(idx);
        for (int c = 0; c < kCh; ++c) {
            out[c] = hn::BitCast(d, GatherWords(di, data, hn::Add(base, hn::Set(di, c))));
        }
    }
}

// Texels for lanes of any type: the texels are decoded to float (a stored texel's value is a
// float whatever the precision, docs/accuracy.md), then widened for double lanes.
template <TexelFormat F, bool Srgb, int kCh, class D, class VI>
HWY_INLINE void TexelsOf(D d, const std::uint8_t* data, VI idx, hn::Vec<D>* out) {
    if constexpr (sizeof(hn::TFromD<D>) == 4) {
        Texels<F, Srgb, kCh>(d, data, idx, out);
    } else {
        const hn::Rebind<float, D> df;
        hn::Vec<decltype(df)> t[4];
        Texels<F, Srgb, kCh>(df, data, idx, t);
        for (int c = 0; c < kCh; ++c) {
            out[c] = hn::PromoteTo(d, t[c]);
        }
    }
}

// raster spec §4.7, per lane: x = u W - 0.5, i0 = floor(x), i1 = i0 + 1, a = frac(x), both
// indices wrapped; mix(mix(t00, t10, a), mix(t01, t11, a), b), mix(p, q, t) = p (1 - t) + q t.
// kInRange: every lane's x and y are finite and within +-2^22 (FloorToInt), where x - floor(x)
// lies in [0, 1] (exact, or a tiny negative x rounding up to 1) and its clamp changes nothing.
template <TexelFormat F, bool Srgb, int kCh, bool kInRange, class D, class V = hn::Vec<D>>
HWY_INLINE void Bilinear(D d, const detail::LevelRef& L, const SamplerDesc& s, V u, V v, V* out) {
    const IdxD<D> di;
    const V half = hn::Set(d, 0.5f);
    const V zero = hn::Zero(d);
    const V one = hn::Set(d, 1.0f);
    const V x = hn::Sub(hn::Mul(u, hn::Set(d, L.fw)), half);
    const V y = hn::Sub(hn::Mul(v, hn::Set(d, L.fh)), half);
    const FloorL<D> fx = FloorToInt<kInRange>(d, x);
    const FloorL<D> fy = FloorToInt<kInRange>(d, y);
    const auto ix = fx.index, iy = fy.index;
    // x - floor(x) is exact in float; the clamp only matters past +-2^30, where the floor
    // saturates.
    const auto frac = [&](V t, V f) {
        if constexpr (kInRange) {
            return hn::Sub(t, f);
        } else {
            return ClampStd(hn::Sub(t, f), zero, one);
        }
    };
    const V a = Quantise(d, frac(x, fx.value), s.subTexelBits);
    const V b = Quantise(d, frac(y, fy.value), s.subTexelBits);
    const auto i1 = hn::Add(ix, hn::Set(di, 1));
    const auto j1 = hn::Add(iy, hn::Set(di, 1));
    const auto c0 = WrapLanes(di, ix, L.w, L.pow2W, s.wrapU);
    const auto c1 = WrapLanes(di, i1, L.w, L.pow2W, s.wrapU);
    const auto w = hn::Set(di, L.w);
    const auto r0 = hn::Mul(WrapLanes(di, iy, L.h, L.pow2H, s.wrapV), w);
    const auto r1 = hn::Mul(WrapLanes(di, j1, L.h, L.pow2H, s.wrapV), w);
    V t00[4], t10[4], t01[4], t11[4];
    TexelsOf<F, Srgb, kCh>(d, L.data, hn::Add(r0, c0), t00);
    TexelsOf<F, Srgb, kCh>(d, L.data, hn::Add(r0, c1), t10);
    TexelsOf<F, Srgb, kCh>(d, L.data, hn::Add(r1, c0), t01);
    TexelsOf<F, Srgb, kCh>(d, L.data, hn::Add(r1, c1), t11);
    const V a1 = hn::Sub(one, a);
    const V b1 = hn::Sub(one, b);
    for (int c = 0; c < kCh; ++c) {
        const V row0 = hn::Add(hn::Mul(t00[c], a1), hn::Mul(t10[c], a));
        const V row1 = hn::Add(hn::Mul(t01[c], a1), hn::Mul(t11[c], a));
        out[c] = hn::Add(hn::Mul(row0, b1), hn::Mul(row1, b));
    }
}

// The footprint analysis of raster spec §4.8-§4.10 per lane (LodInfo per lookup): rho along
// both axes from the exact derivative lengths, the EXT_texture_filter_anisotropic probe count
// and lambda = log2(rho_max / N) + bias clamped to the levels. log2 is sandref's
// (core/exp2log2-inl.h), the same bits on every target. computeLod is one lane of it.
template <class D>
struct LodL {
    hn::Vec<D> rhoMax, rhoMin, probes, lambda, majorU, majorV;
};

template <class D, class V = hn::Vec<D>>
HWY_INLINE LodL<D> ComputeLodL(D d, const Texture& tex, const SamplerDesc& s, V dxu, V dxv, V dyu,
                               V dyv) {
    const V zero = hn::Zero(d), one = hn::Set(d, 1.0f);
    const V w = hn::Set(d, static_cast<float>(tex.levels[0].width));
    const V h = hn::Set(d, static_cast<float>(tex.levels[0].height));
    const V ax = hn::Mul(dxu, w), ay = hn::Mul(dxv, h);
    const V bx = hn::Mul(dyu, w), by = hn::Mul(dyv, h);
    const V px = hn::Sqrt(hn::Add(hn::Mul(ax, ax), hn::Mul(ay, ay)));
    const V py = hn::Sqrt(hn::Add(hn::Mul(bx, bx), hn::Mul(by, by)));
    const auto xMajor = hn::Ge(px, py);
    LodL<D> r;
    r.rhoMax = hn::IfThenElse(xMajor, px, py);
    r.rhoMin = hn::IfThenElse(xMajor, py, px);
    r.probes = one;
    r.lambda = zero;
    // NaN/Inf footprint: rho is forced to 0, so lambda = 0 and one probe (as llvmpipe).
    const V inf = hn::Set(d, std::numeric_limits<float>::infinity());
    const auto finite = hn::And(hn::Lt(hn::Abs(px), inf), hn::Lt(hn::Abs(py), inf));
    r.majorU = hn::IfThenElseZero(finite, hn::IfThenElse(xMajor, dxu, dyu));
    r.majorV = hn::IfThenElseZero(finite, hn::IfThenElse(xMajor, dxv, dyv));
    if (s.filter != Filter::Trilinear) {
        return r; // Nearest/Bilinear/NearestLod0 read level 0 and ignore the footprint
    }
    const float bias = std::isfinite(s.lodBias) ? s.lodBias : 0.0f; // NaN would poison lambda
    // Magnification: the isotropic lambda log2(rho_max) + bias <= 0 means the whole footprint
    // fits in one texel, so one bilinear probe at level 0 is the answer.
    const auto minified =
        hn::And(finite, bias == 0.0f ? hn::Gt(r.rhoMax, one)
                                     : hn::Gt(hn::Add(Log2R(d, r.rhoMax), hn::Set(d, bias)), zero));
    if (hn::AllFalse(d, minified)) {
        return r;
    }
    V n = one;
    const int maxAniso = std::clamp(s.maxAniso, 1, 16); // [1, 16] as documented in params.h
    if (maxAniso > 1) {
        const V ratio = hn::Div(r.rhoMax, r.rhoMin); // rho_min = 0 gives +inf: N = maxAniso
        const V cap = hn::Set(d, static_cast<float>(maxAniso));
        // max(1, ceil(ratio)) below the cap (ratio is then finite and < 16)
        const V c = hn::Ceil(hn::IfThenElse(hn::Ge(ratio, cap), one, ratio));
        n = hn::IfThenElse(hn::Ge(ratio, cap), cap, hn::IfThenElse(hn::Lt(c, one), one, c));
    }
    const V lambda = hn::Add(Log2R(d, hn::Div(r.rhoMax, n)), hn::Set(d, bias));
    const V last = hn::Set(d, static_cast<float>(tex.levels.size() - 1));
    // std::clamp(lambda, 0, last)
    const V clamped = hn::IfThenElse(hn::Lt(lambda, zero), zero,
                                     hn::IfThenElse(hn::Lt(last, lambda), last, lambda));
    r.probes = hn::IfThenElse(minified, n, one);
    r.lambda = hn::IfThenElseZero(minified, clamped);
    return r;
}

constexpr std::size_t kChunk = 64; // lookups grouped per pass; a multiple of every lane count

// The level choice of lookups: first level, blend weight to the next, probe count and the
// major axis the probes step along, one array per value.
template <typename T>
struct Picks {
    alignas(64) std::int32_t level[kChunk];
    alignas(64) T frac[kChunk], probes[kChunk], mu[kChunk], mv[kChunk];
};

// Level choice of lookups first..first + Lanes(d) (raster spec §4.8-§4.10).
template <class D, typename T = hn::TFromD<D>>
HWY_INLINE void PickLevels(D d, const Texture& tex, const SamplerDesc& s, const T* dxu,
                           const T* dxv, const T* dyu, const T* dyv, std::size_t k, Picks<T>& p) {
    const IdxD<D> di;
    // Bilinear needs no case of its own: ComputeLodL gives it lambda 0 and one probe.
    const LodL<D> lod = ComputeLodL(d, tex, s, hn::Load(d, dxu + k), hn::Load(d, dxv + k),
                                    hn::Load(d, dyu + k), hn::Load(d, dyv + k));
    const auto last = hn::Set(di, static_cast<int>(tex.levels.size()) - 1);
    const auto l0 = Truncate(d, lod.lambda); // lambda >= 0: truncation is floor
    hn::Vec<D> frac = Quantise(d, hn::Sub(lod.lambda, ToReal(d, l0)), s.mipFractionBits);
    // lambda clamped to levels - 1: the smallest level alone
    if constexpr (sizeof(T) == 4) {
        const auto atLast = hn::RebindMask(d, hn::Not(hn::Gt(last, l0))); // l0 >= last
        frac = hn::IfThenZeroElse(atLast, frac);
    } else {
        frac = hn::IfThenZeroElse(hn::Ge(ToReal(d, l0), ToReal(d, last)), frac);
    }
    hn::Store(hn::Min(l0, last), di, p.level + k);
    hn::Store(frac, d, p.frac + k);
    hn::Store(lod.probes, d, p.probes + k);
    hn::Store(lod.majorU, d, p.mu + k);
    hn::Store(lod.majorV, d, p.mv + k);
}

// The lookups of a chunk as columns, one array per value (uv and its derivatives), with the
// caller's scale applied and padded with zero footprints at the origin up to kChunk.
template <typename T>
struct ChunkIn {
    alignas(64) T u[kChunk], v[kChunk], dxu[kChunk], dxv[kChunk], dyu[kChunk], dyv[kChunk];
};

// The lookups of one group (one first level), one array per value, padded with harmless
// lookups (one probe at the origin) up to a whole number of vectors. A group that holds its
// whole chunk (the common case) points at the chunk's and the picks' arrays, whose padding
// lanes are such lookups already; any other group copies its lookups into `own`.
template <typename T>
struct Group {
    std::uint32_t count = 0;
    bool whole = false; // lookup j of the group is lookup j of the chunk
    const T *u = nullptr, *v = nullptr, *mu = nullptr, *mv = nullptr, *frac = nullptr, *n = nullptr;
    alignas(64) std::uint32_t index[kChunk];
    struct Own {
        alignas(64) T u[kChunk], v[kChunk], mu[kChunk], mv[kChunk], frac[kChunk], n[kChunk];
    } own;
    void read(const T* u_, const T* v_, const T* mu_, const T* mv_, const T* frac_,
              const T* n_) noexcept {
        u = u_;
        v = v_;
        mu = mu_;
        mv = mv_;
        frac = frac_;
        n = n_;
    }
};

// One group on vectors of d: probe i = 1..N of every lane together (a lane with N <= 1 takes
// one probe at uv itself), each probe trilinear between the group's two levels where the lane
// blends, summed in probe order and divided by N; channel c of lookup k to out[c][k] where
// out[c] is not null.
template <TexelFormat F, bool Srgb, int kCh, class D, typename T = hn::TFromD<D>>
HWY_INLINE void FilterGroup(D d, const Texture& tex, const SamplerDesc& s, int level, Group<T>& g,
                            T* const* out) {
    using V = hn::Vec<D>;
    const std::size_t N = hn::Lanes(d);
    const std::size_t end = (g.count + N - 1) / N * N;
    if (!g.whole) {
        for (std::size_t k = g.count; k < end; ++k) { // padding: one probe at the origin
            g.index[k] = 0;
            g.own.u[k] = g.own.v[k] = g.own.mu[k] = g.own.mv[k] = g.own.frac[k] = T(0);
            g.own.n[k] = T(1);
        }
    }
    const int last = static_cast<int>(tex.levels.size()) - 1;
    const detail::LevelRef L0 = detail::levelRef(tex.levels[static_cast<std::size_t>(level)]);
    const detail::LevelRef L1 =
        detail::levelRef(tex.levels[static_cast<std::size_t>(std::min(level + 1, last))]);
    const V one = hn::Set(d, 1.0f), half = hn::Set(d, 0.5f);
    const V w0 = hn::Set(d, static_cast<T>(tex.levels[0].width));
    const V h0 = hn::Set(d, static_cast<T>(tex.levels[0].height));
    const V limit = hn::Set(d, static_cast<T>(kInRangeLimit / 2.0f));
    for (std::size_t i0 = 0; i0 < end; i0 += N) {
        const V u = hn::Load(d, g.u + i0), v = hn::Load(d, g.v + i0);
        const V mu = hn::Load(d, g.mu + i0), mv = hn::Load(d, g.mv + i0);
        const V f = hn::Load(d, g.frac + i0), n = hn::Load(d, g.n + i0);
        const V f1 = hn::Sub(one, f);
        const auto blend = hn::Gt(f, hn::Zero(d));
        const bool anyBlend = !hn::AllFalse(d, blend);
        const auto single = hn::Le(n, one);
        const V np1 = hn::Add(n, one); // n + 1, exact
        const int probes = static_cast<int>(hn::GetLane(hn::MaxOfLanes(d, n)));
        V sum[4], first[4];
        for (int c = 0; c < kCh; ++c) {
            sum[c] = hn::Zero(d);
            first[c] = hn::Zero(d);
        }
        const auto probeLoop = [&](auto inRange) {
            constexpr bool kInRange = decltype(inRange)::value;
            for (int i = 1; i <= probes; ++i) {
                // EXT_texture_filter_anisotropic example: probe i at uv + (i / (N + 1) - 1/2)
                // major.
                const V fi = hn::Set(d, static_cast<T>(i));
                const V t = hn::Sub(hn::Div(fi, np1), half);
                const V pu = hn::IfThenElse(single, u, hn::Add(u, hn::Mul(t, mu)));
                const V pv = hn::IfThenElse(single, v, hn::Add(v, hn::Mul(t, mv)));
                V c0[4];
                Bilinear<F, Srgb, kCh, kInRange>(d, L0, s, pu, pv, c0);
                if (anyBlend) {
                    V c1[4];
                    Bilinear<F, Srgb, kCh, kInRange>(d, L1, s, pu, pv, c1);
                    for (int c = 0; c < kCh; ++c) {
                        c0[c] = hn::IfThenElse(
                            blend, hn::Add(hn::Mul(c0[c], f1), hn::Mul(c1[c], f)), c0[c]);
                    }
                }
                const auto active = hn::Le(fi, n);
                for (int c = 0; c < kCh; ++c) {
                    sum[c] = hn::IfThenElse(active, hn::Add(sum[c], c0[c]), sum[c]);
                    if (i == 1) {
                        first[c] = c0[c];
                    }
                }
            }
        };
        // Every probe lies within |u| + |mu| / 2 of the lookup (|t| < 1/2), and no level is
        // wider than level 0: below 2^21 texels at level 0 (NaN and Inf fail the test) every
        // texel coordinate of every probe, x = p W - 1/2, is finite and within FloorToInt's
        // +-2^22.
        const auto near = hn::And(hn::Lt(hn::Mul(hn::Add(hn::Abs(u), hn::Abs(mu)), w0), limit),
                                  hn::Lt(hn::Mul(hn::Add(hn::Abs(v), hn::Abs(mv)), h0), limit));
        if (hn::AllTrue(d, near)) {
            probeLoop(std::true_type{});
        } else {
            probeLoop(std::false_type{});
        }
        V res[4];
        for (int c = 0; c < kCh; ++c) {
            res[c] = hn::IfThenElse(single, first[c], hn::Div(sum[c], n));
        }
        if (g.whole && i0 + N <= g.count) { // whole vectors of a whole chunk: column stores
            for (int c = 0; c < kCh; ++c) {
                if (out[c] != nullptr) {
                    hn::StoreU(res[c], d, out[c] + i0);
                }
            }
            continue;
        }
        alignas(64) T lanes[HWY_MAX_BYTES / sizeof(T)];
        for (int c = 0; c < kCh; ++c) {
            if (out[c] == nullptr) {
                continue;
            }
            hn::Store(res[c], d, lanes);
            for (std::size_t k = 0; k < N && i0 + k < g.count; ++k) {
                out[c][g.whole ? i0 + k : g.index[i0 + k]] = lanes[k];
            }
        }
    }
}

// The `count` (<= kChunk) lookups of `in`: level choice per lookup, then one FilterGroup per
// first level.
template <TexelFormat F, bool Srgb, int kCh, typename T>
void FilterChunk(const Texture& tex, const SamplerDesc& s, std::size_t count, const ChunkIn<T>& in,
                 T* const* out) {
    constexpr int kMaxLevels = 32;
    const hn::ScalableTag<T> d;
    Picks<T> picks;
    const auto pick = [&](auto tag) {
        const std::size_t N = hn::Lanes(tag);
        for (std::size_t k = 0; k < count; k += N) {
            PickLevels(tag, tex, s, in.dxu, in.dxv, in.dyu, in.dyv, k, picks);
        }
    };
    if (count <= 4) {
        pick(hn::CappedTag<T, 4>());
    } else {
        pick(d);
    }
    // Most chunks have one first level. Testing for that first keeps the histogram's
    // increments of one counter (a chain of store-to-load forwards) off the common path.
    std::uint32_t perLevel[kMaxLevels] = {};
    const std::int32_t level0 = picks.level[0];
    bool oneLevel = true;
    for (std::size_t k = 1; k < count; ++k) {
        oneLevel = oneLevel && picks.level[k] == level0;
    }
    if (oneLevel) {
        perLevel[level0] = static_cast<std::uint32_t>(count);
    } else {
        for (std::size_t k = 0; k < count; ++k) {
            ++perLevel[picks.level[k]];
        }
    }
    // A few lookups (a single sample() call) take 4-lane vectors, so that one lookup does
    // not pay for 16 lanes of gathers.
    const auto filter = [&](int level, Group<T>& g) {
        if (g.count <= 4) {
            FilterGroup<F, Srgb, kCh>(hn::CappedTag<T, 4>(), tex, s, level, g, out);
        } else {
            FilterGroup<F, Srgb, kCh>(d, tex, s, level, g, out);
        }
    };
    Group<T> g;
    for (int level = 0; level < kMaxLevels; ++level) {
        if (perLevel[level] == 0) {
            continue;
        }
        g.count = perLevel[level];
        g.whole = g.count == count;
        if (g.whole) {
            g.read(in.u, in.v, picks.mu, picks.mv, picks.frac, picks.probes);
            filter(level, g);
            return;
        }
        std::uint32_t j = 0;
        for (std::size_t k = 0; k < count; ++k) {
            if (picks.level[k] != level) {
                continue;
            }
            g.index[j] = static_cast<std::uint32_t>(k);
            g.own.u[j] = in.u[k];
            g.own.v[j] = in.v[k];
            g.own.mu[j] = picks.mu[k];
            g.own.mv[j] = picks.mv[k];
            g.own.frac[j] = picks.frac[k];
            g.own.n[j] = picks.probes[k];
            ++j;
        }
        g.read(g.own.u, g.own.v, g.own.mu, g.own.mv, g.own.frac, g.own.n);
        filter(level, g);
    }
}

// A chunk's input from columns: value times scale (skipped for 1, so that the values pass
// unchanged), zero past count up to kChunk.
template <typename T>
HWY_INLINE void ChunkFromColumns(const LookupColumnsT<T>& c, std::size_t first, std::size_t count,
                                 ChunkIn<T>& in) {
    const hn::ScalableTag<T> d;
    const std::size_t N = hn::Lanes(d);
    const bool scaled = c.scale != T(1);
    const auto copy = [&](const T* src, T* dst) {
        src += first;
        std::size_t k = 0;
        const auto m = hn::Set(d, c.scale);
        for (; k + N <= count; k += N) {
            const auto x = hn::LoadU(d, src + k);
            hn::Store(scaled ? hn::Mul(x, m) : x, d, dst + k);
        }
        for (; k < count; ++k) {
            dst[k] = scaled ? src[k] * c.scale : src[k];
        }
        for (; k < kChunk; ++k) {
            dst[k] = T(0);
        }
    };
    copy(c.u, in.u);
    copy(c.v, in.v);
    copy(c.dudx, in.dxu);
    copy(c.dvdx, in.dxv);
    copy(c.dudy, in.dyu);
    copy(c.dvdy, in.dyv);
}

template <TexelFormat F, bool Srgb, int kCh, typename T>
void FilteredColumns(const Texture& tex, const SamplerDesc& s, std::size_t n,
                     const LookupColumnsT<T>& c, T* const* out) {
    ChunkIn<T> in;
    for (std::size_t first = 0; first < n; first += kChunk) {
        const std::size_t count = std::min(kChunk, n - first);
        ChunkFromColumns(c, first, count, in);
        T* const at[4] = {out[0] ? out[0] + first : nullptr, out[1] ? out[1] + first : nullptr,
                          out[2] ? out[2] + first : nullptr,
                          kCh == 4 && out[3] ? out[3] + first : nullptr};
        FilterChunk<F, Srgb, kCh>(tex, s, count, in, at);
    }
}

template <TexelFormat F, bool Srgb, typename T>
void FilteredChannels(const Texture& tex, const SamplerDesc& s, std::size_t n,
                      const LookupColumnsT<T>& c, T* const* out, int channels) {
    if (channels == 3) {
        FilteredColumns<F, Srgb, 3>(tex, s, n, c, out);
    } else {
        FilteredColumns<F, Srgb, 4>(tex, s, n, c, out);
    }
}

// Bilinear and Trilinear lookups of a texture with at least one non-empty level; channels 3
// leaves the fourth channel unfiltered (out[3] untouched), any other value filters all four.
template <typename T>
void FilteredLookups(const Texture& tex, const SamplerDesc& s, std::size_t n,
                     const LookupColumnsT<T>& c, T* const* out, int channels) {
    const bool srgb = tex.colorSpace == ColorSpace::SRGB;
    switch (tex.format) {
    case TexelFormat::R8:
        return srgb ? FilteredChannels<TexelFormat::R8, true>(tex, s, n, c, out, channels)
                    : FilteredChannels<TexelFormat::R8, false>(tex, s, n, c, out, channels);
    case TexelFormat::RGBA8:
        return srgb ? FilteredChannels<TexelFormat::RGBA8, true>(tex, s, n, c, out, channels)
                    : FilteredChannels<TexelFormat::RGBA8, false>(tex, s, n, c, out, channels);
    case TexelFormat::RGBA16:
        return FilteredChannels<TexelFormat::RGBA16, false>(tex, s, n, c, out, channels);
    case TexelFormat::RGBA32F:
        return FilteredChannels<TexelFormat::RGBA32F, false>(tex, s, n, c, out, channels);
    }
}

} // namespace

void SampleFiltered(const Texture& tex, const SamplerDesc& s, std::size_t n, const LookupColumns& c,
                    float* const* out, int channels) {
    FilteredLookups(tex, s, n, c, out, channels);
}
// The same lookups with every weight, coordinate and sum in double (the texels stay float).
void SampleFilteredDouble(const Texture& tex, const SamplerDesc& s, std::size_t n,
                          const LookupColumnsT<double>& c, double* const* out, int channels) {
    FilteredLookups(tex, s, n, c, out, channels);
}

} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sandref {

HWY_EXPORT(SampleFiltered);
HWY_EXPORT(SampleFilteredDouble);

namespace {

bool empty(const Texture& tex) noexcept {
    return tex.levels.empty() || tex.levels[0].width <= 0 || tex.levels[0].height <= 0;
}

const std::uint8_t* texelAt(const detail::LevelRef& L, int i, int j, TexelFormat f) noexcept {
    const std::size_t idx =
        static_cast<std::size_t>(j) * static_cast<std::size_t>(L.w) + static_cast<std::size_t>(i);
    return L.data + idx * static_cast<std::size_t>(bytesPerTexel(f));
}

// Nearest (raster spec §4.7: i = floor(u W), wrapped) and nearest-lod0 (spec §9.4:
// i = min(floor((u - floor(u)) W), W - 1), in float32, or in double for the double
// pipeline): one texel, no filtering.
template <typename T>
Vec4T<T> sampleNearest(const Texture& tex, const SamplerDesc& s, Vec2T<T> uv) noexcept {
    const detail::LevelRef L = detail::levelRef(tex.levels[0]);
    const T fw = static_cast<T>(L.fw), fh = static_cast<T>(L.fh);
    int i = 0, j = 0;
    if (s.filter == Filter::Nearest) {
        i = detail::wrapIndex(detail::floorToInt(uv.x * fw), L.w, L.pow2W, s.wrapU);
        j = detail::wrapIndex(detail::floorToInt(uv.y * fh), L.h, L.pow2H, s.wrapV);
    } else {
        const T fu = uv.x - std::floor(uv.x); // std::floor: exact for any |u|
        const T fv = uv.y - std::floor(uv.y);
        i = std::clamp(detail::floorToInt(fu * fw), 0, L.w - 1);
        j = std::clamp(detail::floorToInt(fv * fh), 0, L.h - 1);
    }
    return Vec4T<T>(detail::decodeTexel(tex.format, tex.colorSpace, texelAt(L, i, j, tex.format)));
}

// Filtered lookups (Bilinear, Trilinear) on the dispatched target.
template <typename T>
void filtered(const Texture& tex, const SamplerDesc& s, std::size_t n, const LookupColumnsT<T>& c,
              T* const* out, int channels) noexcept {
    if constexpr (std::is_same_v<T, float>) {
        HWY_DYNAMIC_DISPATCH(SampleFiltered)(tex, s, n, c, out, channels);
    } else {
        HWY_DYNAMIC_DISPATCH(SampleFilteredDouble)(tex, s, n, c, out, channels);
    }
}

// What a texture without texels returns: 0, with alpha 1 where four channels are asked for.
template <typename T>
Vec4T<T> noTexels(int channels) noexcept {
    return channels == 3 ? Vec4T<T>(T(0)) : Vec4T<T>(T(0), T(0), T(0), T(1));
}

// Lookups as columns, every filter: the one definition of what each filter mode does with a
// lookup (the pair form below converts to it).
template <typename T>
void sampleColumnsT(const Texture& tex, const SamplerDesc& s, std::size_t n,
                    const LookupColumnsT<T>& c, T* const* out, int channels) noexcept {
    const int used = channels == 3 ? 3 : 4;
    const auto put = [&](std::size_t k, const Vec4T<T>& r) {
        for (int ch = 0; ch < used; ++ch) {
            if (out[ch] != nullptr) {
                out[ch][k] = r[ch];
            }
        }
    };
    if (empty(tex)) {
        for (std::size_t k = 0; k < n; ++k) {
            put(k, noTexels<T>(channels));
        }
        return;
    }
    switch (s.filter) {
    case Filter::Nearest:
    case Filter::NearestLod0: {
        const bool scaled = c.scale != T(1);
        for (std::size_t k = 0; k < n; ++k) {
            const Vec2T<T> uv(c.u[k], c.v[k]);
            put(k, sampleNearest(tex, s, scaled ? uv * c.scale : uv));
        }
        return;
    }
    case Filter::Bilinear:
    case Filter::Trilinear: filtered(tex, s, n, c, out, channels); return;
    }
}

// Lookups given as Vec2 pairs, results as Vec4 (w 0 when channels is 3), through the column
// form 64 lookups at a time.
template <typename T>
void sampleChannels(const Texture& tex, const SamplerDesc& s, std::size_t n, const Vec2T<T>* uv,
                    const Vec2T<T>* duvdx, const Vec2T<T>* duvdy, Vec4T<T>* out,
                    int channels) noexcept {
    constexpr std::size_t kStep = 64;
    for (std::size_t first = 0; first < n; first += kStep) {
        const std::size_t m = std::min(kStep, n - first);
        T u[kStep], v[kStep], dxu[kStep], dxv[kStep], dyu[kStep], dyv[kStep];
        T r[4][kStep];
        for (std::size_t k = 0; k < m; ++k) {
            u[k] = uv[first + k].x;
            v[k] = uv[first + k].y;
            dxu[k] = duvdx[first + k].x;
            dxv[k] = duvdx[first + k].y;
            dyu[k] = duvdy[first + k].x;
            dyv[k] = duvdy[first + k].y;
        }
        const LookupColumnsT<T> c{u, v, dxu, dxv, dyu, dyv, T(1)};
        T* const cols[4] = {r[0], r[1], r[2], channels == 3 ? nullptr : r[3]};
        sampleColumnsT(tex, s, m, c, cols, channels);
        for (std::size_t k = 0; k < m; ++k) {
            out[first + k] = Vec4T<T>(r[0][k], r[1][k], r[2][k], channels == 3 ? T(0) : r[3][k]);
        }
    }
}

} // namespace

LodInfo computeLod(const Texture& tex, const SamplerDesc& s, Vec2 duvdx, Vec2 duvdy) noexcept {
    LodInfo info;
    if (tex.levels.empty()) {
        return info;
    }
    // One lane of the vector code the filtering uses (static target).
    namespace hn = hwy::HWY_NAMESPACE;
    using D1 = hn::CappedTag<float, 1>;
    const D1 d;
    const HWY_NAMESPACE::LodL<D1> l =
        HWY_NAMESPACE::ComputeLodL(d, tex, s, hn::Set(d, duvdx.x), hn::Set(d, duvdx.y),
                                   hn::Set(d, duvdy.x), hn::Set(d, duvdy.y));
    info.rhoMax = hn::GetLane(l.rhoMax);
    info.rhoMin = hn::GetLane(l.rhoMin);
    info.probes = static_cast<int>(hn::GetLane(l.probes));
    info.lambda = hn::GetLane(l.lambda);
    info.majorAxis = Vec2(hn::GetLane(l.majorU), hn::GetLane(l.majorV));
    return info;
}

Vec4 sample(const Texture& tex, const SamplerDesc& s, Vec2 uv, Vec2 duvdx, Vec2 duvdy) noexcept {
    Vec4 r;
    sampleChannels(tex, s, 1, &uv, &duvdx, &duvdy, &r, 4);
    return r;
}

Vec3 sampleRgb(const Texture& tex, const SamplerDesc& s, Vec2 uv, Vec2 duvdx, Vec2 duvdy) noexcept {
    Vec4 r;
    sampleChannels(tex, s, 1, &uv, &duvdx, &duvdy, &r, 3);
    return Vec3(r.x, r.y, r.z);
}

void sampleBatch(const Texture& tex, const SamplerDesc& s, std::size_t n, const Vec2* uv,
                 const Vec2* duvdx, const Vec2* duvdy, Vec4* out) noexcept {
    sampleChannels(tex, s, n, uv, duvdx, duvdy, out, 4);
}

void sampleRgbBatch(const Texture& tex, const SamplerDesc& s, std::size_t n, const Vec2* uv,
                    const Vec2* duvdx, const Vec2* duvdy, Vec4* out) noexcept {
    sampleChannels(tex, s, n, uv, duvdx, duvdy, out, 3);
}

void sampleBatch(const Texture& tex, const SamplerDesc& s, std::size_t n, const DVec2* uv,
                 const DVec2* duvdx, const DVec2* duvdy, DVec4* out) noexcept {
    sampleChannels(tex, s, n, uv, duvdx, duvdy, out, 4);
}

void sampleRgbBatch(const Texture& tex, const SamplerDesc& s, std::size_t n, const DVec2* uv,
                    const DVec2* duvdx, const DVec2* duvdy, DVec4* out) noexcept {
    sampleChannels(tex, s, n, uv, duvdx, duvdy, out, 3);
}

void sampleColumns(const Texture& tex, const SamplerDesc& s, std::size_t n, const LookupColumns& in,
                   float* const out[4], int channels) noexcept {
    sampleColumnsT(tex, s, n, in, out, channels);
}

void sampleColumns(const Texture& tex, const SamplerDesc& s, std::size_t n,
                   const LookupColumnsT<double>& in, double* const out[4], int channels) noexcept {
    sampleColumnsT(tex, s, n, in, out, channels);
}

} // namespace sandref
#endif
