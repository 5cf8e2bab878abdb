// sRGB transfer functions (shading spec section 11; Khronos Data Format Specification) and the
// exact 8-bit decode table. Shared by texture sampling (decode before filtering) and the
// output passes (encode).
#pragma once

#include <array>
#include <cmath>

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
// (GPUs decode 8-bit sRGB essentially exactly; rasterizer-notes 4.11).
[[nodiscard]] const std::array<float, 256>& srgb8ToLinearTable() noexcept;

} // namespace sandref
