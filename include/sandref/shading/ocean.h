// Layer 4: ocean specular, the broad water-like sheen on the sunward side of dunes
// (shading spec section 7). Blinn-Phong on the same G-buffer normal as every other layer.
#pragma once

#include "sandref/shading/common.h"

namespace sandref {

// S_oc = (|L+V|^2 > 1e-12) ? powSafe(max(N.H, 0), e_oc) : 0 (spec 7, spec 3 "L + V ~ 0");
// the exponent is clamped to [0, 16384] (spec 3). Contribution E * k_oc * C_oc * S_oc * m.
template <typename T>
[[nodiscard]] inline T oceanSpecular(T NoH, bool hValid, T exponent) noexcept {
    return blinnPhongLobe(NoH, hValid, exponent);
}

template <typename T>
[[nodiscard]] inline T oceanSpecular(const PowBase<T>& NoHClamped, bool hValid,
                                     T exponent) noexcept {
    return blinnPhongLobe(NoHClamped, hValid, exponent);
}

} // namespace sandref
