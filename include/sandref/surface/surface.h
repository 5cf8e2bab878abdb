// The geometry pass's fragment work for one pixel: attributes, quad derivatives, texture
// lookups and the shading normal, written into the G-buffer. Used by the resolve pass
// (passes/frame.h, resolveTile) and by `sandref probe`.
#pragma once

#include <cstdint>

#include "sandref/core/types.h"
#include "sandref/gbuffer/gbuffer.h"
#include "sandref/mesh/geometry.h"
#include "sandref/raster/raster.h"
#include "sandref/scene/needs.h"
#include "sandref/scene/scene.h"
#include "sandref/texture/sampler.h"
#include "sandref/texture/texture_set.h"

namespace sandref {

// What the resolve of one frame reads.
struct ResolveContext {
    const Scene* scene = nullptr;
    const Geometry* geometry = nullptr;
    const TextureSet* textures = nullptr;
    const FrameNeeds* needs = nullptr;
    const raster::RasterResult* raster = nullptr;
    Derivatives derivatives = Derivatives::Coarse;
    // Factor on every quad derivative: 1 at one sample per pixel, the sample spacing of a
    // supersampled frame (passes/samples.h, sampleDerivativeScale).
    float derivativeScale = 1.0f;
};

struct QuadDerivatives {
    Vec2 dx{0.0f}, dy{0.0f}; // of the mapping coordinate (metres)
};

// Everything the geometry pass writes for one pixel.
struct PixelSurface {
    std::uint16_t material = 0;
    float depth = 1.0f, viewDepth = 0.0f;
    Vec2 uv{0.0f}, duvdx{0.0f}, duvdy{0.0f};
    Vec3 geoNormal{0.0f, 1.0f, 0.0f}, normal{0.0f, 1.0f, 0.0f};
    Vec3 albedo{1.0f};
    float sand = 1.0f, roughness = 1.0f, metalness = 0.0f, sparkle = 0.0f;
};

// Intermediate values of one pixel's resolve, for `sandref probe`.
struct ResolveTrace {
    std::uint32_t triangle = 0, sourceTriangle = 0;
    bool frontFacing = true;
    raster::PixelEval eval;
    Vec3 T{0.0f}, B{0.0f};
    Vec3 nGlitter{0.0f, 0.0f, 1.0f}, nWavy{0.0f, 0.0f, 1.0f}, nSmall{0.0f, 0.0f, 1.0f};
    Vec3 nTangent{0.0f, 0.0f, 1.0f};
    float steepness = 1.0f;
    LodInfo glitterLod, wavyLod, smallLod, albedoLod, sparkleLod;
};

[[nodiscard]] Vec2 mappingCoordinate(const Geometry& geo, const Material& m,
                                     const std::uint32_t* idx, const Vec3& w) noexcept;
[[nodiscard]] QuadDerivatives quadDerivatives(const ResolveContext& ctx, std::uint32_t tri, int x,
                                              int y) noexcept;
[[nodiscard]] PixelSurface resolvePixel(const ResolveContext& ctx, std::uint32_t tri, int x, int y,
                                        const QuadDerivatives& d, ResolveTrace* trace) noexcept;
// Resolves every covered pixel of `rect` into the G-buffer: the pixels are walked by 2x2 quads
// and batched per material, and the normal pipeline runs on SIMD lanes (bit-identical to
// resolvePixel on every target).
void resolveRect(const ResolveContext& ctx, const Rect& rect, GBuffer& gb);
// Whether the quad derivatives of `tri`'s pixels are used: by a texture of its material or by
// the G-buffer's derivative planes.
[[nodiscard]] bool needsDerivatives(const ResolveContext& ctx, std::uint32_t tri,
                                    const GBuffer& gb) noexcept;

} // namespace sandref
