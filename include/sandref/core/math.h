// Scalar helpers used by more than one module (the shading terms, the post-processing steps and
// the light attenuation of the scene), defined once so every caller rounds the same way.
#pragma once

#include "sandref/core/types.h"

namespace sandref {

// sat(x) = clamp(x, 0, 1) (docs/shading.md, "Helpers"). Written with comparisons so a NaN input
// gives 0 (std::clamp would pass NaN through, and the 8-bit encode after the Copy pass needs a
// defined value); for every other input this is exactly clamp(x, 0, 1).
template <typename T>
[[nodiscard]] constexpr T sat(T x) noexcept {
    return x > T(0) ? (x < T(1) ? x : T(1)) : T(0);
}

// sat per channel.
template <typename T>
[[nodiscard]] constexpr Vec3T<T> sat(const Vec3T<T>& c) noexcept {
    return Vec3T<T>(sat(c.x), sat(c.y), sat(c.z));
}

} // namespace sandref
