// The lights as the shading sees them (docs/scene-format.md, "lights[i]"): the scene's Light, and
// the per-frame constant C * I formed once for it (spec §2). Their lanes, the distance
// attenuation and the gathering of the lights that reach a position, are lights-inl.h.
#pragma once

#include <cstdint>
#include <type_traits>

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

// A light with its per-frame constant: C * I (spec §2), formed once per frame, in float and in
// double (the double pipeline's).
struct FrameLight {
    Light light;
    Vec3 CI{0.0f};
    DVec3 CId{0.0};
    template <typename T>
    [[nodiscard]] const Vec3T<T>& ci() const noexcept {
        if constexpr (std::is_same_v<T, float>) {
            return CI;
        } else {
            return CId;
        }
    }
};

} // namespace sandref
