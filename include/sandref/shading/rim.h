// Layer 3: rim lighting (spec §6). Schlick 1994, "An Inexpensive BRDF Model for
// Physically-based Rendering", with F0 = 0 and a free exponent, as in Lettier's "Fresnel factor".
// Used as a silhouette weight, not as an energy-conserving Fresnel term.
#pragma once

#include "sandref/shading/common.h"

namespace sandref {

// F_rim = powSafe(1 - sat(N.V), p_rim) (spec §6). sat: a perturbed normal may face away from
// the camera; then the rim is full (spec §3, N.V < 0). Contribution k_rim * C_rim * F_rim, once
// per pixel, not multiplied by albedo or light colour.
// One lane of the lighting pass's vector code (shading/shade-inl.h, shading/terms.cpp).
template <typename T>
[[nodiscard]] T rimFresnel(T NoV, T power) noexcept;

} // namespace sandref
