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

// T is float, or double for the double pipeline (`--precision double`, docs/accuracy.md).
template <typename T>
struct QuadDerivativesT {
    Vec2T<T> dx{T(0)}, dy{T(0)}; // of the mapping coordinate (metres)
};
using QuadDerivatives = QuadDerivativesT<float>;

// Everything the geometry pass writes for one pixel.
template <typename T>
struct PixelSurfaceT {
    std::uint16_t material = 0;
    T depth = T(1), viewDepth = T(0);
    Vec2T<T> uv{T(0)}, duvdx{T(0)}, duvdy{T(0)};
    Vec3T<T> geoNormal{T(0), T(1), T(0)}, normal{T(0), T(1), T(0)};
    Vec3T<T> albedo{T(1)};
    T sand = T(1), roughness = T(1), metalness = T(0), sparkle = T(0);
};
using PixelSurface = PixelSurfaceT<float>;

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

[[nodiscard]] QuadDerivatives quadDerivatives(const ResolveContext& ctx, std::uint32_t tri, int x,
                                              int y) noexcept;
[[nodiscard]] PixelSurface resolvePixel(const ResolveContext& ctx, std::uint32_t tri, int x, int y,
                                        const QuadDerivatives& d, ResolveTrace* trace) noexcept;
// Resolves every covered pixel of `rect` into the G-buffer: the pixels are walked by 2x2 quads
// and batched per material, and the normal pipeline runs on SIMD lanes (bit-identical to
// resolvePixel on every target). The planes that hold a constant of the pixel's material
// (roughness, metalness, materialId, sandMask) are written for every pixel of `rect`, covered or
// not (GBufferT::fillRect may leave them out); the other planes only at covered pixels.
void resolveRect(const ResolveContext& ctx, const Rect& rect, GBuffer& gb);
// The same resolve in double (the double pipeline): the interpolation weights, attributes,
// derivatives, texture lookups (sampler.h's double overloads) and the normal pipeline in double;
// the vertex data, the set-up triangles and the stored texels are as they are.
void resolveRect(const ResolveContext& ctx, const Rect& rect, GBufferT<double>& gb);
// Whether the quad derivatives of `tri`'s pixels are used: by a texture of its material or by
// the G-buffer's derivative planes.
[[nodiscard]] bool needsDerivatives(const ResolveContext& ctx, std::uint32_t tri,
                                    const GBufferLayout& layout) noexcept;
[[nodiscard]] inline bool needsDerivatives(const ResolveContext& ctx, std::uint32_t tri,
                                           const GBuffer& gb) noexcept {
    return needsDerivatives(ctx, tri, gb.layout);
}

} // namespace sandref
