// The sampler's filtered lookups of R8 textures (linear and sRGB), compiled for every SIMD target
// (sampler_kernels.h; the filtering is sampler_filter-inl.h's).
#include "sampler_kernels.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/texture/sampler_r8.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep

#include <hwy/highway.h>

#include "sampler_filter-inl.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {

void FilteredR8(const Texture& tex, const SamplerDesc& s, std::size_t n, const LookupColumns& c,
                float* const* out, int channels) {
    FilteredFormat<TexelFormat::R8>(tex, s, n, c, out, channels);
}
// The double pipeline's lookups: weights, coordinates and sums in double, the texels float.
void FilteredR8Double(const Texture& tex, const SamplerDesc& s, std::size_t n,
                      const LookupColumnsT<double>& c, double* const* out, int channels) {
    FilteredFormat<TexelFormat::R8>(tex, s, n, c, out, channels);
}

} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sandref {

HWY_EXPORT(FilteredR8);
HWY_EXPORT(FilteredR8Double);

void detail::filteredR8(const Texture& tex, const SamplerDesc& s, std::size_t n,
                        const LookupColumns& c, float* const* out, int channels) noexcept {
    HWY_DYNAMIC_DISPATCH(FilteredR8)(tex, s, n, c, out, channels);
}

void detail::filteredR8(const Texture& tex, const SamplerDesc& s, std::size_t n,
                        const LookupColumnsT<double>& c, double* const* out,
                        int channels) noexcept {
    HWY_DYNAMIC_DISPATCH(FilteredR8Double)(tex, s, n, c, out, channels);
}

} // namespace sandref
#endif
