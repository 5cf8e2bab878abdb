// Scalar 3-vector helpers of spec §1 used by more than one module (the shading terms, the
// resolve's normals and the mesh's tangent frames), defined once so every caller rounds the
// same way. The lane forms are core/vec3-inl.h's (Dot3, SafeNormalize).
#pragma once

#include <cmath>

#include "sandref/core/types.h"

namespace sandref {

// Squared length below which a vector counts as zero (spec §1, safeNormalize).
template <typename T>
inline constexpr T kNormalizeEps = T(1e-12);

// dot(a, b) summed left to right: (ax*bx + ay*by) + az*bz.
template <typename T>
[[nodiscard]] constexpr T dot3(const Vec3T<T>& a, const Vec3T<T>& b) noexcept {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

template <typename T>
[[nodiscard]] constexpr T lengthSq(const Vec3T<T>& v) noexcept {
    return dot3(v, v);
}

// Spec §1: `!(dot(v,v) > 1e-12)` (also true for NaN) -> fb, else v * (1 / sqrt(dot(v,v))).
// An exact square root and division, never an approximate reciprocal square root. `eps` is the
// spec's 1e-12 for the shading's unit-scale vectors; the mesh passes a smaller one for vectors
// whose length goes with the model's size.
template <typename T>
[[nodiscard]] inline Vec3T<T> safeNormalize(const Vec3T<T>& v, const Vec3T<T>& fb,
                                            T eps = kNormalizeEps<T>) noexcept {
    const T d = lengthSq(v);
    if (!(d > eps)) {
        return fb;
    }
    return v * (T(1) / std::sqrt(d));
}

} // namespace sandref
