// sandref's exp2 and log2 for float, one lane of the vector code in exp2log2-inl.h, so the
// scalar path, the SIMD kernels and the probe return the same bits (docs/performance.md,
// "exp2 and log2"). The double versions of the shading terms use the C library's.
#pragma once

#include <cstddef>

namespace sandref {

[[nodiscard]] float exp2Float(float x) noexcept;
[[nodiscard]] float log2Float(float x) noexcept;

// out[i] = exp2Float(in[i]) / log2Float(in[i]) for i < n, on the dispatched SIMD target
// (core/simd.h): for tests and benchmarks of the vector code.
void exp2FloatBatch(const float* in, float* out, std::size_t n);
void log2FloatBatch(const float* in, float* out, std::size_t n);

} // namespace sandref
