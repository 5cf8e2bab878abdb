// The lights as the shading sees them (docs/scene-format.md, "lights[i]"): the scene's Light, and
// the per-frame constant C * I formed once for it (spec §2). Their lanes, the distance
// attenuation and the gathering of the lights that reach a position, are lights-inl.h.
#pragma once

#include <cstdint>

#include "sandref/core/types.h"

namespace sandref {

enum class LightType : std::uint8_t { Directional, Point };

// How a point light's irradiance falls off with distance d (metres).
//   InverseSquare: 1 / max(d^2, 1e-4), windowed by range (see docs/scene-format.md)
//   None:          1 inside range
enum class Falloff : std::uint8_t { InverseSquare, None };

struct Light {
    LightType type = LightType::Directional;
    Vec3 direction{0.0f, 0.4226183f, -0.9063078f}; // unit, towards the light (directional)
    Vec3 position{0.0f};                           // point
    Vec3 color{1.0f, 0.95f, 0.85f};                // linear RGB
    float intensity = 1.0f; // directional: irradiance scale; point: radiant intensity (W/sr)
    Falloff falloff = Falloff::InverseSquare;
    float range = 0.0f; // point: 0 = unlimited; otherwise no light beyond range
};

// spec §2: the per-frame constant C * I of `light` at precision T: the float product for the
// float pipeline, both factors widened before the product for the double pipeline.
template <typename T>
[[nodiscard]] Vec3T<T> lightCI(const Light& light) noexcept {
    return Vec3T<T>(light.color) * static_cast<T>(light.intensity);
}

// A light with its per-frame constant C * I (lightCI), formed once per frame, in T: float, or
// double for the double pipeline (docs/accuracy.md).
template <typename T>
struct FrameLightT {
    Light light;
    Vec3T<T> CI{T(0)};
};
using FrameLight = FrameLightT<float>;
using FrameLightD = FrameLightT<double>;

} // namespace sandref
