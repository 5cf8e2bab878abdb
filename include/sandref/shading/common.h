// Helpers shared by every lighting layer (spec §1). Each one is implemented
// literally as the spec states it, so the CPU float path and a GPU shader compute the same
// operations; vector sums are written out so their float order is fixed (no FMA: the build uses
// -ffp-contract=off). sat(x) is core/math.h's, shared with the post-processing steps and the
// light attenuation; dot3 and safeNormalize are core/vec3.h's, shared with the mesh's tangent
// frames and the 3-vector lanes (core/vec3-inl.h).
#pragma once

#include <cmath>
#include <limits>

#include "sandref/core/exp2log2.h"
#include "sandref/core/math.h"
#include "sandref/core/types.h"
#include "sandref/core/vec3.h"

namespace sandref {

// Hard limit of every lobe exponent (spec §3, "huge exponent").
template <typename T>
inline constexpr T kMaxLobeExponent = T(16384);

template <typename T>
[[nodiscard]] constexpr Vec3T<T> cross3(const Vec3T<T>& a, const Vec3T<T>& b) noexcept {
    return Vec3T<T>(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}

// mix(a, b, t) = a + t(b - a) (spec §1 notation).
template <typename T>
[[nodiscard]] constexpr Vec3T<T> mix3(const Vec3T<T>& a, const Vec3T<T>& b, T t) noexcept {
    return a + t * (b - a);
}

// exp2 and log2 of the shading terms: for float sandref's own (core/exp2log2.h), the same bits
// on every SIMD target and in the scalar path; for double the C library's.
[[nodiscard]] inline float exp2T(float x) noexcept {
    return exp2Float(x);
}
[[nodiscard]] inline float log2T(float x) noexcept {
    return log2Float(x);
}
[[nodiscard]] inline double exp2T(double x) noexcept {
    return std::exp2(x);
}
[[nodiscard]] inline double log2T(double x) noexcept {
    return std::log2(x);
}
// e^x; for float exp2(x log2 e), which is how GPUs evaluate exp (the product's rounding adds
// up to |x| 2^-24 relative error, inside GLSL's 3 + 2|x| ULP).
[[nodiscard]] inline float expT(float x) noexcept {
    return exp2Float(x * 1.44269504088896341f);
}
[[nodiscard]] inline double expT(double x) noexcept {
    return std::exp(x);
}

// makePowBase, powSafe and halfVector below are one lane of the vector code the lighting pass
// runs (shading/shade-inl.h), instantiated for float and double in shading/terms.cpp.
//
// x raised to a power through exp2(e * log2(x)), with log2(x) computed once so several lobes
// that share the same base (ocean and glint share N.H) cost one log2. powSafe(x, e) below is
// defined through this type, so both forms give bit-identical results.
template <typename T>
struct PowBase {
    T log2x = T(0);
    bool positive = false; // x > 0 (false also for NaN)
};

template <typename T>
[[nodiscard]] PowBase<T> makePowBase(T x) noexcept;

// Spec §1: x <= 0 -> (e == 0 ? 1 : 0), else exp2(e * log2(x)); defines 0^0 = 1. A NaN base is
// treated like x <= 0 so the result stays finite.
// Exponent y at or below which exp2(y) rounds to exactly +0 (2^(min_exponent - digits - 1) is
// half the smallest denormal and rounds to even, i.e. to 0): float -150, double -1075.
template <typename T>
inline constexpr T kExp2ZeroBelow = T(std::numeric_limits<T>::min_exponent -
                                      std::numeric_limits<T>::digits - 1);

// Denormal results above kExp2ZeroBelow are kept (no flush to zero).
template <typename T>
[[nodiscard]] T powSafe(const PowBase<T>& x, T e) noexcept;

template <typename T>
[[nodiscard]] T powSafe(T x, T e) noexcept;

// acos(clamp(x, -1, 1)): dot products of unit vectors can leave [-1, 1] by rounding.
template <typename T>
[[nodiscard]] inline T acosSafe(T x) noexcept {
    return std::acos(x > T(-1) ? (x < T(1) ? x : T(1)) : T(-1));
}

// Clamp of a lobe exponent to [0, 16384] (spec §3; a NaN exponent becomes 0).
template <typename T>
[[nodiscard]] constexpr T clampLobeExponent(T e) noexcept {
    return e > T(0) ? (e < kMaxLobeExponent<T> ? e : kMaxLobeExponent<T>) : T(0);
}

// H = normalize(L + V) and whether it exists: the Blinn-Phong lobes are 0 when
// |L + V|^2 <= 1e-12 (spec §3, "L + V ~ 0").
template <typename T>
struct HalfVector {
    Vec3T<T> H{T(0)};
    bool valid = false;
};

template <typename T>
[[nodiscard]] HalfVector<T> halfVector(const Vec3T<T>& L, const Vec3T<T>& V) noexcept;

} // namespace sandref
