// Layers 2, 4 and 5: the specular lobes of glint (spec §5), ocean (§7)
// and sparkles (§10). All three are one lobe, powSafe(max(c, 0), e) with the exponent
// clamped to [0, 16384] (spec §3); they differ only in the cosine c it is raised from and in
// their parameters (docs/shading.md, layers 2, 4 and 5):
//   glint, ocean  Blinn-Phong, c = N.H, 0 where H does not exist (spec §3, "L + V ~ 0")
//   sparkle       Phong, c = V.R with R = reflect(-L, N); R always exists
// The glitter perturbation of the glint is already inside the G-buffer normal N (spec §8), so
// glint and ocean are the same function with their own exponents (narrow e_gl, broad e_oc).
//
// Each function is one lane of the vector code the lighting pass runs (shading/shade-inl.h),
// instantiated for float and double in shading/terms.cpp (the two-argument forms are inline
// compositions of them).
#pragma once

#include "sandref/shading/common.h"

namespace sandref {

// The base of a lobe, max(c, 0), with its log2 taken once: ocean and glint raise the same
// N.H to their two exponents.
template <typename T>
[[nodiscard]] PowBase<T> lobeBase(T c) noexcept;

// The lobe: powSafe(max(c, 0), clamp(e, 0, 16384)), from a base made by lobeBase.
template <typename T>
[[nodiscard]] T specularLobe(const PowBase<T>& base, T e) noexcept;

// S_sp = powSafe(max(V.R, 0), e_sp) (spec §10). A Phong lobe needs no "L + V ~ 0" rule: V = -L
// gives V.R = 1 - 2 (N.L)^2, which is finite. Contribution E * k_sp * C_sp * P * S_sp * m.
template <typename T>
[[nodiscard]] inline T specularLobe(T c, T e) noexcept {
    return specularLobe(lobeBase(c), e);
}

// S_gl, S_oc = valid(H) ? powSafe(max(N.H, 0), e) : 0 (spec §5 and 7), also 0 for e = 0 where H
// does not exist. Contributions E * k_gl * C_gl * S_gl * m and E * k_oc * C_oc * S_oc * m.
template <typename T>
[[nodiscard]] T blinnPhongLobe(const PowBase<T>& NoH, bool hValid, T e) noexcept;

template <typename T>
[[nodiscard]] inline T blinnPhongLobe(T NoH, bool hValid, T e) noexcept {
    return blinnPhongLobe(lobeBase(NoH), hValid, e);
}

// R = reflect(-L, N) = -L + 2 (N.L) N for a unit N (spec §10), the direction of the sparkle
// lobe.
template <typename T>
[[nodiscard]] Vec3T<T> reflectLight(const Vec3T<T>& L, const Vec3T<T>& N, T NoL) noexcept;

} // namespace sandref
