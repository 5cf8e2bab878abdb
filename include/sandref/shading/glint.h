// Layer 2: glint, the micro-glitter of the Gaussian normal map (shading spec section 5).
// The glitter perturbation is already inside the G-buffer normal N (spec 8), so the glint is a
// very narrow Blinn-Phong lobe on that normal.
#pragma once

#include "sandref/shading/common.h"

namespace sandref {

// S_gl = (|L+V|^2 > 1e-12) ? powSafe(max(N.H, 0), e_gl) : 0 (spec 5, spec 3 "L + V ~ 0");
// e_gl is clamped to [0, 16384] (spec 3). The contribution is E * k_gl * C_gl * S_gl * m.
template <typename T>
[[nodiscard]] inline T glintSpecular(T NoH, bool hValid, T exponent) noexcept {
    return blinnPhongLobe(NoH, hValid, exponent);
}

// The same lobe from a pre-logged max(N.H, 0) (shared with the ocean layer).
template <typename T>
[[nodiscard]] inline T glintSpecular(const PowBase<T>& NoHClamped, bool hValid,
                                     T exponent) noexcept {
    return blinnPhongLobe(NoHClamped, hValid, exponent);
}

} // namespace sandref
