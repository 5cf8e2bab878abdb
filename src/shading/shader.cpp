// shadePixel for float and double: the combination of shading/shade-inl.h at one lane of the
// static (baseline) Highway target, the same code the lighting pass runs on full vectors.
#include "sandref/shading/detail/shade_pixel.h"

#include <hwy/highway.h>

#include "sandref/shading/shade-inl.h"

namespace sandref {

template <typename T>
ShadeResult<T> shadePixel(const ShadeInput<T>& in, const MaterialTerms<T>& m,
                          const Vec3T<T>& ambient, std::span<const LightSample<T>> lights,
                          ShadeTrace<T>* trace) noexcept {
    return HWY_NAMESPACE::lanes::ShadePixelOneLane(in, m, ambient, lights, trace);
}

template <typename T>
ShadeResult<T> shadePixel(const ShadeInput<T>& in, const ShadingParams& p, const Vec3T<T>& ambient,
                          std::span<const LightSample<T>> lights, ShadeTrace<T>* trace) noexcept {
    return shadePixel(in, materialTerms<T>(p), ambient, lights, trace);
}

template ShadeResult<float> shadePixel<float>(const ShadeInput<float>&, const ShadingParams&,
                                              const Vec3&, std::span<const LightSample<float>>,
                                              ShadeTrace<float>*) noexcept;
template ShadeResult<double> shadePixel<double>(const ShadeInput<double>&, const ShadingParams&,
                                                const DVec3&, std::span<const LightSample<double>>,
                                                ShadeTrace<double>*) noexcept;
template ShadeResult<float> shadePixel<float>(const ShadeInput<float>&, const MaterialTerms<float>&,
                                              const Vec3&, std::span<const LightSample<float>>,
                                              ShadeTrace<float>*) noexcept;
template ShadeResult<double> shadePixel<double>(const ShadeInput<double>&,
                                                const MaterialTerms<double>&, const DVec3&,
                                                std::span<const LightSample<double>>,
                                                ShadeTrace<double>*) noexcept;

} // namespace sandref
