// Deterministic procedural textures (spec §9): PCG hashing, Box-Muller
// Gaussian slopes, generated in parallel with TBB, bit-reproducible for any thread count.
#pragma once

#include <cstdint>

#include "sandref/core/hash.h"
#include "sandref/texture/params.h"
#include "sandref/texture/texture.h"

namespace sandref {

// Spec §9.0: uniform in [0, 1) from the top 24 bits of a hash.
[[nodiscard]] constexpr double U01(std::uint32_t h) noexcept {
    return static_cast<double>(h >> 8u) * 0x1p-24;
}
// Spec §9.0: uniform in (0, 1], safe as the argument of log().
[[nodiscard]] constexpr double U01pos(std::uint32_t h) noexcept {
    return static_cast<double>((h >> 8u) + 1u) * 0x1p-24;
}

// Spec §9.0: first hash h1 of texel (i, j) of a W-wide map with seed S:
// k = j*W + i (uint32 wrap), h1 = pcg(k XOR pcg(S)); further hashes chain h(n+1) = pcg(h(n)).
[[nodiscard]] constexpr std::uint32_t texelHash(std::uint32_t seed, int i, int j, int w) noexcept {
    const std::uint32_t k = static_cast<std::uint32_t>(j) * static_cast<std::uint32_t>(w) +
                            static_cast<std::uint32_t>(i);
    return pcgHash(k ^ pcgHash(seed));
}

// Spec §9.3: seed of sharp-mip level l of the glitter map (uint32 wrap-around).
[[nodiscard]] constexpr std::uint32_t glitterLevelSeed(std::uint32_t seed, int level) noexcept {
    return seed + static_cast<std::uint32_t>(level) * 0x9E3779B9u;
}

// All three generators throw InputError for a size that is not a power of two in [1, 16384]
// or a parameter outside its documented range (params.h).
// Glitter normal map (RGBA8, or RGBA16 when sigma < 0.1), full mip chain; sharp mips are
// independent draws with seed + l * 0x9E3779B9.
[[nodiscard]] Texture makeGlitterMap(const GlitterMapParams& p);
// Sparkle map (R8), box-filtered mips.
[[nodiscard]] Texture makeSparkleMap(const SparkleMapParams& p);
// Detail normal map from a tileable height function (RGBA8), box-filtered mips.
[[nodiscard]] Texture makeDetailMap(const DetailMapParams& p);

} // namespace sandref
