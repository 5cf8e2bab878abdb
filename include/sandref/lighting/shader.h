// Per-pixel combination of the lighting layers (shading spec section 2, "Final combination").
// Everything here is a pure function of its arguments, templated on the scalar type so the
// same code runs as the float32 "match" path and as a double-precision oracle.
#pragma once

#include <span>

#include "sandref/core/types.h"
#include "sandref/lighting/params.h"

namespace sandref {

// G-buffer inputs of one pixel, already decoded (N from G1, V from the reconstructed position).
template <typename T>
struct ShadeInput {
    Vec3T<T> N{T(0), T(1), T(0)}; // shading normal; safeNormalize'd by shadePixel
    Vec3T<T> V{T(0), T(1), T(0)}; // towards the camera, unit
    Vec3T<T> albedo{T(1)};        // linear
    T roughness = T(1);
    T sparkle = T(0);             // P
};

// One light as seen from the pixel: direction towards it (unit) and E = C_L * I_L * attenuation.
template <typename T>
struct LightSample {
    Vec3T<T> L{T(0), T(1), T(0)};
    Vec3T<T> E{T(1)};
};

// Every layer of one pixel (before ambient/rim/lights are summed) and the beauty sum.
template <typename T>
struct ShadeResult {
    Vec3T<T> ambient{T(0)};
    Vec3T<T> layer[static_cast<int>(ELayer::Count)]{}; // each already includes E and k*C
    Vec3T<T> total{T(0)};                              // Lo
};

// Optional record of every intermediate value, for `sandref probe` (filled when non-null).
template <typename T>
struct ShadeTrace;

template <typename T>
[[nodiscard]] ShadeResult<T> shadePixel(const ShadeInput<T>& in, const ShadingParams& p,
                                        const Vec3T<T>& ambient,
                                        std::span<const LightSample<T>> lights,
                                        ShadeTrace<T>* trace = nullptr) noexcept;

} // namespace sandref
