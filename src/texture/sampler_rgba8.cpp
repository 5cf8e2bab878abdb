// The sampler's filtered lookups of RGBA8 textures (linear and sRGB), compiled for every SIMD
// target (sampler_kernels.h; the filtering is sampler_filter-inl.h's).
#include "sampler_kernels.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/texture/sampler_rgba8.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep

#include <hwy/highway.h>

#include "sampler_filter-inl.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {

void FilteredRgba8(const Texture& tex, const SamplerDesc& s, std::size_t n, const LookupColumns& c,
                   float* const* out, int channels) {
    FilteredFormat<TexelFormat::RGBA8>(tex, s, n, c, out, channels);
}
// The double pipeline's lookups: weights, coordinates and sums in double, the texels float.
void FilteredRgba8Double(const Texture& tex, const SamplerDesc& s, std::size_t n,
                         const LookupColumnsT<double>& c, double* const* out, int channels) {
    FilteredFormat<TexelFormat::RGBA8>(tex, s, n, c, out, channels);
}

} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sandref {

HWY_EXPORT(FilteredRgba8);
HWY_EXPORT(FilteredRgba8Double);

void detail::filteredRgba8(const Texture& tex, const SamplerDesc& s, std::size_t n,
                           const LookupColumns& c, float* const* out, int channels) noexcept {
    HWY_DYNAMIC_DISPATCH(FilteredRgba8)(tex, s, n, c, out, channels);
}

void detail::filteredRgba8(const Texture& tex, const SamplerDesc& s, std::size_t n,
                           const LookupColumnsT<double>& c, double* const* out,
                           int channels) noexcept {
    HWY_DYNAMIC_DISPATCH(FilteredRgba8Double)(tex, s, n, c, out, channels);
}

} // namespace sandref
#endif
