// The lighting pass's internals that its tests reach: not part of the passes' public API
// (passes/lighting.h). Included by src/passes/ and tests/unit/ only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "sandref/passes/lighting.h"

namespace sandref::detail {

// What the tile kernel (ShadeTileLanes) counts in one tile.
struct TileCounts {
    std::uint64_t shaded = 0;      // covered pixels shaded
    std::uint64_t evaluations = 0; // (pixel, light) pairs shaded
    std::uint64_t skipped = 0;     // (pixel, light) pairs skipped: zero irradiance, out of range
    std::uint64_t badNormals = 0;  // zero/NaN normals replaced by +Y
    std::uint64_t sand = 0;        // pixels shaded with the sand terms (M = 1)
};

// The tile's LightingCounts from the kernel's counts and the lights culled before it ran: a
// culled light's (pixel, light) pairs count as skipped, as the per-pixel skip counts them. A
// tile that shaded nothing (no coverage) counts nothing, not even as a tile.
[[nodiscard]] LightingCounts tileLightingCounts(const TileCounts& c, std::uint64_t culled) noexcept;

} // namespace sandref::detail

namespace sandref {

// The lights that reach P, gathered by the lighting pass's own ForEachLight (shading/lights-inl.h)
// at one lane, for the tests that check a pixel against shadePixel: zero irradiance and
// out-of-range lights are skipped and counted. `out` must hold lights.size() entries; returns
// how many were written.
std::size_t gatherLights(std::span<const FrameLight> lights, const Vec3& P, LightSample<float>* out,
                         std::uint64_t& skipped) noexcept;
// The same for the scene's lights (their C * I formed for this call).
std::size_t gatherLights(const Scene& scene, const Vec3& P, LightSample<float>* out,
                         std::uint64_t& skipped);

} // namespace sandref
