// Layer 5: larger sparkles, a sparse Phong lobe weighted by the sparkle map value P
// (shading spec section 10).
#pragma once

#include "sandref/shading/common.h"

namespace sandref {

// R = reflect(-L, N) = -L + 2 (N.L) N for a unit N (spec 10).
template <typename T>
[[nodiscard]] constexpr Vec3T<T> reflectLight(const Vec3T<T>& L, const Vec3T<T>& N,
                                              T NoL) noexcept {
    return -L + (T(2) * NoL) * N;
}

// S_sp = powSafe(max(V.R, 0), e_sp) (spec 10), exponent clamped to [0, 16384] (spec 3).
// A Phong lobe needs no "L + V ~ 0" rule: R exists for every L, and V = -L gives
// V.R = 1 - 2 (N.L)^2, which is finite. Contribution E * k_sp * C_sp * P * S_sp * m.
template <typename T>
[[nodiscard]] inline T sparkleSpecular(T VoR, T exponent) noexcept {
    return powSafe(VoR > T(0) ? VoR : T(0), clampLobeExponent(exponent));
}

} // namespace sandref
