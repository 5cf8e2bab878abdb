// The scalar and batch entry points of sandref's sin and atan2 (core/trig.h).
#include "sandref/core/trig.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/core/trig.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep

#include <hwy/highway.h>

#include "sandref/core/trig-inl.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {

void SinBatch(const float* in, float* out, std::size_t n) {
    ApplyBatch([](auto d, auto v) { return SinF(d, v); }, out, n, in);
}

void Atan2Batch(const float* y, const float* x, float* out, std::size_t n) {
    ApplyBatch([](auto d, auto vy, auto vx) { return Atan2F(d, vy, vx); }, out, n, y, x);
}

} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sandref {

HWY_EXPORT(SinBatch);
HWY_EXPORT(Atan2Batch);

// The scalar functions run the static (baseline) target's code at one lane.
float sinFloat(float x) noexcept {
    namespace hn = hwy::HWY_NAMESPACE;
    const hn::CappedTag<float, 1> d;
    return hn::GetLane(HWY_NAMESPACE::SinF(d, hn::Set(d, x)));
}

float atan2Float(float y, float x) noexcept {
    namespace hn = hwy::HWY_NAMESPACE;
    const hn::CappedTag<float, 1> d;
    return hn::GetLane(HWY_NAMESPACE::Atan2F(d, hn::Set(d, y), hn::Set(d, x)));
}

void sinFloatBatch(const float* in, float* out, std::size_t n) {
    HWY_DYNAMIC_DISPATCH(SinBatch)(in, out, n);
}

void atan2FloatBatch(const float* y, const float* x, float* out, std::size_t n) {
    HWY_DYNAMIC_DISPATCH(Atan2Batch)(y, x, out, n);
}

} // namespace sandref
#endif
