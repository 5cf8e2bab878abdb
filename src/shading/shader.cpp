// Explicit instantiations of the per-pixel combination (the definition is in the header so it
// can inline into the lighting loop; these make sure both precisions always compile under the
// project's strict flags and give non-inlining callers one shared copy).
#include "sandref/shading/shader.h"

namespace sandref {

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
