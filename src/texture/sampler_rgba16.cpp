// The sampler's filtered lookups of RGBA16 textures, compiled for every SIMD target
// (sampler_kernels.h; the filtering is sampler_filter-inl.h's).
#include "sampler_kernels.h"

#include "sandref/core/dispatch.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/texture/sampler_rgba16.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep

#include <hwy/highway.h>

#include "sampler_filter-inl.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {

// The filtered lookups at either precision (core/dispatch.h): the double pipeline's weights,
// coordinates and sums in double, the texels float.
template <typename T>
void FilteredRgba16(const Texture& tex, const SamplerDesc& s, std::size_t n,
                    const LookupColumnsT<T>& c, T* const* out, int channels) {
    FilteredFormat<TexelFormat::RGBA16>(tex, s, n, c, out, channels);
}
SANDREF_PRECISION_KERNELS(FilteredRgba16);

} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sandref {

SANDREF_EXPORT_BY_PRECISION(FilteredRgba16);

void detail::filteredRgba16(const Texture& tex, const SamplerDesc& s, std::size_t n,
                            const LookupColumns& c, float* const* out, int channels) noexcept {
    SANDREF_DISPATCH_BY_PRECISION(float, FilteredRgba16)(tex, s, n, c, out, channels);
}

void detail::filteredRgba16(const Texture& tex, const SamplerDesc& s, std::size_t n,
                            const LookupColumnsT<double>& c, double* const* out,
                            int channels) noexcept {
    SANDREF_DISPATCH_BY_PRECISION(double, FilteredRgba16)(tex, s, n, c, out, channels);
}

} // namespace sandref
#endif
