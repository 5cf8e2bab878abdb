// Deterministic procedural textures (shading spec section 9): PCG hashing, Box-Muller
// Gaussian slopes, generated in parallel with TBB, bit-reproducible for any thread count.
#pragma once

#include <cstdint>

#include "sandref/texture/params.h"
#include "sandref/texture/texture.h"

namespace sandref {

// Spec 9.0.
[[nodiscard]] constexpr std::uint32_t pcgHash(std::uint32_t x) noexcept {
    const std::uint32_t s = x * 747796405u + 2891336453u;
    const std::uint32_t w = ((s >> ((s >> 28u) + 4u)) ^ s) * 277803737u;
    return (w >> 22u) ^ w;
}

// Glitter normal map (RGBA8, or RGBA16 when sigma < 0.1), full mip chain; sharp mips are
// independent draws with seed + l * 0x9E3779B9.
[[nodiscard]] Texture makeGlitterMap(const GlitterMapParams& p);
// Sparkle map (R8), box-filtered mips.
[[nodiscard]] Texture makeSparkleMap(const SparkleMapParams& p);
// Detail normal map from a tileable height function (RGBA8), box-filtered mips.
[[nodiscard]] Texture makeDetailMap(const DetailMapParams& p);

} // namespace sandref
