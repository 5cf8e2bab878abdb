// Normal operations of the geometry pass (spec §8): the tangent frame of a
// height-field terrain, slerp, reoriented normal mapping, the detail/glitter composition and
// the decode of normal-map texels. Tangent-space normals are z-up; every result is unit length.
//
// Apart from tangentFrameFromSlopes, each function is one lane of the vector code the resolve
// runs (surface/normals-inl.h), instantiated for float and double in surface/normals.cpp, so a
// pixel resolved on any SIMD target and these functions agree bit for bit. Float slerp uses
// sandref's sin and atan2 (core/trig.h); double uses the C library's.
#pragma once

#include <cmath>
#include <cstdint>

#include "sandref/shading/common.h"

namespace sandref {

template <typename T>
struct TangentFrame {
    Vec3T<T> tangent{T(1), T(0), T(0)};   // T, follows +u (+x on flat ground)
    Vec3T<T> bitangent{T(0), T(0), T(1)}; // B, follows +v (+z)
    Vec3T<T> normal{T(0), T(1), T(0)};    // N_geo
};

// Spec §8.1: frame of the terrain y = h(x, z) from the central-difference slopes hx, hz.
// N_geo = normalize(-hx, 1, -hz); T = Gram-Schmidt of (1, hx, 0) against N_geo;
// B = cross(N_geo, T), negated when it does not follow +v (the frame is left-handed on flat
// ground, which is what an OpenGL-convention normal map expects).
template <typename T>
[[nodiscard]] inline TangentFrame<T> tangentFrameFromSlopes(T hx, T hz) noexcept {
    TangentFrame<T> f;
    f.normal = safeNormalize(Vec3T<T>(-hx, T(1), -hz), Vec3T<T>(T(0), T(1), T(0)));
    const Vec3T<T> du(T(1), hx, T(0));
    f.tangent = safeNormalize(du - f.normal * dot3(f.normal, du), Vec3T<T>(T(1), T(0), T(0)));
    f.bitangent = cross3(f.normal, f.tangent);
    if (dot3(f.bitangent, Vec3T<T>(T(0), hz, T(1))) < T(0)) {
        f.bitangent = -f.bitangent;
    }
    return f;
}

// Spec §8.1: the per-pixel world-planar frame of a `worldXZ` material from the front-face
// geometric normal n (unit), in the binding division-free float form:
//   t_u = (n.y, -n.x, 0);  T = safeNormalize(t_u, (1, 0, 0))    (dot(n, t_u) is exactly +-0)
//   B = cross(n, T), negated when dot(B, (0, -n.z, n.y)) < 0    (B follows +v = +z)
// Back faces negate T, B and N of this frame (the caller does).
template <typename T>
[[nodiscard]] TangentFrame<T> worldPlanarFrame(const Vec3T<T>& n) noexcept;

// Spec §8.1: n_world = safeNormalize(n_t.x T + n_t.y B + n_t.z N, N).
template <typename T>
[[nodiscard]] Vec3T<T> applyTangentFrame(const Vec3T<T>& nt, const Vec3T<T>& t, const Vec3T<T>& b,
                                         const Vec3T<T>& n) noexcept;

template <typename T>
[[nodiscard]] inline Vec3T<T> applyTangentFrame(const Vec3T<T>& nt,
                                                const TangentFrame<T>& f) noexcept {
    return applyTangentFrame(nt, f.tangent, f.bitangent, f.normal);
}

// Thresholds of spec §8.2: nlerp above a.b = 0.9995 (Omega < 1.81 degrees, where nlerp and slerp
// differ by < 6e-7 rad) and the antipodal rule below a.b = -0.9999.
template <typename T>
inline constexpr T kSlerpNlerpDot = T(0.9995);
template <typename T>
inline constexpr T kSlerpAntipodalDot = T(-0.9999);

// Shoemake 1985, "Animating Rotation with Quaternion Curves": spherical linear interpolation of
// unit vectors (spec §8.2), Omega = atan2(|a x b|, a.b); t is clamped to [0, 1]; t = 0 and 1
// return the endpoints exactly, a.b above kSlerpNlerpDot is nlerp, below kSlerpAntipodalDot the
// nearer endpoint.
template <typename T>
[[nodiscard]] Vec3T<T> slerp(const Vec3T<T>& a, const Vec3T<T>& b, T t) noexcept;

// Barre-Brisebois & Hill 2012, "Blending in Detail": reoriented normal mapping (spec §8.3).
// Rotates `detail` by the rotation taking +z to `base`.
template <typename T>
[[nodiscard]] Vec3T<T> rnm(const Vec3T<T>& base, const Vec3T<T>& detail) noexcept;

// Spec §8.3: the tangent-space shading normal from the three detail maps.
//   n_d = slerp(n_small, n_wavy, powSafe(sat(s), p_s))   flat -> wavy, steep -> small
//   n_d = slerp(+z, n_d, k_d);  n_g = slerp(+z, n_glitter, k_g);  result = RNM(n_d, n_g)
// s = dot(N_geo, up) (steepness, 1 = flat); the world normal is applyTangentFrame(result, ...).
template <typename T>
[[nodiscard]] Vec3T<T> composeShadingNormal(const Vec3T<T>& nSmall, const Vec3T<T>& nWavy,
                                            const Vec3T<T>& nGlitter, T s, T ps, T kd,
                                            T kg) noexcept;

// Decode of a filtered UNORM normal texel c in [0, 1]^3: safeNormalize(2c - 1, +z)
// (spec §9.1; a box-filtered mip can average to zero length, hence the fallback).
template <typename T>
[[nodiscard]] Vec3T<T> decodeNormal(const Vec3T<T>& c) noexcept;

// Decode of an 8-bit texel: c/255 (the UNORM value a texture fetch returns), then decodeNormal.
template <typename T>
[[nodiscard]] inline Vec3T<T> decodeNormal8(std::uint8_t r, std::uint8_t g,
                                            std::uint8_t b) noexcept {
    const T k = T(255);
    return decodeNormal(Vec3T<T>(T(r) / k, T(g) / k, T(b) / k));
}

} // namespace sandref
