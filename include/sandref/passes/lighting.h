// Per-pixel pieces of the lighting pass, shared with `sandref probe`.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "sandref/passes/frame.h"
#include "sandref/shading/shader.h"

namespace sandref {

// World position from window depth by the reconstruction of spec §2, in float.
[[nodiscard]] Vec3 reconstructPosition(const CameraSetup& cam, int x, int y, float depth) noexcept;

// The lights that reach P (zero irradiance and out-of-range lights are skipped and counted).
// `out` must hold scene.lights.size() entries; returns how many were written.
std::size_t gatherLights(const Scene& scene, const Vec3& P, LightSample<float>* out,
                         std::uint64_t& skipped) noexcept;

// One covered G-buffer pixel, shaded.
struct ShadedPixel {
    Vec3 P{0.0f};                    // world position reconstructed from the depth
    std::size_t lightsReaching = 0;  // lights gathered and shaded
    std::uint64_t lightsSkipped = 0; // lights that do not reach P
    ShadeResult<float> result;
};

// The lighting pass's work for covered pixel (x, y), the one definition the pass and the probe
// share: P from the G-buffer depth, V = viewVector (spec §2), N, albedo, roughness and sparkle
// from their planes (1 and 0 where a plane is not allocated), the lights that reach P, and
// shadePixel with the material's ShadingParams of `needs`. `lights` is scratch space for
// scene.lights.size() samples; `trace` (may be null) receives shadePixel's trace.
[[nodiscard]] ShadedPixel shadeGBufferPixel(const Scene& scene, const FrameNeeds& needs,
                                            const CameraSetup& cam, const GBuffer& gb, int x, int y,
                                            std::span<LightSample<float>> lights,
                                            ShadeTrace<float>* trace) noexcept;

} // namespace sandref
