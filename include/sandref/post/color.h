// sRGB transfer functions (shading spec section 11; Khronos Data Format Specification, as
// quoted in rasterizer-notes 4.11) and the 8-bit conversions built on them.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "sandref/core/srgb.h"

namespace sandref {

[[nodiscard]] inline float srgb8ToLinear(std::uint8_t code) noexcept {
    return srgb8ToLinearTable()[code];
}

// One channel to 8 bits: floor(255 * srgbOetf(sat(x)) + 0.5) (round half up). The clamp keeps
// HDR and negative values inside the code range; NaN maps to 0.
template <typename T>
[[nodiscard]] inline std::uint8_t encodeSrgb8Value(T x) noexcept {
    const T c = x > T(0) ? (x < T(1) ? x : T(1)) : T(0);
    const T code = std::floor(T(255) * srgbOetf(c) + T(0.5));
    return static_cast<std::uint8_t>(code > T(255) ? T(255) : code); // oetf(1) may round up
}

// encodeSrgb8Value without pow: the 255 decision thresholds t[k] = the smallest float with
// encodeSrgb8Value(t[k]) >= k (found once by bisection over float bit patterns), then a binary
// search. Bit-identical to encodeSrgb8Value for every float, because that function is monotone
// over [0, 1] (tested exhaustively).
[[nodiscard]] const std::array<float, 256>& srgb8EncodeThresholds() noexcept;
[[nodiscard]] std::uint8_t encodeSrgb8Table(float x) noexcept;

// Encodes `pixels` RGB triples (3 floats each, display-referred linear) to 3 bytes each.
// Parallel over pixels; every byte depends only on its own input, so the result does not depend
// on the thread count.
void encodeSrgb8(const float* rgb, std::size_t pixels, std::uint8_t* out);

} // namespace sandref
