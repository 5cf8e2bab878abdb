// sRGB transfer functions (spec §11; Khronos Data Format Specification) and the
// exact 8-bit conversions built on them. The one place sRGB is defined: texture sampling
// (decode before filtering), the scene loader (sRGB albedo), texture export and the output
// passes (encode) all use these.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sandref/core/math.h"

namespace sandref {

// sRGB EOTF (decode, encoded value -> linear): c <= 0.04045 ? c/12.92 : ((c+0.055)/1.055)^2.4.
template <typename T>
[[nodiscard]] inline T srgbEotf(T c) noexcept {
    if (c <= T(0.04045)) {
        return c / T(12.92);
    }
    return std::pow((c + T(0.055)) / T(1.055), T(2.4));
}

// sRGB OETF (encode, linear -> encoded): x <= 0.0031308 ? 12.92x : 1.055 x^(1/2.4) - 0.055.
template <typename T>
[[nodiscard]] inline T srgbOetf(T x) noexcept {
    if (x <= T(0.0031308)) {
        return T(12.92) * x;
    }
    return T(1.055) * std::pow(x, T(1) / T(2.4)) - T(0.055);
}

// The exact 256-entry decode table: srgbEotf<double>(code / 255) rounded to float once
// (GPUs decode 8-bit sRGB essentially exactly; raster spec §4.11).
[[nodiscard]] const std::array<float, 256>& srgb8ToLinearTable() noexcept;

[[nodiscard]] inline float srgb8ToLinear(std::uint8_t code) noexcept {
    return srgb8ToLinearTable()[code];
}

// One channel to 8 bits: floor(255 * srgbOetf(sat(x)) + 0.5) (round half up). The clamp keeps
// HDR and negative values inside the code range; NaN maps to 0.
template <typename T>
[[nodiscard]] inline std::uint8_t encodeSrgb8Value(T x) noexcept {
    const T code = std::floor(T(255) * srgbOetf(sat(x)) + T(0.5));
    return static_cast<std::uint8_t>(code > T(255) ? T(255) : code); // oetf(1) may round up
}

// encodeSrgb8Value without pow: the 255 decision thresholds t[k] = the smallest float with
// encodeSrgb8Value(t[k]) >= k (found once by bisection over float bit patterns). Bit-identical
// to encodeSrgb8Value for every float, because that function is monotone over [0, 1] (tested
// exhaustively).
[[nodiscard]] const std::array<float, 256>& srgb8EncodeThresholds() noexcept;

// The lookup encodeSrgb8Table uses: positive floats grouped by their top bits (exponent and 7
// mantissa bits, i.e. buckets 2^-7 wide relative to x). A bucket spans at most two codes (the
// encode changes by less than one code over a relative step of 2^-7), so the code of x is the
// code of its bucket's first float, plus one when x reaches that code's next threshold. One
// 32-bit entry per bucket holds both: the code above kCodeShift, and the low 16 bits of the next
// threshold (x's own high bits are the bucket's), or 0x10000 when it lies in a later bucket.
struct Srgb8EncodeBuckets {
    static constexpr int kShift = 16;     // bucket key = float bits >> kShift
    static constexpr int kCodeShift = 17; // entry = code << kCodeShift | next
    static constexpr std::int32_t kLowMask = 0xffff;
    static constexpr std::int32_t kNextMask = 0x1ffff;
    std::int32_t firstKey = 0;       // keys below are clamped to it (all code 0)
    std::int32_t lastKey = 0;        // the key of 1.0; keys above are clamped to it (code 255)
    std::vector<std::int32_t> entry; // per bucket, from firstKey to lastKey
};
[[nodiscard]] const Srgb8EncodeBuckets& srgb8EncodeBuckets() noexcept;

// encodeSrgb8Value through srgb8EncodeBuckets: one lane of the vector encode (core/srgb-inl.h).
[[nodiscard]] std::uint8_t encodeSrgb8Table(float x) noexcept;

// Encodes `pixels` RGB triples (3 floats each, display-referred linear) to 3 bytes each, as
// encodeSrgb8Table on the dispatched SIMD target (core/simd.h). Parallel over pixels; every byte
// depends only on its own input, so the result does not depend on the thread count or target.
void encodeSrgb8(const float* rgb, std::size_t pixels, std::uint8_t* out);

} // namespace sandref
