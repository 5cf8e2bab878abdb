// powSafe of spec §1 on Highway lanes: exp2 and log2 per precision, a base with its log2 taken
// once, and the power (docs/shading.md, "Helpers"). The shading lobes and the rim raise to a
// power through it, and so does the detail-normal weight of the resolve (surface/normals-inl.h).
//
// Declarations (D a tag of float or double lanes; each is bit-identical to its scalar form in
// shading/common.h, which is this code at one lane; errors against double are measured in
// docs/accuracy.md, "1. Float against double, term by term"):
//   Exp2T(d, x), Log2T(d, x)   float: sandref's exp2/log2 (core/exp2log2-inl.h, within GLSL's
//                        3 + 2|x| and 3 ULP); double: the C library's, lane by lane. Any x.
//   PowBaseL<D>, MakePowBase(d, x)   log2(x) and x > 0 (false for NaN), as makePowBase. Any x.
//   PowSafe(d, base, e)  x <= 0 or NaN -> (e == 0 ? 1 : 0); e log2 x at or below
//                        kExp2ZeroBelow (float -150, double -1075) -> +0 without evaluating
//                        exp2; else exp2(e log2 x), denormals kept. e is one value for every
//                        lane (a material's exponent); any x, any finite e.
//
// A per-target header: include it after <hwy/highway.h> (or foreach_target.h) inside the
// translation unit that instantiates it; its guard toggles with HWY_TARGET_TOGGLE.
#if defined(SANDREF_SHADING_POW_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SANDREF_SHADING_POW_INL_H_
#undef SANDREF_SHADING_POW_INL_H_
#else
#define SANDREF_SHADING_POW_INL_H_
#endif

#include <cmath>

#include <hwy/highway.h>

#include "sandref/core/exp2log2-inl.h"
#include "sandref/core/lanes-inl.h"
#include "sandref/core/vec3-inl.h"
#include "sandref/shading/common.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace lanes {

// exp2 and log2: sandref's own for float (core/exp2log2-inl.h, the bits of exp2Float and
// log2Float), the C library's per lane for double.
template <class D>
HWY_INLINE VT<D> Exp2T(D d, VT<D> x) {
    if constexpr (sizeof(hn::TFromD<D>) == 4) {
        return Exp2(d, x);
    } else {
        return MapLanes(
            d, [](double v) { return std::exp2(v); }, x);
    }
}
template <class D>
HWY_INLINE VT<D> Log2T(D d, VT<D> x) {
    if constexpr (sizeof(hn::TFromD<D>) == 4) {
        return Log2(d, x);
    } else {
        return MapLanes(
            d, [](double v) { return std::log2(v); }, x);
    }
}

// A base x of powSafe with log2(x) taken once (scalar form PowBase in shading/common.h).
template <class D>
struct PowBaseL {
    VT<D> log2x;
    MT<D> positive; // x > 0 (false for NaN)
};

template <class D>
HWY_INLINE PowBaseL<D> MakePowBase(D d, VT<D> x) {
    return PowBaseL<D>{Log2T(d, x), hn::Gt(x, hn::Zero(d))};
}

// powSafe: x <= 0 (or NaN) -> (e == 0 ? 1 : 0); e log2 x at or below the exponent where exp2
// rounds to +0 -> 0 (exp2 is then not evaluated when no lane needs it); else exp2(e log2 x).
// `e` is one value for every lane (a material's exponent).
template <class D>
HWY_INLINE VT<D> PowSafe(D d, const PowBaseL<D>& x, hn::TFromD<D> e) {
    using T = hn::TFromD<D>;
    const VT<D> y = hn::Mul(hn::Set(d, e), x.log2x);
    const MT<D> under = hn::Le(y, hn::Set(d, kExp2ZeroBelow<T>));
    const MT<D> needExp = hn::AndNot(under, x.positive);
    VT<D> r = hn::Zero(d);
    if (!hn::AllFalse(d, needExp)) {
        r = hn::IfThenElseZero(needExp, Exp2T(d, y));
    }
    const VT<D> nonPositive = hn::Set(d, e == T(0) ? T(1) : T(0));
    return hn::IfThenElse(x.positive, r, nonPositive);
}

} // namespace lanes
} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#endif // include guard
