// Per-pixel pieces of the lighting pass, shared with `sandref probe`.
#pragma once

#include <cstdint>

#include "sandref/shading/shader.h"
#include "sandref/passes/frame.h"

namespace sandref {

// World position from window depth by the spec's reconstruction (section 2), in float.
[[nodiscard]] Vec3 reconstructPosition(const CameraSetup& cam, int x, int y, float depth) noexcept;

// The lighting pass's inputs at covered pixel (x, y): P reconstructed from the G-buffer depth,
// V = viewVector (spec 2), N, albedo, roughness and sparkle from their planes (1 and 0 where a
// plane is not allocated). `P` receives the position (point lights need it).
[[nodiscard]] ShadeInput<float> shadeInputAt(const CameraSetup& cam, const GBuffer& gb, int x,
                                             int y, Vec3& P) noexcept;

// The lights that reach P (zero irradiance and out-of-range lights are skipped and counted).
// `out` must hold scene.lights.size() entries; returns how many were written.
std::size_t gatherLights(const Scene& scene, const Vec3& P, LightSample<float>* out,
                         std::uint64_t& skipped) noexcept;

} // namespace sandref
