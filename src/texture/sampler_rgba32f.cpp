// The sampler's filtered lookups of RGBA32F textures, compiled for every SIMD target
// (sampler_kernels.h; the filtering is sampler_filter-inl.h's).
#include "sampler_kernels.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/texture/sampler_rgba32f.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep

#include <hwy/highway.h>

#include "sampler_filter-inl.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {

void FilteredRgba32f(const Texture& tex, const SamplerDesc& s, std::size_t n,
                     const LookupColumns& c, float* const* out, int channels) {
    FilteredFormat<TexelFormat::RGBA32F>(tex, s, n, c, out, channels);
}
// The double pipeline's lookups: weights, coordinates and sums in double, the texels float.
void FilteredRgba32fDouble(const Texture& tex, const SamplerDesc& s, std::size_t n,
                           const LookupColumnsT<double>& c, double* const* out, int channels) {
    FilteredFormat<TexelFormat::RGBA32F>(tex, s, n, c, out, channels);
}

} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sandref {

HWY_EXPORT(FilteredRgba32f);
HWY_EXPORT(FilteredRgba32fDouble);

void detail::filteredRgba32f(const Texture& tex, const SamplerDesc& s, std::size_t n,
                             const LookupColumns& c, float* const* out, int channels) noexcept {
    HWY_DYNAMIC_DISPATCH(FilteredRgba32f)(tex, s, n, c, out, channels);
}

void detail::filteredRgba32f(const Texture& tex, const SamplerDesc& s, std::size_t n,
                             const LookupColumnsT<double>& c, double* const* out,
                             int channels) noexcept {
    HWY_DYNAMIC_DISPATCH(FilteredRgba32fDouble)(tex, s, n, c, out, channels);
}

} // namespace sandref
#endif
