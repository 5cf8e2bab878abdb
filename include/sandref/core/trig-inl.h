// sandref's own sin and atan2 for float, written once on Highway vectors and compiled for every
// SIMD target; the scalar functions of trig.h are the same code at one lane. They exist for the
// slerp of the detail normals (spec §8.2), which the resolve runs on lanes: the C library's
// sinf/atan2f have no vector form that returns the same bits on every target. Only IEEE add,
// subtract, multiply, divide and comparisons are used, in a fixed order and never fused, so
// every target and the scalar path agree bit for bit. Accuracy against the correctly rounded
// result is measured by test_trig.cpp and listed in docs/performance.md ("sin and atan2").
//
// SinT / Atan2T pick sandref's float code for float lanes and the C library's, lane by lane,
// for double (the double pipeline keeps libm, as Exp2T / Log2T do in shading/shade-inl.h).
//
// A per-target header: include it after <hwy/highway.h> (or foreach_target.h) inside the
// translation unit that instantiates it; its guard toggles with HWY_TARGET_TOGGLE.
#if defined(SANDREF_CORE_TRIG_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SANDREF_CORE_TRIG_INL_H_
#undef SANDREF_CORE_TRIG_INL_H_
#else
#define SANDREF_CORE_TRIG_INL_H_
#endif

#include <cmath>
#include <cstddef>

#include <hwy/highway.h>

#include "sandref/core/lanes-inl.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// pi, pi/2 and pi/4 as a float plus the float nearest to the remainder (hi + lo is pi to about
// 2^-48 relative), so that pi - x and pi/2 - r lose nothing to the rounding of the constant.
inline constexpr float kPiHi = 3.141592741e+00f, kPiLo = -8.742277657e-08f;
inline constexpr float kPiO2Hi = 1.570796371e+00f, kPiO2Lo = -4.371138829e-08f;
inline constexpr float kPiO4Hi = 7.853981853e-01f, kPiO4Lo = -2.185569414e-08f;

// sin(x) for |x| <= pi (beyond it the result is unspecified). a = |x| is reduced to [0, pi/4]
// by one subtraction, exact by Sterbenz's lemma, and one rounding of the two-part constant's
// low word: a <= pi/4: sin(a); a <= pi/2: cos(pi/2 - a); a <= 3pi/4: cos(a - pi/2); else
// sin(pi - a). On [0, pi/4] the Taylor series of sin (to r^13) and cos (to r^14) truncate below
// 3e-14; they are evaluated as r + r (z q(z)) and 1 + z q(z), z = r^2, q by Horner's rule. The
// sign of x is put back at the end, so sin(-0) = -0. NaN stays NaN.
template <class D, class V = hn::VFromD<D>>
HWY_INLINE V SinF(D d, V x) {
    const V ax = hn::Abs(x);
    const auto above1 = hn::Gt(ax, hn::Set(d, kPiO4Hi));
    const auto above2 = hn::Gt(ax, hn::Set(d, kPiO2Hi));
    const auto above3 = hn::Gt(ax, hn::Set(d, 2.356194496e+00f)); // 3pi/4 rounded
    const V r1 = hn::Add(hn::Sub(hn::Set(d, kPiO2Hi), ax), hn::Set(d, kPiO2Lo));
    const V r2 = hn::Sub(hn::Sub(ax, hn::Set(d, kPiO2Hi)), hn::Set(d, kPiO2Lo));
    const V r3 = hn::Add(hn::Sub(hn::Set(d, kPiHi), ax), hn::Set(d, kPiLo));
    const V a =
        hn::IfThenElse(above3, r3, hn::IfThenElse(above2, r2, hn::IfThenElse(above1, r1, ax)));
    const auto useCos = hn::AndNot(above3, above1);
    const V z = hn::Mul(a, a);
    static constexpr float kSinCoeffs[] = {
        1.60590438368216133e-10f,  -2.50521083854417202e-08f, 2.75573192239858925e-06f,
        -1.98412698412698413e-04f, 8.33333333333333322e-03f,  -1.66666666666666657e-01f,
    };
    const V qs = Horner(d, z, kSinCoeffs);
    static constexpr float kCosCoeffs[] = {
        -1.14707455977297245e-11f, 2.08767569878681002e-09f,  -2.75573192239858883e-07f,
        2.48015873015873016e-05f,  -1.38888888888888894e-03f, 4.16666666666666644e-02f,
        -5.00000000000000000e-01f,
    };
    const V qc = Horner(d, z, kCosCoeffs);
    const V sinA = hn::Add(a, hn::Mul(a, hn::Mul(z, qs)));
    const V cosA = hn::Add(hn::Set(d, 1.0f), hn::Mul(z, qc));
    return hn::CopySign(hn::IfThenElse(useCos, cosA, sinA), x);
}

// atan(t) for t in [0, 1]: above tan(pi/8) it is pi/4 + atan((t - 1) / (t + 1)); on
// |u| <= tan(pi/8) the Taylor series u - u^3/3 + ... + u^21/21 (truncation below 7e-11)
// as u + u (z q(z)).
template <class D, class V = hn::VFromD<D>>
HWY_INLINE V AtanUnitF(D d, V t) {
    const V one = hn::Set(d, 1.0f);
    const auto high = hn::Gt(t, hn::Set(d, 4.142135680e-01f));
    const V u = hn::IfThenElse(high, hn::Div(hn::Sub(t, one), hn::Add(t, one)), t);
    const V z = hn::Mul(u, u);
    static constexpr float kAtanCoeffs[] = {
        4.76190476190476164e-02f,  -5.26315789473684181e-02f, 5.88235294117647051e-02f,
        -6.66666666666666657e-02f, 7.69230769230769273e-02f,  -9.09090909090909116e-02f,
        1.11111111111111105e-01f,  -1.42857142857142849e-01f, 2.00000000000000011e-01f,
        -3.33333333333333315e-01f,
    };
    const V q = Horner(d, z, kAtanCoeffs);
    const V a = hn::Add(u, hn::Mul(u, hn::Mul(z, q)));
    return hn::IfThenElse(high, hn::Add(hn::Add(hn::Set(d, kPiO4Lo), a), hn::Set(d, kPiO4Hi)), a);
}

// atan2(y, x) in [-pi, pi] for finite y, x: t = min(|x|, |y|) / max(|x|, |y|) in [0, 1],
// a = atan(t), then pi/2 - a (|y| > |x|, x >= 0), pi/2 + a (|y| > |x|, x < 0) or pi - a
// (|y| <= |x|, x < 0) with the two-part constants, and the sign of y. atan2(+-0, +-0) is +-0 (IEEE
// gives +-pi for x = -0; slerp never asks); NaN in either argument gives NaN.
template <class D, class V = hn::VFromD<D>>
HWY_INLINE V Atan2F(D d, V y, V x) {
    const V ax = hn::Abs(x), ay = hn::Abs(y);
    const auto swap = hn::Gt(ay, ax);
    const V num = hn::IfThenElse(swap, ax, ay);
    const V den = hn::IfThenElse(swap, ay, ax);
    const auto bothZero = hn::Eq(den, hn::Zero(d));
    const V t = hn::IfThenElseZero(hn::Not(bothZero), hn::Div(num, den));
    // Each case adds the low word first and the high word last: one rounding of note.
    const V a = AtanUnitF(d, t);
    const auto negX = hn::Lt(x, hn::Zero(d));
    const V rSwap = hn::Add(
        hn::IfThenElse(negX, hn::Add(hn::Set(d, kPiO2Lo), a), hn::Sub(hn::Set(d, kPiO2Lo), a)),
        hn::Set(d, kPiO2Hi));
    const V rNeg = hn::Add(hn::Sub(hn::Set(d, kPiLo), a), hn::Set(d, kPiHi));
    V r = hn::IfThenElse(swap, rSwap, hn::IfThenElse(negX, rNeg, a));
    r = hn::CopySign(r, y);
    const auto nan = hn::Or(hn::IsNaN(x), hn::IsNaN(y));
    return hn::IfThenElse(nan, hn::Add(x, y), r);
}

// Float lanes: the functions above. Double lanes: the C library's, lane by lane.
template <class D>
HWY_INLINE hn::VFromD<D> SinT(D d, hn::VFromD<D> x) {
    if constexpr (sizeof(hn::TFromD<D>) == 4) {
        return SinF(d, x);
    } else {
        return MapLanes(
            d, [](double v) { return std::sin(v); }, x);
    }
}

template <class D>
HWY_INLINE hn::VFromD<D> Atan2T(D d, hn::VFromD<D> y, hn::VFromD<D> x) {
    if constexpr (sizeof(hn::TFromD<D>) == 4) {
        return Atan2F(d, y, x);
    } else {
        return MapLanes(
            d, [](double a, double b) { return std::atan2(a, b); }, y, x);
    }
}

} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#endif // include guard
