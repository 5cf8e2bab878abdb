// What one lookup of the sampler chooses, computed for one lookup in scalar code: the level of
// detail, first level and blend fraction, anisotropy ratio and probe count, and the texel under
// the lookup's centre. The debug views (docs/debug-views.md) and tests read it; the sampler's
// kernels (src/texture/sampler.cpp) make the same choice on vector lanes, and a test checks the
// two agree bit for bit through sample().
#pragma once

#include "sandref/core/types.h"
#include "sandref/texture/params.h"
#include "sandref/texture/sampler.h"
#include "sandref/texture/texture.h"

namespace sandref {

struct LevelChoice {
    LodInfo lod;        // computeLod's footprint analysis (rho, probes N, lambda)
    int level = 0;      // the first level read: floor(lambda), at most the last level
    float fraction = 0; // the blend weight of level + 1: lambda - level, rounded to
                        // mipFractionBits bits when those are > 0, 0 at the last level
    float ratio = 1;    // rho_max / rho_min (+inf for a degenerate footprint), before the cap
    // The level of detail the filter blends at: level + fraction.
    [[nodiscard]] float chosenLod() const noexcept { return static_cast<float>(level) + fraction; }
};

// The choice of a lookup with derivatives duvdx, duvdy (normalised coordinates per pixel) under
// sampler s (docs/textures.md, "LOD" and "Trilinear"). Nearest, bilinear and
// nearest-lod0 read level 0 with one probe.
[[nodiscard]] LevelChoice chooseLevel(const Texture& tex, const SamplerDesc& s, Vec2 duvdx,
                                      Vec2 duvdy) noexcept;

// A texel of a texture: level, column ix and row iy (after the wrap mode).
struct TexelIndex {
    int level = 0, ix = 0, iy = 0;
    friend bool operator==(const TexelIndex&, const TexelIndex&) = default;
};

// The texel of `level` that holds the point uv, after the sampler's wrap modes: the one a
// nearest lookup reads (nearest-lod0: spec §9.4's repeat at level 0), and for the filtered modes
// the texel under the probe centre, whose neighbours the bilinear footprint blends.
[[nodiscard]] TexelIndex texelAt(const Texture& tex, const SamplerDesc& s, int level,
                                 Vec2 uv) noexcept;

} // namespace sandref
