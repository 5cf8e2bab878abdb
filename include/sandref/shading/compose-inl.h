// The per-pixel Compose and Copy terms of spec §11, written once on Highway vectors (float, and
// double lanes for the double pipeline's post)
// (one pixel per lane, the three channels in three vectors) and compiled for every SIMD target;
// the float functions of shading/compose.h are this code at one lane, so the image pass, the
// probe and the tests compute the same bits. Only IEEE add, subtract, multiply, divide, floor,
// comparisons and selects are used, each in the order the spec states the formula and never
// fused (docs/performance.md, "Post (SIMD)"). The branches of the HSV round trip are masks.
//
// A per-target header: include it after <hwy/highway.h> (or foreach_target.h) inside the
// translation unit that instantiates it; its guard toggles with HWY_TARGET_TOGGLE.
#if defined(SANDREF_SHADING_COMPOSE_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SANDREF_SHADING_COMPOSE_INL_H_
#undef SANDREF_SHADING_COMPOSE_INL_H_
#else
#define SANDREF_SHADING_COMPOSE_INL_H_
#endif

#include <cmath>
#include <cstddef>

#include <hwy/highway.h>

#include "sandref/core/exp2log2-inl.h"
#include "sandref/core/lanes-inl.h"
#include "sandref/shading/compose_params.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Three channels of N pixels.
template <class V>
struct Rgb {
    V r, g, b;
};

// sat(x) of core/math.h on vectors: x > 0 ? (x < 1 ? x : 1) : 0 (NaN gives 0).
template <class D, class V = hn::VFromD<D>>
HWY_INLINE V Sat(D d, V x) {
    const V one = hn::Set(d, hn::TFromD<D>(1));
    return hn::IfThenElseZero(hn::Gt(x, hn::Zero(d)), hn::IfThenElse(hn::Lt(x, one), x, one));
}

// std::max(a, b) and std::min(a, b) as the C++ library defines them ((a < b) ? b : a and
// (b < a) ? b : a), for NaN and signed zeros too (the instructions' max and min differ there).
template <class V>
HWY_INLINE V StdMax(V a, V b) {
    return hn::IfThenElse(hn::Lt(a, b), b, a);
}
template <class V>
HWY_INLINE V StdMin(V a, V b) {
    return hn::IfThenElse(hn::Lt(b, a), b, a);
}

// e^x: for float as shading/common.h's expT, exp2(x log2 e) with sandref's exp2; for double
// (the double pipeline) the C library's exp per lane.
template <class D, class V = hn::VFromD<D>>
HWY_INLINE V ExpT(D d, V x) {
    if constexpr (sizeof(hn::TFromD<D>) == 4) {
        return Exp2(d, hn::Mul(x, hn::Set(d, 1.44269504088896341f)));
    } else {
        return MapLanes(
            d, [](double v) { return std::exp(v); }, x);
    }
}

// c1 = 1 - exp(-Ex * c) per channel.
template <class D, class V = hn::VFromD<D>>
HWY_INLINE V ToneMap(D d, V c, V exposure) {
    return hn::Sub(hn::Set(d, hn::TFromD<D>(1)), ExpT(d, hn::Neg(hn::Mul(exposure, c))));
}

// c2 = sat((c1 - 0.5) K + 0.5) per channel.
template <class D, class V = hn::VFromD<D>>
HWY_INLINE V Contrast(D d, V c, V k) {
    const V h = hn::Set(d, hn::TFromD<D>(0.5));
    return Sat(d, hn::Add(hn::Mul(hn::Sub(c, h), k), h));
}

// Hexcone RGB -> HSV: v = max, s = (max - min) / (v + 1e-10), h in [0, 1) from the sector of
// the largest channel (red before green before blue on ties); grey (max - min <= 0) has h = 0.
template <class D, class V = hn::VFromD<D>>
HWY_INLINE Rgb<V> RgbToHsv(D d, const Rgb<V>& c) {
    const V zero = hn::Zero(d);
    const V one = hn::Set(d, hn::TFromD<D>(1));
    const V mx = StdMax(c.r, StdMax(c.g, c.b));
    const V mn = StdMin(c.r, StdMin(c.g, c.b));
    const V dd = hn::Sub(mx, mn);
    const V s = hn::Div(dd, hn::Add(mx, hn::Set(d, static_cast<hn::TFromD<D>>(1e-10))));
    // The numerator and offset of the largest channel's sector, then one division (a grey
    // lane's 0/0 is never picked). Red's sector adds no offset: x + 0 would turn -0 into +0.
    const auto isR = hn::Eq(mx, c.r);
    const auto isG = hn::AndNot(isR, hn::Eq(mx, c.g));
    const V num = hn::IfThenElse(isR, hn::Sub(c.g, c.b),
                                 hn::IfThenElse(isG, hn::Sub(c.b, c.r), hn::Sub(c.r, c.g)));
    const V q = hn::Div(num, dd);
    V h = hn::IfThenElse(isR, q,
                         hn::Add(q, hn::IfThenElse(isG, hn::Set(d, hn::TFromD<D>(2)),
                                                   hn::Set(d, hn::TFromD<D>(4)))));
    h = hn::Div(h, hn::Set(d, hn::TFromD<D>(6)));
    h = hn::IfThenElse(hn::Lt(h, zero), hn::Add(h, one), h);
    h = hn::IfThenElse(hn::Ge(h, one), zero, h); // h + 1 can round up to exactly 1: hue 0
    h = hn::IfThenElseZero(hn::Gt(dd, zero), h);
    return Rgb<V>{h, s, mx};
}

// Hexcone HSV -> RGB: sector i = floor(6h) mod 6 (6h = 6 is sector 0 again), f = 6h - floor(6h).
// The sector is computed in float, exact for |6h| < 2^22.
template <class D, class V = hn::VFromD<D>>
HWY_INLINE Rgb<V> HsvToRgb(D d, const Rgb<V>& hsv) {
    const V one = hn::Set(d, hn::TFromD<D>(1));
    const V six = hn::Set(d, hn::TFromD<D>(6));
    const V h6 = hn::Mul(hsv.r, six);
    const V i = hn::Floor(h6);
    const V f = hn::Sub(h6, i);
    const V s = hsv.g;
    const V v = hsv.b;
    const V p = hn::Mul(v, hn::Sub(one, s));
    const V q = hn::Mul(v, hn::Sub(one, hn::Mul(s, f)));
    const V t = hn::Mul(v, hn::Sub(one, hn::Mul(s, hn::Sub(one, f))));
    // sector = i mod 6 in [0, 6) (the C++ remainder, plus 6 when negative): i - 6 floor(i / 6),
    // with i / 6 estimated by a product and the remainder brought back into [0, 6) (exact for
    // |i| < 2^22).
    V sector = hn::Sub(
        i, hn::Mul(hn::Floor(hn::Mul(i, hn::Set(d, hn::TFromD<D>(1) / hn::TFromD<D>(6)))), six));
    sector = hn::IfThenElse(hn::Ge(sector, six), hn::Sub(sector, six), sector);
    sector = hn::IfThenElse(hn::Lt(sector, hn::Zero(d)), hn::Add(sector, six), sector);
    const auto s0 = hn::Eq(sector, hn::Zero(d));
    const auto s1 = hn::Eq(sector, one);
    const auto s2 = hn::Eq(sector, hn::Set(d, hn::TFromD<D>(2)));
    const auto s3 = hn::Eq(sector, hn::Set(d, hn::TFromD<D>(3)));
    const auto s4 = hn::Eq(sector, hn::Set(d, hn::TFromD<D>(4)));
    // Sector: 0 (v,t,p) 1 (q,v,p) 2 (p,v,t) 3 (p,q,v) 4 (t,p,v) otherwise (v,p,q).
    const V r = hn::IfThenElse(s1, q, hn::IfThenElse(hn::Or(s2, s3), p, hn::IfThenElse(s4, t, v)));
    const V g = hn::IfThenElse(s0, t, hn::IfThenElse(hn::Or(s1, s2), v, hn::IfThenElse(s3, q, p)));
    const V b = hn::IfThenElse(hn::Or(s0, s1), p,
                               hn::IfThenElse(s2, t, hn::IfThenElse(hn::Or(s3, s4), v, q)));
    return Rgb<V>{r, g, b};
}

// c3 = HSV^-1(fract(h + dh + 1), s, v).
template <class D, class V = hn::VFromD<D>>
HWY_INLINE Rgb<V> HueShift(D d, const Rgb<V>& c, V dh) {
    Rgb<V> hsv = RgbToHsv(d, c);
    const V x = hn::Add(hn::Add(hsv.r, dh), hn::Set(d, hn::TFromD<D>(1)));
    hsv.r = hn::Sub(x, hn::Floor(x));
    return HsvToRgb(d, hsv);
}

// Y = 0.2126 r + 0.7152 g + 0.0722 b, summed left to right.
template <class D, class V = hn::VFromD<D>>
HWY_INLINE V Luminance709(D d, const Rgb<V>& c) {
    return hn::Add(hn::Add(hn::Mul(hn::Set(d, static_cast<hn::TFromD<D>>(0.2126)), c.r),
                           hn::Mul(hn::Set(d, static_cast<hn::TFromD<D>>(0.7152)), c.g)),
                   hn::Mul(hn::Set(d, static_cast<hn::TFromD<D>>(0.0722)), c.b));
}

// One channel of c4 = sat((c3 - Y) Sat + Y).
template <class D, class V = hn::VFromD<D>>
HWY_INLINE V SaturateChannel(D d, V x, V y, V saturation) {
    return Sat(d, hn::Add(hn::Mul(hn::Sub(x, y), saturation), y));
}

// c4 = sat((c3 - Y) Sat + Y) per channel.
template <class D, class V = hn::VFromD<D>>
HWY_INLINE Rgb<V> Saturation(D d, const Rgb<V>& c, V saturation) {
    const V y = Luminance709(d, c);
    return Rgb<V>{SaturateChannel(d, c.r, y, saturation), SaturateChannel(d, c.g, y, saturation),
                  SaturateChannel(d, c.b, y, saturation)};
}

// The Compose parameters broadcast to every lane.
template <class D, class V = hn::VFromD<D>>
struct ComposeConsts {
    V exposure, contrast, hueShift, saturation, fr, fg, fb;
    ComposeConsts(D d, const ComposeParams& p)
        : exposure(hn::Set(d, static_cast<hn::TFromD<D>>(p.exposure))),
          contrast(hn::Set(d, static_cast<hn::TFromD<D>>(p.contrast))),
          hueShift(hn::Set(d, static_cast<hn::TFromD<D>>(p.hueShift))),
          saturation(hn::Set(d, static_cast<hn::TFromD<D>>(p.saturation))),
          fr(hn::Set(d, static_cast<hn::TFromD<D>>(p.filter.x))),
          fg(hn::Set(d, static_cast<hn::TFromD<D>>(p.filter.y))),
          fb(hn::Set(d, static_cast<hn::TFromD<D>>(p.filter.z))) {}
};

// Every intermediate of the chain, for the probe (shading/compose.h, ComposeTrace).
template <class V>
struct ComposeSteps {
    Rgb<V> c1, c2, hsv, c3;
    V Y;
    Rgb<V> c4;
};

// The Compose chain c -> c5 (bloom already added); `steps` (may be null) records the
// intermediates.
template <class D, class V = hn::VFromD<D>>
HWY_INLINE Rgb<V> ComposePixel(D d, const ComposeConsts<D>& k, const Rgb<V>& c,
                               ComposeSteps<V>* steps = nullptr) {
    const Rgb<V> c1{ToneMap(d, c.r, k.exposure), ToneMap(d, c.g, k.exposure),
                    ToneMap(d, c.b, k.exposure)};
    const Rgb<V> c2{Contrast(d, c1.r, k.contrast), Contrast(d, c1.g, k.contrast),
                    Contrast(d, c1.b, k.contrast)};
    const Rgb<V> c3 = HueShift(d, c2, k.hueShift);
    const Rgb<V> c4 = Saturation(d, c3, k.saturation);
    if (steps != nullptr) {
        steps->c1 = c1;
        steps->c2 = c2;
        steps->hsv = RgbToHsv(d, c2);
        steps->c3 = c3;
        steps->Y = Luminance709(d, c3);
        steps->c4 = c4;
    }
    return Rgb<V>{hn::Mul(c4.r, k.fr), hn::Mul(c4.g, k.fg), hn::Mul(c4.b, k.fb)};
}

// The Copy pass: sat per channel.
template <class D, class V = hn::VFromD<D>>
HWY_INLINE Rgb<V> CopyPixel(D d, const Rgb<V>& c) {
    return Rgb<V>{Sat(d, c.r), Sat(d, c.g), Sat(d, c.b)};
}

} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#endif
