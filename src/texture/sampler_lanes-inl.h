// The sampler's per-lane pieces (src/texture/sampler.cpp and its per-format kernels): index
// conversion and floor, weight quantisation, wrap modes, texel fetch and decode, one bilinear
// probe, and the footprint analysis (ComputeLod, of which computeLod is one lane). Each is
// written once on Highway vectors and performs the float operations of the one-probe formulas
// of docs/textures.md in their order (no fused multiply-add).
//
// A per-target header: include it after <hwy/highway.h> (or foreach_target.h) inside the
// translation unit that instantiates it; its guard toggles with HWY_TARGET_TOGGLE.
#if defined(SANDREF_TEXTURE_SAMPLER_LANES_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SANDREF_TEXTURE_SAMPLER_LANES_INL_H_
#undef SANDREF_TEXTURE_SAMPLER_LANES_INL_H_
#else
#define SANDREF_TEXTURE_SAMPLER_LANES_INL_H_
#endif

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include <hwy/highway.h>

#include "sampler_common.h"
#include "sandref/core/exp2log2-inl.h"
#include "sandref/core/lanes-inl.h"
#include "sandref/core/srgb.h"
#include "sandref/texture/params.h"
#include "sandref/texture/texture.h"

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
HWY_INLINE LodL<D> ComputeLod(D d, const Texture& tex, const SamplerDesc& s, V dxu, V dxv, V dyu,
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

} // namespace
} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#endif // include guard
