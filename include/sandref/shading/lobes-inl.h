// Layers 2, 4 and 5, the specular lobes of spec §5, §7 and §10, on Highway lanes
// (docs/shading.md, "The specular lobes"). The scalar functions of shading/lobes.h and
// halfVector (shading/common.h) are this code at one lane (shading/terms.cpp).
//
// Declarations (D a tag of float or double lanes; every function is bit-identical to its
// scalar form; the float error against double is measured in docs/accuracy.md, "1. Float against
// double, term by term"):
//   LobeBase(d, c)       max(c, 0) as a PowBaseL, its log2 taken once. Any c.
//   SpecularLobe(d, base, e)   powSafe(max(c, 0), clamp(e, 0, 16384)); rel error
//                        2 u (1 + |ln S|). Any e (NaN -> 0).
//   BlinnPhongLobe(d, NoH, hValid, e)   valid(H) ? SpecularLobe : 0 (spec §5, §7).
//   ReflectLight(d, L, N, NoL)   R = reflect(-L, N) = -L + (2 N.L) N for a unit N; abs error 4 u.
//   HalfVector(d, L, V, valid)   H = safeNormalize(L + V, 0), `valid` = |L + V|^2 > 1e-12
//                        (spec §3, "L + V ~ 0"); abs and rel error 4 u. Any L, V.
//
// A per-target header: include it after <hwy/highway.h> (or foreach_target.h) inside the
// translation unit that instantiates it; its guard toggles with HWY_TARGET_TOGGLE.
#if defined(SANDREF_SHADING_LOBES_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SANDREF_SHADING_LOBES_INL_H_
#undef SANDREF_SHADING_LOBES_INL_H_
#else
#define SANDREF_SHADING_LOBES_INL_H_
#endif

#include <hwy/highway.h>

#include "sandref/core/vec3-inl.h"
#include "sandref/shading/common.h"
#include "sandref/shading/pow-inl.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace lanes {

// The base of a lobe, max(c, 0), with its log2 taken once.
template <class D>
HWY_INLINE PowBaseL<D> LobeBase(D d, VT<D> c) {
    return MakePowBase(d, PosPart(d, c));
}

// The lobe powSafe(max(c, 0), clamp(e, 0, 16384)) from its base.
template <class D>
HWY_INLINE VT<D> SpecularLobe(D d, const PowBaseL<D>& base, hn::TFromD<D> e) {
    return PowSafe(d, base, clampLobeExponent(e));
}

// S_gl, S_oc = valid(H) ? powSafe(max(N.H, 0), e) : 0.
template <class D>
HWY_INLINE VT<D> BlinnPhongLobe(D d, const PowBaseL<D>& NoH, MT<D> hValid, hn::TFromD<D> e) {
    return hn::IfThenElseZero(hValid, SpecularLobe(d, NoH, e));
}

// R = reflect(-L, N) = -L + (2 N.L) N.
template <class D>
HWY_INLINE V3T<D> ReflectLight(D d, const V3T<D>& L, const V3T<D>& N, VT<D> NoL) {
    using T = hn::TFromD<D>;
    return Add3(Neg3(L), SMul(hn::Mul(hn::Set(d, T(2)), NoL), N));
}

// H = normalize(L + V), 0 where |L + V|^2 <= 1e-12 (then `valid` is false).
template <class D>
HWY_INLINE V3T<D> HalfVector(D d, const V3T<D>& L, const V3T<D>& V, MT<D>& valid) {
    const VT<D> z = hn::Zero(d);
    return SafeNormalize(d, Add3(L, V), V3T<D>{z, z, z}, &valid);
}

} // namespace lanes
} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#endif // include guard
