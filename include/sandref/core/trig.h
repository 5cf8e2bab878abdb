// sandref's sin and atan2 for float, one lane of the vector code in trig-inl.h, so the scalar
// path, the SIMD kernels and the probe return the same bits (docs/performance.md, "sin and
// atan2"). The double versions of the terms that use them keep the C library's.
#pragma once

#include <cstddef>

namespace sandref {

// sin(x) for |x| <= pi; atan2(y, x) for finite arguments.
[[nodiscard]] float sinFloat(float x) noexcept;
[[nodiscard]] float atan2Float(float y, float x) noexcept;

// out[i] = sinFloat(in[i]) / atan2Float(y[i], x[i]) for i < n, on the dispatched SIMD target
// (core/simd.h): for tests and benchmarks of the vector code.
void sinFloatBatch(const float* in, float* out, std::size_t n);
void atan2FloatBatch(const float* y, const float* x, float* out, std::size_t n);

} // namespace sandref
