// Layer 1: diffuse (spec §4). Every function takes world-space unit vectors
// N, L (towards the light) and V (towards the camera) and returns the scalar D that multiplies
// E * albedo in the final combination.
//
// Apart from orenNayarFull (an independent reference), each function is one lane of the vector
// code the lighting pass runs (shading/shade-inl.h), instantiated for float and double in
// shading/terms.cpp.
#pragma once

#include <algorithm>
#include <limits>
#include <numbers>

#include "sandref/shading/common.h"
#include "sandref/shading/params.h"

namespace sandref {

// Lambert: sat(N.L) (spec §2: the plain path of non-sand pixels; spec §4.1 with ys = g = 1).
template <typename T>
[[nodiscard]] T lambert(T NoL) noexcept;

// The contrast dot of spec §4.1, dot((N.x, ys*N.y, N.z), L) summed as
// (N.x L.x + (ys N.y) L.y) + N.z L.z; the scaled normal is not re-normalised.
template <typename T>
[[nodiscard]] T contrastDot(const Vec3T<T>& N, const Vec3T<T>& L, T ys) noexcept;

// Edwards 2013, "Sand Rendering in Journey", diffuse contrast (spec §4.1):
// D = sat(g * contrastDot(N, L, ys)).
template <typename T>
[[nodiscard]] T diffuseContrast(const Vec3T<T>& N, const Vec3T<T>& L, T ys, T g) noexcept;

// Oren & Nayar 1994, qualitative model coefficients (spec §4.2):
// A = 1 - 0.5 s2/(s2 + 0.33), B = 0.45 s2/(s2 + 0.09), s2 = sigma^2.
template <typename T>
struct OrenNayarCoeffs {
    T A = T(1);
    T B = T(0);
};

template <typename T>
[[nodiscard]] OrenNayarCoeffs<T> orenNayarCoeffs(T sigma) noexcept;

// Projected lengths below which the azimuth is undefined (spec §4.2: V or L parallel to N).
template <typename T>
inline constexpr T kOrenNayarProjEps = T(1e-4);

// cos(phi_r - phi_i) from the tangent-plane projections of L and V; 0 when either projection is
// shorter than 1e-4 (the slide's normalize(0) would be NaN, spec §4.2).
template <typename T>
[[nodiscard]] T orenNayarCosPhi(const Vec3T<T>& N, const Vec3T<T>& L, const Vec3T<T>& V, T NoL,
                                T NoV) noexcept;

// The division-free evaluation of spec §4.2 with cos(theta_i) given as `ci` (N.L for the plain
// model, the contrast value for orenNayarContrast) and the azimuth cosine precomputed.
// Light below the horizon (!(ci > 0)) gives 0; a perturbed normal facing away from V counts as
// cos(theta_r) = 0 (spec §3); ci is floored at the smallest normal number in tan(beta), so a
// denormal ci cannot make 0 * inf; grazing V is floored at 1e-4.
template <typename T>
[[nodiscard]] T orenNayarCore(T ci, T crRaw, T cosPhi, const OrenNayarCoeffs<T>& c) noexcept;

// Oren-Nayar, qualitative model, division-free form (spec §4.2), sigma in radians.
template <typename T>
[[nodiscard]] T orenNayar(const Vec3T<T>& N, const Vec3T<T>& L, const Vec3T<T>& V,
                          const OrenNayarCoeffs<T>& c) noexcept;

template <typename T>
[[nodiscard]] inline T orenNayar(const Vec3T<T>& N, const Vec3T<T>& L, const Vec3T<T>& V,
                                 T sigma) noexcept {
    return orenNayar(N, L, V, orenNayarCoeffs(sigma));
}

// Variant orenNayarContrast (spec §4.2, end): cos(theta_i) := the contrast value D of spec §4.1
// wherever theta_i enters (leading factor, sin, tan, the alpha/beta choice); the azimuth and
// cos(theta_r) come from the unmodified N.
template <typename T>
[[nodiscard]] T orenNayarContrast(const Vec3T<T>& N, const Vec3T<T>& L, const Vec3T<T>& V, T ys,
                                  T g, const OrenNayarCoeffs<T>& c) noexcept;

// Full Oren-Nayar model (Oren & Nayar 1994, with the interreflection term; spec §4.2), from the
// angles via acos/tan. Reference and tests only: the render path never calls it.
template <typename T>
[[nodiscard]] inline T orenNayarFull(const Vec3T<T>& N, const Vec3T<T>& L, const Vec3T<T>& V,
                                     T sigma, T rho) noexcept {
    const T ci = dot3(N, L);
    if (!(ci > T(0))) {
        return T(0);
    }
    const T NoV = dot3(N, V);
    const T cr = NoV > T(0) ? NoV : T(0); // as in the qualitative model: no back-facing V
    const T cosPhi = orenNayarCosPhi(N, L, V, ci, NoV);
    const T thetaI = acosSafe(ci);
    const T thetaR = acosSafe(cr);
    const T alpha = std::max(thetaI, thetaR);
    const T beta = std::min(thetaI, thetaR);
    const T pi = std::numbers::pi_v<T>;
    const T s2 = sigma * sigma;
    const T twoBetaOverPi = T(2) * beta / pi;
    const T c1 = T(1) - T(0.5) * s2 / (s2 + T(0.33));
    const T bTerm = T(0.45) * s2 / (s2 + T(0.09));
    const T c2 = cosPhi >= T(0)
                     ? bTerm * std::sin(alpha)
                     : bTerm * (std::sin(alpha) - twoBetaOverPi * twoBetaOverPi * twoBetaOverPi);
    const T ab = T(4) * alpha * beta / (pi * pi);
    const T c3 = T(0.125) * s2 / (s2 + T(0.09)) * ab * ab;
    const T l1 = ci * (c1 + cosPhi * c2 * std::tan(beta) +
                       (T(1) - std::abs(cosPhi)) * c3 * std::tan((alpha + beta) / T(2)));
    const T l2 =
        T(0.17) * rho * ci * s2 / (s2 + T(0.13)) * (T(1) - cosPhi * twoBetaOverPi * twoBetaOverPi);
    return l1 + l2;
}

// Dispatcher over DiffuseModel for a sand pixel; sigma = roughness * sigmaMax (spec §4.2).
// `c` must be orenNayarCoeffs(sigma) (computed once per pixel by the caller).
template <typename T>
[[nodiscard]] T evalDiffuse(DiffuseModel model, const Vec3T<T>& N, const Vec3T<T>& L,
                            const Vec3T<T>& V, T NoL, T ys, T g,
                            const OrenNayarCoeffs<T>& c) noexcept;

} // namespace sandref
