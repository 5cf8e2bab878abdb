// Post-processing (spec §11): the per-pixel Compose steps in the order of the ITU
// course framework's PostFX exercise (bloom, exposure tone map, contrast, hue shift, saturation,
// colour filter) and the Copy pass used when post-processing is off, as pure per-pixel terms.
// The image-level pass (bloom blur, the loop over pixels) is passes/post.h. Outputs are
// display-referred linear values; the sRGB encode is a separate step (core/srgb.h).
//
// Each term is defined once, on SIMD vectors (shading/compose-inl.h); the functions below run
// that code at one lane (src/shading/compose.cpp), in float, so they return the bits the image
// pass computes on every SIMD target, and in double, the double pipeline's post at one lane.
#pragma once

#include "sandref/core/types.h"
#include "sandref/shading/compose_params.h"

namespace sandref {

template <typename T>
struct ComposeTrace;

// The terms of spec §11 for T = float and double: one lane of shading/compose-inl.h
// (src/shading/compose.cpp instantiates both). In order: c1 = 1 - exp(-Ex c) per channel
// (exposure tone map); c2 = clamp((c1 - 0.5) K + 0.5, 0, 1) (contrast; the clamp keeps the HSV
// step in its domain); hexcone RGB -> HSV (v = max, s = (max - min) / (v + 1e-10), h in [0, 1)
// from the sector of the largest channel) and back (sector floor(6h)); c3 = HSV^-1(fract(h +
// dh + 1), s, v) (hue shift); Y = 0.2126 r + 0.7152 g + 0.0722 b (Rec. 709); c4 = clamp((c3 -
// Y) Sat + Y, 0, 1) (saturation); c5 = c4 * filter; Copy: clamp(c, 0, 1).
template <typename T>
[[nodiscard]] Vec3T<T> toneMap(const Vec3T<T>& c, T exposure) noexcept;
template <typename T>
[[nodiscard]] Vec3T<T> applyContrast(const Vec3T<T>& c, T k) noexcept;
template <typename T>
[[nodiscard]] Vec3T<T> rgbToHsv(const Vec3T<T>& c) noexcept;
template <typename T>
[[nodiscard]] Vec3T<T> hsvToRgb(const Vec3T<T>& hsv) noexcept;
template <typename T>
[[nodiscard]] Vec3T<T> hueShift(const Vec3T<T>& c, T dh) noexcept;
template <typename T>
[[nodiscard]] T luminance709(const Vec3T<T>& c) noexcept;
template <typename T>
[[nodiscard]] Vec3T<T> applySaturation(const Vec3T<T>& c, T saturation) noexcept;
// The per-pixel Compose chain c -> c5 (bloom is added by the caller beforehand).
template <typename T>
[[nodiscard]] Vec3T<T> composePixel(const Vec3T<T>& c, const ComposeParams& p,
                                    ComposeTrace<T>* trace = nullptr) noexcept;
// The Copy pass (spec §11): clamp(c, 0, 1), to be followed by the sRGB encode (sat: NaN -> 0
// keeps the 8-bit encode defined).
template <typename T>
[[nodiscard]] Vec3T<T> copyPixel(const Vec3T<T>& c) noexcept;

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

// Bloom source: max(c - threshold, 0) per channel (a soft bright pass, continuous in c).
template <typename T>
[[nodiscard]] inline T bloomBrightPass(T c, T threshold) noexcept {
    return c > threshold ? c - threshold : T(0);
}

} // namespace sandref
