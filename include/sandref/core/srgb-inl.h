// The 8-bit sRGB encode of core/srgb.h (encodeSrgb8Table) on Highway vectors, compiled for
// every SIMD target; the scalar encodeSrgb8Table is this code at one lane. Only integer bit
// operations, comparisons and table lookups are used, so every target returns the same codes.
//
// A per-target header: include it after <hwy/highway.h> (or foreach_target.h) inside the
// translation unit that instantiates it; its guard toggles with HWY_TARGET_TOGGLE.
#if defined(SANDREF_CORE_SRGB_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SANDREF_CORE_SRGB_INL_H_
#undef SANDREF_CORE_SRGB_INL_H_
#else
#define SANDREF_CORE_SRGB_INL_H_
#endif

#include <cstddef>
#include <cstdint>

#include <hwy/highway.h>

#include "sandref/core/srgb.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// The codes of x (as int32 lanes): one lookup of x's bucket (srgb8EncodeBuckets) gives the code
// c of the bucket's first float and where in the bucket code c + 1 starts; x at or above it is
// c + 1. x <= 0 and NaN give 0, x >= 1 and +inf 255 (the bucket of 1.0).
template <class D, class V = hn::VFromD<D>>
HWY_INLINE hn::VFromD<hn::RebindToSigned<D>> EncodeSrgb8(D d, V x, const Srgb8EncodeBuckets& t) {
    const hn::RebindToSigned<D> di;
    const auto bits = hn::BitCast(di, x);
    auto key = hn::ShiftRight<Srgb8EncodeBuckets::kShift>(bits);
    key = hn::Min(hn::Max(key, hn::Set(di, t.firstKey)), hn::Set(di, t.lastKey));
    const auto e = hn::GatherIndex(di, t.entry.data(), hn::Sub(key, hn::Set(di, t.firstKey)));
    const auto low = hn::And(bits, hn::Set(di, Srgb8EncodeBuckets::kLowMask));
    const auto below = hn::Lt(low, hn::And(e, hn::Set(di, Srgb8EncodeBuckets::kNextMask)));
    const auto code = hn::Add(hn::ShiftRight<Srgb8EncodeBuckets::kCodeShift>(e),
                              hn::IfThenZeroElse(below, hn::Set(di, 1)));
    return hn::IfThenElseZero(hn::RebindMask(di, hn::Gt(x, hn::Zero(d))), code);
}

// out[i] = the code of in[i] for i < n: full vectors, then the rest at one lane.
HWY_INLINE void EncodeSrgb8Row(const float* in, std::size_t n, std::uint8_t* out,
                               const Srgb8EncodeBuckets& t) {
    const hn::ScalableTag<float> d;
    const hn::Rebind<std::uint8_t, decltype(d)> d8;
    const std::size_t N = hn::Lanes(d);
    std::size_t i = 0;
    for (; i + N <= n; i += N) {
        hn::StoreU(hn::DemoteTo(d8, EncodeSrgb8(d, hn::LoadU(d, in + i), t)), d8, out + i);
    }
    const hn::CappedTag<float, 1> d1;
    const hn::Rebind<std::uint8_t, decltype(d1)> d81;
    for (; i < n; ++i) {
        hn::StoreU(hn::DemoteTo(d81, EncodeSrgb8(d1, hn::LoadU(d1, in + i), t)), d81, out + i);
    }
}

} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#endif
