// shadePixel: the combination of shading/shade-inl.h at one lane of the static Highway target,
// for the tests and benchmarks that check one pixel against the formulas (src/shading/shader.cpp,
// float and double). Not part of the shading module's public API: the lighting pass and
// `sandref probe` run the lanes themselves (passes/lighting.h, shadeGBufferPixel).
#pragma once

#include <span>

#include "sandref/shading/shader.h"

namespace sandref {

template <typename T>
[[nodiscard]] ShadeResult<T>
shadePixel(const ShadeInput<T>& in, const MaterialTerms<T>& m, const Vec3T<T>& ambient,
           std::span<const LightSample<T>> lights, ShadeTrace<T>* trace = nullptr) noexcept;
// The same with the material's terms resolved from `p` for this one call.
template <typename T>
[[nodiscard]] ShadeResult<T>
shadePixel(const ShadeInput<T>& in, const ShadingParams& p, const Vec3T<T>& ambient,
           std::span<const LightSample<T>> lights, ShadeTrace<T>* trace = nullptr) noexcept;

} // namespace sandref
