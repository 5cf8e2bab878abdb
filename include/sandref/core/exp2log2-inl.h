// sandref's own exp2 and log2 for float, written once on Highway vectors and compiled for every
// SIMD target; the scalar functions of exp2log2.h are the same code at one lane. Only IEEE
// add, subtract, multiply, divide, comparisons and integer bit operations are used, each in a
// fixed order and never fused, so every target and the scalar path return the same bits.
// Accuracy, measured against the correctly rounded result (docs/performance.md, "exp2 and
// log2"), is within GLSL's precision requirement for both (3 + 2|x| ULP for exp2, 3 ULP or
// 2^-21 absolute for log2).
//
// A per-target header: include it after <hwy/highway.h> (or foreach_target.h) inside the
// translation unit that instantiates it; its guard toggles with HWY_TARGET_TOGGLE.
#if defined(SANDREF_CORE_EXP2LOG2_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SANDREF_CORE_EXP2LOG2_INL_H_
#undef SANDREF_CORE_EXP2LOG2_INL_H_
#else
#define SANDREF_CORE_EXP2LOG2_INL_H_
#endif

#include <cmath>

#include <hwy/highway.h>

#include "sandref/core/lanes-inl.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// 2^x. x is clamped to [-151, 129] (beyond it the result is 0 or +inf either way) and split
// as n + f, n = round-to-nearest(x), |f| <= 1/2 (exact); 2^f is the Taylor polynomial of
// degree 7 (truncation below 1e-8 relative) by Horner's rule, then scaled by 2^n as two
// exact powers of two so that results in the denormal range round once. NaN stays NaN.
template <class D, class V = hn::VFromD<D>>
HWY_INLINE V Exp2(D d, V x) {
    const hn::RebindToSigned<D> di;
    const V xc = hn::Min(hn::Max(x, hn::Set(d, -151.0f)), hn::Set(d, 129.0f));
    const V n = hn::Round(xc);
    const V f = hn::Sub(xc, n);
    static constexpr float kExp2Coeffs[] = {
        1.5252733804059838e-05f, 1.5403530393381606e-04f,
        1.3333558146428441e-03f, 9.6181291076284772e-03f,
        5.5504108664821576e-02f, 2.4022650695910071e-01f,
        6.9314718055994531e-01f, 1.0f,
    };
    const V p = Horner(d, f, kExp2Coeffs);
    // n in [-151, 129]: n1 = floor(n / 2) in [-76, 64] and n2 = n - n1 in [-75, 65] are both
    // exponents of normal floats.
    const auto ni = hn::ConvertTo(di, n);
    const auto n1 = hn::ShiftRight<1>(ni); // arithmetic shift: floor for negative n
    const auto n2 = hn::Sub(ni, n1);
    const auto bias = hn::Set(di, 127);
    const V s1 = hn::BitCast(d, hn::ShiftLeft<23>(hn::Add(n1, bias)));
    const V s2 = hn::BitCast(d, hn::ShiftLeft<23>(hn::Add(n2, bias)));
    const V r = hn::Mul(hn::Mul(p, s1), s2);
    return hn::IfThenElse(hn::IsNaN(x), x, r);
}

// log2(x). x = m 2^e with m in [sqrt(1/2), sqrt(2)) (denormals are scaled by 2^23 first);
// log2(m) = (2 / ln 2) atanh(t), t = (m - 1) / (m + 1), |t| <= 0.172, as the odd series up to
// t^9 (truncation below 3e-9 relative). Special values as IEEE: log2(0) = -inf, log2(+inf) =
// +inf, negative or NaN -> NaN.
template <class D, class V = hn::VFromD<D>>
HWY_INLINE V Log2(D d, V x) {
    const hn::RebindToSigned<D> di;
    using VI = hn::VFromD<decltype(di)>;
    const auto tiny = hn::Lt(x, hn::Set(d, 1.17549435e-38f)); // below the smallest normal
    const V xs = hn::IfThenElse(tiny, hn::Mul(x, hn::Set(d, 8388608.0f)), x);
    const VI bits = hn::BitCast(di, xs);
    VI e = hn::Sub(hn::ShiftRight<23>(bits), hn::Set(di, 127));
    e = hn::IfThenElse(hn::RebindMask(di, tiny), hn::Sub(e, hn::Set(di, 23)), e);
    V m = hn::BitCast(d, hn::Or(hn::And(bits, hn::Set(di, 0x007fffff)), hn::Set(di, 0x3f800000)));
    const auto big = hn::Ge(m, hn::Set(d, 1.41421356f));
    m = hn::IfThenElse(big, hn::Mul(m, hn::Set(d, 0.5f)), m);
    e = hn::IfThenElse(hn::RebindMask(di, big), hn::Add(e, hn::Set(di, 1)), e);
    const V one = hn::Set(d, 1.0f);
    const V t = hn::Div(hn::Sub(m, one), hn::Add(m, one));
    const V t2 = hn::Mul(t, t);
    static constexpr float kLog2Coeffs[] = {
        0.32059889797532520f, 0.41219858311113244f, 0.57707801635558531f,
        0.96179669392597568f, 2.8853900817779268f,
    };
    const V p = Horner(d, t2, kLog2Coeffs);
    V r = hn::Add(hn::ConvertTo(d, e), hn::Mul(t, p));
    // Special values, in this order: +inf, 0 (either sign), negative, NaN.
    const V inf = hn::Set(d, HUGE_VALF);
    r = hn::IfThenElse(hn::Eq(x, inf), inf, r);
    r = hn::IfThenElse(hn::Eq(x, hn::Zero(d)), hn::Neg(inf), r);
    const V nan = hn::BitCast(d, hn::Set(di, 0x7fc00000));
    r = hn::IfThenElse(hn::Lt(x, hn::Zero(d)), nan, r);
    return hn::IfThenElse(hn::IsNaN(x), x, r);
}

} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#endif
