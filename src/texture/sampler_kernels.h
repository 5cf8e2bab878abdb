// The sampler's filtered lookups (Bilinear, Trilinear) of one texel format, dispatched to the
// SIMD target chosen at run time (core/simd.h). Each format's kernels are compiled for every
// target in their own translation unit (src/texture/sampler_<format>.cpp), so that the formats
// compile in parallel; the filtering itself is written once (sampler_filter-inl.h).
// tex has at least one non-empty level and tex.format is the function's format; channels 3
// leaves out[3] untouched, any other value filters all four channels.
#pragma once

#include <cstddef>

#include "sandref/texture/params.h"
#include "sandref/texture/sampler.h"
#include "sandref/texture/texture.h"

namespace sandref::detail {

void filteredR8(const Texture& tex, const SamplerDesc& s, std::size_t n, const LookupColumns& c,
                float* const* out, int channels) noexcept;
void filteredR8(const Texture& tex, const SamplerDesc& s, std::size_t n,
                const LookupColumnsT<double>& c, double* const* out, int channels) noexcept;
void filteredRgba8(const Texture& tex, const SamplerDesc& s, std::size_t n, const LookupColumns& c,
                   float* const* out, int channels) noexcept;
void filteredRgba8(const Texture& tex, const SamplerDesc& s, std::size_t n,
                   const LookupColumnsT<double>& c, double* const* out, int channels) noexcept;
void filteredRgba16(const Texture& tex, const SamplerDesc& s, std::size_t n, const LookupColumns& c,
                    float* const* out, int channels) noexcept;
void filteredRgba16(const Texture& tex, const SamplerDesc& s, std::size_t n,
                    const LookupColumnsT<double>& c, double* const* out, int channels) noexcept;
void filteredRgba32f(const Texture& tex, const SamplerDesc& s, std::size_t n,
                     const LookupColumns& c, float* const* out, int channels) noexcept;
void filteredRgba32f(const Texture& tex, const SamplerDesc& s, std::size_t n,
                     const LookupColumnsT<double>& c, double* const* out, int channels) noexcept;

} // namespace sandref::detail
