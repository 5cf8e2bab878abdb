// Post-processing (spec §11): the per-pixel Compose steps in the order of the ITU
// course framework's PostFX exercise (bloom, exposure tone map, contrast, hue shift, saturation,
// colour filter) and the Copy pass used when post-processing is off, as pure per-pixel terms.
// The image-level pass (bloom blur, the loop over pixels) is passes/post.h. Outputs are
// display-referred linear values; the sRGB encode is a separate step (core/srgb.h).
//
// For float, each term is defined once, on SIMD vectors (shading/compose-inl.h); the float
// functions below run that code at one lane (src/shading/compose.cpp), so they return the bits
// the image pass computes on every SIMD target. The templates here are the double versions
// (T = double only), for the tests that check the spec's values at higher precision.
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <vector>

#include "sandref/core/math.h"
#include "sandref/core/types.h"
#include "sandref/shading/common.h"
#include "sandref/shading/compose_params.h"

namespace sandref {

// The scalar templates are for double; float goes through the vector code (see above).
template <typename T>
concept ComposeDouble = std::same_as<T, double>;

template <typename T>
struct ComposeTrace;

// The float terms: one lane of shading/compose-inl.h.
[[nodiscard]] Vec3 toneMap(const Vec3& c, float exposure) noexcept;
[[nodiscard]] Vec3 applyContrast(const Vec3& c, float k) noexcept;
[[nodiscard]] Vec3 rgbToHsv(const Vec3& c) noexcept;
[[nodiscard]] Vec3 hsvToRgb(const Vec3& hsv) noexcept;
[[nodiscard]] Vec3 hueShift(const Vec3& c, float dh) noexcept;
[[nodiscard]] float luminance709(const Vec3& c) noexcept;
[[nodiscard]] Vec3 applySaturation(const Vec3& c, float saturation) noexcept;
[[nodiscard]] Vec3 composePixel(const Vec3& c, const ComposeParams& p,
                                ComposeTrace<float>* trace = nullptr) noexcept;
[[nodiscard]] Vec3 copyPixel(const Vec3& c) noexcept;

// c1 = 1 - exp(-Ex * c) per channel (spec §11, exposure tone map).
template <ComposeDouble T>
[[nodiscard]] inline Vec3T<T> toneMap(const Vec3T<T>& c, T exposure) noexcept {
    return Vec3T<T>(T(1) - expT(-(exposure * c.x)), T(1) - expT(-(exposure * c.y)),
                    T(1) - expT(-(exposure * c.z)));
}

// c2 = clamp((c1 - 0.5) K + 0.5, 0, 1) (spec §11); the clamp keeps the HSV step in its domain.
template <ComposeDouble T>
[[nodiscard]] constexpr Vec3T<T> applyContrast(const Vec3T<T>& c, T k) noexcept {
    const T h = T(0.5);
    return Vec3T<T>(sat((c.x - h) * k + h), sat((c.y - h) * k + h), sat((c.z - h) * k + h));
}

// Small constant of spec §11 in s = (max - min) / (v + 1e-10): avoids 0/0 for black.
template <typename T>
inline constexpr T kHsvEps = T(1e-10);

// Hexcone RGB -> HSV (spec §11): v = max, s = (max - min)/(v + 1e-10), h in [0, 1).
// Hue: sector of the largest channel, (difference of the other two) / (max - min), over 6.
template <ComposeDouble T>
[[nodiscard]] inline Vec3T<T> rgbToHsv(const Vec3T<T>& c) noexcept {
    const T mx = std::max(c.x, std::max(c.y, c.z));
    const T mn = std::min(c.x, std::min(c.y, c.z));
    const T d = mx - mn;
    const T s = d / (mx + kHsvEps<T>);
    T h = T(0); // grey: hue undefined, 0 by convention
    if (d > T(0)) {
        if (mx == c.x) {
            h = (c.y - c.z) / d;
        } else if (mx == c.y) {
            h = (c.z - c.x) / d + T(2);
        } else {
            h = (c.x - c.y) / d + T(4);
        }
        h = h / T(6);
        if (h < T(0)) {
            h += T(1);
        }
        if (h >= T(1)) {
            h = T(0); // h + 1 can round up to exactly 1, which is hue 0
        }
    }
    return Vec3T<T>(h, s, mx);
}

// Hexcone HSV -> RGB (spec §11): sector i = floor(6h), fraction f = 6h - i.
template <ComposeDouble T>
[[nodiscard]] inline Vec3T<T> hsvToRgb(const Vec3T<T>& hsv) noexcept {
    const T h6 = hsv.x * T(6);
    const T i = std::floor(h6);
    const T f = h6 - i;
    const T s = hsv.y;
    const T v = hsv.z;
    const T p = v * (T(1) - s);
    const T q = v * (T(1) - s * f);
    const T t = v * (T(1) - s * (T(1) - f));
    int sector = static_cast<int>(i) % 6; // 6h rounding to 6 is sector 0 again
    if (sector < 0) {
        sector += 6; // only for h < 0, which the compose step never passes
    }
    switch (sector) {
    case 0: return Vec3T<T>(v, t, p);
    case 1: return Vec3T<T>(q, v, p);
    case 2: return Vec3T<T>(p, v, t);
    case 3: return Vec3T<T>(p, q, v);
    case 4: return Vec3T<T>(t, p, v);
    default: return Vec3T<T>(v, p, q);
    }
}

// c3 = HSV^-1(fract(h + dh + 1), s, v) (spec §11). The +1 keeps the argument of fract positive
// for dh in [-1, 1].
template <ComposeDouble T>
[[nodiscard]] inline Vec3T<T> hueShift(const Vec3T<T>& c, T dh) noexcept {
    Vec3T<T> hsv = rgbToHsv(c);
    const T x = hsv.x + dh + T(1);
    hsv.x = x - std::floor(x);
    return hsvToRgb(hsv);
}

// Rec. 709 luminance Y = 0.2126 r + 0.7152 g + 0.0722 b (spec §11).
template <ComposeDouble T>
[[nodiscard]] constexpr T luminance709(const Vec3T<T>& c) noexcept {
    return T(0.2126) * c.x + T(0.7152) * c.y + T(0.0722) * c.z;
}

// c4 = clamp((c3 - Y) Sat + Y, 0, 1) (spec §11); Sat > 1 can push channels out of [0, 1].
template <ComposeDouble T>
[[nodiscard]] constexpr Vec3T<T> applySaturation(const Vec3T<T>& c, T saturation) noexcept {
    const T y = luminance709(c);
    return Vec3T<T>(sat((c.x - y) * saturation + y), sat((c.y - y) * saturation + y),
                    sat((c.z - y) * saturation + y));
}

// Every intermediate value of one composed pixel, for `sandref probe`.
template <typename T>
struct ComposeTrace {
    bool compose = true;  // false: the Copy pass ran (c1..c4 stay 0, c5 = clamp(c, 0, 1))
    Vec3T<T> cIn{T(0)};   // accumulation-buffer value
    Vec3T<T> bloom{T(0)}; // strength * blurred bright pass (0 without bloom)
    Vec3T<T> c{T(0)};     // cIn + bloom
    Vec3T<T> c1{T(0)};    // tone mapped
    Vec3T<T> c2{T(0)};    // contrast
    Vec3T<T> hsv{T(0)};   // HSV(c2)
    Vec3T<T> c3{T(0)};    // hue shifted
    T Y = T(0);           // luminance of c3
    Vec3T<T> c4{T(0)};    // saturation
    Vec3T<T> c5{T(0)};    // colour filter: the display-referred linear output
};

// The per-pixel Compose chain c -> c5 of spec §11 (bloom is added by the caller beforehand).
template <ComposeDouble T>
[[nodiscard]] inline Vec3T<T> composePixel(const Vec3T<T>& c, const ComposeParams& p,
                                           ComposeTrace<T>* trace = nullptr) noexcept {
    const Vec3T<T> c1 = toneMap(c, T(p.exposure));
    const Vec3T<T> c2 = applyContrast(c1, T(p.contrast));
    const Vec3T<T> c3 = hueShift(c2, T(p.hueShift));
    const Vec3T<T> c4 = applySaturation(c3, T(p.saturation));
    const Vec3T<T> c5 = c4 * Vec3T<T>(p.filter);
    if (trace != nullptr) {
        trace->compose = true;
        trace->c = c;
        trace->c1 = c1;
        trace->c2 = c2;
        trace->hsv = rgbToHsv(c2);
        trace->c3 = c3;
        trace->Y = luminance709(c3);
        trace->c4 = c4;
        trace->c5 = c5;
    }
    return c5;
}

// The Copy pass (spec §11): clamp(c, 0, 1), to be followed by the sRGB encode (sat: NaN -> 0
// keeps the 8-bit encode defined).
template <ComposeDouble T>
[[nodiscard]] constexpr Vec3T<T> copyPixel(const Vec3T<T>& c) noexcept {
    return sat(c);
}

// Bloom source: max(c - threshold, 0) per channel (a soft bright pass, continuous in c).
[[nodiscard]] inline Vec3 bloomBrightPass(const Vec3& c, float threshold) noexcept {
    return Vec3(c.x > threshold ? c.x - threshold : 0.0f, c.y > threshold ? c.y - threshold : 0.0f,
                c.z > threshold ? c.z - threshold : 0.0f);
}

} // namespace sandref
