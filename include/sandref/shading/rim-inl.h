// Layer 3, rim lighting of spec §6, on Highway lanes (docs/shading.md, "Layer 3: rim"). The
// scalar rimFresnel (shading/rim.h) is this code at one lane (shading/terms.cpp).
//
// Declarations (D a tag of float or double lanes):
//   RimFresnel(d, NoV, power)   F_rim = powSafe(1 - sat(N.V), p_rim); bit-identical to
//                        rimFresnel; float against double rel error 32 u (1 + |ln S|)
//                        (docs/accuracy.md, "1. Float against double, term by term"). Any NoV (N.V
//                        < 0 gives the full rim), power >= 0.
//
// A per-target header: include it after <hwy/highway.h> (or foreach_target.h) inside the
// translation unit that instantiates it; its guard toggles with HWY_TARGET_TOGGLE.
#if defined(SANDREF_SHADING_RIM_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SANDREF_SHADING_RIM_INL_H_
#undef SANDREF_SHADING_RIM_INL_H_
#else
#define SANDREF_SHADING_RIM_INL_H_
#endif

#include <hwy/highway.h>

#include "sandref/core/vec3-inl.h"
#include "sandref/shading/pow-inl.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace lanes {

// F_rim = powSafe(1 - sat(N.V), p_rim) (spec §6).
template <class D>
HWY_INLINE VT<D> RimFresnel(D d, VT<D> NoV, hn::TFromD<D> power) {
    using T = hn::TFromD<D>;
    return PowSafe(d, MakePowBase(d, hn::Sub(hn::Set(d, T(1)), Sat(d, NoV))), power);
}

} // namespace lanes
} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#endif // include guard
