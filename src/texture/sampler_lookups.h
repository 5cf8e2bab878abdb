// The sampler's lookups in pair form (a Vec2 per coordinate and derivative, a Vec4 per result):
// entry points for the tests, which compare one lookup, a batch and every SIMD target bit for
// bit. They are built on sampleColumns (texture/sampler.h), the form the renderer calls,
// converting to columns and back 64 lookups at a time; nothing outside the tests calls them.
// Internal to the texture module and its tests (included as "src/texture/sampler_lookups.h").
#pragma once

#include <cstddef>

#include "sandref/core/types.h"
#include "sandref/texture/params.h"
#include "sandref/texture/texture.h"

namespace sandref {

// One lookup, filtered on the SIMD target chosen at run time (core/simd.h); every target
// returns the same bits (docs/performance.md, "Sampler (SIMD)").
[[nodiscard]] Vec4 sample(const Texture& tex, const SamplerDesc& s, Vec2 uv, Vec2 duvdx,
                          Vec2 duvdy) noexcept;

// The x, y, z of sample(), bit for bit, without filtering the fourth channel (for normal maps).
[[nodiscard]] Vec3 sampleRgb(const Texture& tex, const SamplerDesc& s, Vec2 uv, Vec2 duvdx,
                             Vec2 duvdy) noexcept;

// n lookups of one texture: out[k] = sample(tex, s, uv[k], duvdx[k], duvdy[k]) bit for bit,
// filtered a lane per lookup (many lookups per call fill the vectors).
void sampleBatch(const Texture& tex, const SamplerDesc& s, std::size_t n, const Vec2* uv,
                 const Vec2* duvdx, const Vec2* duvdy, Vec4* out) noexcept;
// The same with sampleRgb's values in x, y, z (w is 0).
void sampleRgbBatch(const Texture& tex, const SamplerDesc& s, std::size_t n, const Vec2* uv,
                    const Vec2* duvdx, const Vec2* duvdy, Vec4* out) noexcept;

// The double pipeline's lookups (`--precision double`, docs/accuracy.md): the same formulas,
// with the coordinates, footprint, level of detail, filter weights and sums in double and the
// texels as stored (decoded to float, then widened). log2 is the C library's.
void sampleBatch(const Texture& tex, const SamplerDesc& s, std::size_t n, const DVec2* uv,
                 const DVec2* duvdx, const DVec2* duvdy, DVec4* out) noexcept;
void sampleRgbBatch(const Texture& tex, const SamplerDesc& s, std::size_t n, const DVec2* uv,
                    const DVec2* duvdx, const DVec2* duvdy, DVec4* out) noexcept;

} // namespace sandref
