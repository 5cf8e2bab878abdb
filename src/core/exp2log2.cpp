#include "sandref/core/exp2log2.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/core/exp2log2.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep

#include <hwy/highway.h>

#include "sandref/core/exp2log2-inl.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {

void Exp2Batch(const float* in, float* out, std::size_t n) {
    ApplyBatch([](auto d, auto v) { return Exp2(d, v); }, out, n, in);
}

void Log2Batch(const float* in, float* out, std::size_t n) {
    ApplyBatch([](auto d, auto v) { return Log2(d, v); }, out, n, in);
}

} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sandref {

HWY_EXPORT(Exp2Batch);
HWY_EXPORT(Log2Batch);

// The scalar functions run the static (baseline) target's code at one lane.
float exp2Float(float x) noexcept {
    const hwy::HWY_NAMESPACE::CappedTag<float, 1> d;
    return hwy::HWY_NAMESPACE::GetLane(HWY_NAMESPACE::Exp2(d, hwy::HWY_NAMESPACE::Set(d, x)));
}

float log2Float(float x) noexcept {
    const hwy::HWY_NAMESPACE::CappedTag<float, 1> d;
    return hwy::HWY_NAMESPACE::GetLane(HWY_NAMESPACE::Log2(d, hwy::HWY_NAMESPACE::Set(d, x)));
}

void exp2FloatBatch(const float* in, float* out, std::size_t n) {
    HWY_DYNAMIC_DISPATCH(Exp2Batch)(in, out, n);
}

void log2FloatBatch(const float* in, float* out, std::size_t n) {
    HWY_DYNAMIC_DISPATCH(Log2Batch)(in, out, n);
}

} // namespace sandref
#endif
