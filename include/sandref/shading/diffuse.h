// Layer 1: diffuse (spec §4). Every function takes world-space unit vectors
// N, L (towards the light) and V (towards the camera) and returns the scalar D that multiplies
// E * albedo in the final combination.
#pragma once

#include <algorithm>
#include <limits>
#include <numbers>

#include "sandref/shading/common.h"
#include "sandref/shading/params.h"

namespace sandref {

// Lambert: sat(N.L) (spec §2: the plain path of non-sand pixels; spec §4.1 with ys = g = 1).
template <typename T>
[[nodiscard]] constexpr T lambert(T NoL) noexcept {
    return sat(NoL);
}

// Edwards 2013, "Sand Rendering in Journey", diffuse contrast (spec §4.1):
// D = sat(g * dot((N.x, ys*N.y, N.z), L)); the scaled normal is not re-normalised.
template <typename T>
[[nodiscard]] constexpr T diffuseContrast(const Vec3T<T>& N, const Vec3T<T>& L, T ys,
                                          T g) noexcept {
    return sat(g * (N.x * L.x + ys * N.y * L.y + N.z * L.z));
}

// Oren & Nayar 1994, qualitative model coefficients (spec §4.2):
// A = 1 - 0.5 s2/(s2 + 0.33), B = 0.45 s2/(s2 + 0.09), s2 = sigma^2.
template <typename T>
struct OrenNayarCoeffs {
    T A = T(1);
    T B = T(0);
};

template <typename T>
[[nodiscard]] constexpr OrenNayarCoeffs<T> orenNayarCoeffs(T sigma) noexcept {
    const T s2 = sigma * sigma;
    return OrenNayarCoeffs<T>{T(1) - T(0.5) * s2 / (s2 + T(0.33)), T(0.45) * s2 / (s2 + T(0.09))};
}

// Projected lengths below which the azimuth is undefined (spec §4.2: V or L parallel to N).
template <typename T>
inline constexpr T kOrenNayarProjEps = T(1e-4);

// cos(phi_r - phi_i) from the tangent-plane projections of L and V; 0 when either projection is
// shorter than 1e-4 (the slide's normalize(0) would be NaN, spec §4.2).
template <typename T>
[[nodiscard]] inline T orenNayarCosPhi(const Vec3T<T>& N, const Vec3T<T>& L, const Vec3T<T>& V,
                                       T NoL, T NoV) noexcept {
    const Vec3T<T> pL = L - NoL * N;
    const Vec3T<T> pV = V - NoV * N;
    const T lenL = std::sqrt(lengthSq(pL));
    const T lenV = std::sqrt(lengthSq(pV));
    if (lenL > kOrenNayarProjEps<T> && lenV > kOrenNayarProjEps<T>) {
        return dot3(pL, pV) / (lenL * lenV);
    }
    return T(0);
}

// The division-free evaluation of spec §4.2 with cos(theta_i) given as `ci` (N.L for the plain
// model, the contrast value for orenNayarContrast) and the azimuth cosine precomputed.
template <typename T>
[[nodiscard]] inline T orenNayarCore(T ci, T crRaw, T cosPhi,
                                     const OrenNayarCoeffs<T>& c) noexcept {
    if (!(ci > T(0))) {
        return T(0); // light below the horizon (spec §4.2)
    }
    const T cr = crRaw > T(0) ? crRaw : T(0); // a perturbed normal may face away from V (spec §3)
    const T si = std::sqrt(std::max(T(0), T(1) - ci * ci)); // rounding may push ci^2 above 1
    const T sr = std::sqrt(std::max(T(0), T(1) - cr * cr));
    T sinA;
    T tanB;
    if (ci > cr) { // theta_i < theta_r: alpha = theta_r, beta = theta_i
        sinA = sr;
        // A denormal ci (light grazing the surface) would overflow si / ci to infinity, and
        // 0 * inf is NaN where cosPhi = 0; the smallest normal number bounds tanB and changes
        // no result for ci at or above it.
        tanB = si / std::max(ci, std::numeric_limits<T>::min());
    } else { // alpha = theta_i, beta = theta_r; 1e-4 keeps grazing V finite (spec §3)
        sinA = si;
        tanB = sr / std::max(cr, T(1e-4));
    }
    const T cosPhiPos = cosPhi > T(0) ? cosPhi : T(0);
    return ci * (c.A + c.B * cosPhiPos * sinA * tanB);
}

// Oren-Nayar, qualitative model, division-free form (spec §4.2), sigma in radians.
template <typename T>
[[nodiscard]] inline T orenNayar(const Vec3T<T>& N, const Vec3T<T>& L, const Vec3T<T>& V,
                                 const OrenNayarCoeffs<T>& c) noexcept {
    const T NoL = dot3(N, L);
    if (!(NoL > T(0))) {
        return T(0); // skip the azimuth work: the result is 0 anyway
    }
    const T NoV = dot3(N, V);
    return orenNayarCore(NoL, NoV, orenNayarCosPhi(N, L, V, NoL, NoV), c);
}

template <typename T>
[[nodiscard]] inline T orenNayar(const Vec3T<T>& N, const Vec3T<T>& L, const Vec3T<T>& V,
                                 T sigma) noexcept {
    return orenNayar(N, L, V, orenNayarCoeffs(sigma));
}

// Variant orenNayarContrast (spec §4.2, end): cos(theta_i) := the contrast value D of spec §4.1
// wherever theta_i enters (leading factor, sin, tan, the alpha/beta choice); the azimuth and
// cos(theta_r) come from the unmodified N.
template <typename T>
[[nodiscard]] inline T orenNayarContrast(const Vec3T<T>& N, const Vec3T<T>& L, const Vec3T<T>& V,
                                         T ys, T g, const OrenNayarCoeffs<T>& c) noexcept {
    const T ci = diffuseContrast(N, L, ys, g);
    if (!(ci > T(0))) {
        return T(0);
    }
    const T NoL = dot3(N, L);
    const T NoV = dot3(N, V);
    return orenNayarCore(ci, NoV, orenNayarCosPhi(N, L, V, NoL, NoV), c);
}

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
[[nodiscard]] inline T evalDiffuse(DiffuseModel model, const Vec3T<T>& N, const Vec3T<T>& L,
                                   const Vec3T<T>& V, T NoL, T ys, T g,
                                   const OrenNayarCoeffs<T>& c) noexcept {
    switch (model) {
    case DiffuseModel::Contrast: return diffuseContrast(N, L, ys, g);
    case DiffuseModel::Lambert: return lambert(NoL);
    case DiffuseModel::OrenNayar: return orenNayar(N, L, V, c);
    case DiffuseModel::OrenNayarContrast: return orenNayarContrast(N, L, V, ys, g, c);
    }
    return T(0); // unreachable for valid enum values
}

} // namespace sandref
