// The 3-vector algebra of sandref's Highway kernels: a 3-vector per lane (V3, one vector per
// component) and its operations, written once for the shading terms (shading/shade-inl.h) and
// the normal operations of the resolve (surface/normals-inl.h). The scalar forms are
// core/vec3.h's (dot3, safeNormalize) and core/math.h's (sat); In1 and Lane0 carry a scalar into
// one lane and back, so a scalar function can be the lane function at one lane.
//
// Declarations (V is a vector of float or double lanes, D its tag, M its mask; every function
// is exact: the IEEE operations of the formula in its written order, Mul then Add, never a
// fused MulAdd, exact Div and Sqrt):
//   V3<V>, V3T<D>        a 3-vector per lane; VT<D> and MT<D> name a tag's vector and mask
//   Set3(d, v)           the scalar Vec3T v in every lane
//   Add3, Sub3, Mul3     per component a + b, a - b, a * b
//   MulS(a, s), SMul(s, a), DivS(a, s)   a * s, s * a, a / s for a per-lane scalar s
//   Neg3(a)              -a (the sign of every component flipped, also of 0 and NaN)
//   Select3(m, a, b)     m ? a : b per lane;  Zero3Unless(m, a)   m ? a : +0
//   Dot3(a, b)           (ax bx + ay by) + az bz, as dot3
//   Sat(d, x)            x > 0 ? (x < 1 ? x : 1) : 0, as sat (NaN -> 0)
//   PosPart(d, x)        x > 0 ? x : 0 (NaN -> 0), std::max(x, 0) of the spec's formulas
//   SafeNormalize(d, v, fb, valid)   spec §1 safeNormalize, as safeNormalize: fb where
//                        !(v.v > 1e-12) (also for NaN), else v * (1 / sqrt(v.v)); any input
//   Lane1<T>, In1(v), Lane0(v), Lane0(d, m)   one lane of the static target: a scalar or Vec3T
//                        in, lane 0 of a vector, V3 or mask out
//
// A per-target header: include it after <hwy/highway.h> (or foreach_target.h) inside the
// translation unit that instantiates it; its guard toggles with HWY_TARGET_TOGGLE.
#if defined(SANDREF_CORE_VEC3_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SANDREF_CORE_VEC3_INL_H_
#undef SANDREF_CORE_VEC3_INL_H_
#else
#define SANDREF_CORE_VEC3_INL_H_
#endif

#include <type_traits>

#include <hwy/highway.h>

#include "sandref/core/types.h"
#include "sandref/core/vec3.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace lanes {
namespace hn = hwy::HWY_NAMESPACE;

template <class V>
struct V3 {
    V x, y, z;
};

template <class D>
using VT = hn::VFromD<D>;
template <class D>
using MT = decltype(hn::FirstN(D(), 0));
template <class D>
using V3T = V3<VT<D>>;

template <class D, typename T>
HWY_INLINE V3T<D> Set3(D d, const Vec3T<T>& v) {
    return {hn::Set(d, v.x), hn::Set(d, v.y), hn::Set(d, v.z)};
}
template <class V>
HWY_INLINE V3<V> Add3(const V3<V>& a, const V3<V>& b) {
    return {hn::Add(a.x, b.x), hn::Add(a.y, b.y), hn::Add(a.z, b.z)};
}
template <class V>
HWY_INLINE V3<V> Sub3(const V3<V>& a, const V3<V>& b) {
    return {hn::Sub(a.x, b.x), hn::Sub(a.y, b.y), hn::Sub(a.z, b.z)};
}
template <class V>
HWY_INLINE V3<V> Mul3(const V3<V>& a, const V3<V>& b) { // per component
    return {hn::Mul(a.x, b.x), hn::Mul(a.y, b.y), hn::Mul(a.z, b.z)};
}
template <class V>
HWY_INLINE V3<V> MulS(const V3<V>& a, V s) { // a * s
    return {hn::Mul(a.x, s), hn::Mul(a.y, s), hn::Mul(a.z, s)};
}
template <class V>
HWY_INLINE V3<V> SMul(V s, const V3<V>& a) { // s * a
    return {hn::Mul(s, a.x), hn::Mul(s, a.y), hn::Mul(s, a.z)};
}
template <class V>
HWY_INLINE V3<V> DivS(const V3<V>& a, V s) {
    return {hn::Div(a.x, s), hn::Div(a.y, s), hn::Div(a.z, s)};
}
template <class V>
HWY_INLINE V3<V> Neg3(const V3<V>& a) {
    return {hn::Neg(a.x), hn::Neg(a.y), hn::Neg(a.z)};
}
template <class M, class V>
HWY_INLINE V3<V> Select3(M m, const V3<V>& a, const V3<V>& b) {
    return {hn::IfThenElse(m, a.x, b.x), hn::IfThenElse(m, a.y, b.y), hn::IfThenElse(m, a.z, b.z)};
}
template <class M, class V>
HWY_INLINE V3<V> Zero3Unless(M m, const V3<V>& a) { // m ? a : +0
    return {hn::IfThenElseZero(m, a.x), hn::IfThenElseZero(m, a.y), hn::IfThenElseZero(m, a.z)};
}

// dot(a, b) summed left to right: (ax*bx + ay*by) + az*bz.
template <class V>
HWY_INLINE V Dot3(const V3<V>& a, const V3<V>& b) {
    return hn::Add(hn::Add(hn::Mul(a.x, b.x), hn::Mul(a.y, b.y)), hn::Mul(a.z, b.z));
}

// sat(x) = x > 0 ? (x < 1 ? x : 1) : 0 (NaN -> 0).
template <class D>
HWY_INLINE VT<D> Sat(D d, VT<D> x) {
    const VT<D> one = hn::Set(d, hn::TFromD<D>(1));
    return hn::IfThenElseZero(hn::Gt(x, hn::Zero(d)), hn::IfThenElse(hn::Lt(x, one), x, one));
}

// max(a, 0) as `a > 0 ? a : 0` (NaN -> 0).
template <class D>
HWY_INLINE VT<D> PosPart(D d, VT<D> a) {
    return hn::IfThenElseZero(hn::Gt(a, hn::Zero(d)), a);
}

// safeNormalize(v, fb): !(v.v > 1e-12) -> fb, else v * (1 / sqrt(v.v)); `valid` gets the test.
template <class D>
HWY_INLINE V3T<D> SafeNormalize(D d, const V3T<D>& v, const V3T<D>& fb, MT<D>* valid = nullptr) {
    using T = hn::TFromD<D>;
    const VT<D> len2 = Dot3(v, v);
    const MT<D> ok = hn::Gt(len2, hn::Set(d, kNormalizeEps<T>));
    if (valid != nullptr) {
        *valid = ok;
    }
    const VT<D> inv = hn::Div(hn::Set(d, T(1)), hn::Sqrt(len2));
    return Select3(ok, MulS(v, inv), fb);
}

// ---- one lane ------------------------------------------------------------------------------

// The scalar forms of the lane functions (shading/terms.cpp, surface/normals.cpp) run them on
// one lane of the static target: In1 makes the lane, Lane0 reads it back.
template <typename T>
using Lane1 = hn::CappedTag<T, 1>;

template <typename T>
HWY_INLINE V3T<Lane1<T>> In1(const Vec3T<T>& v) {
    return Set3(Lane1<T>(), v);
}

// (auto: the return type of this overload is never formed for a Vec3T argument.)
template <typename T>
HWY_INLINE auto In1(T v) {
    static_assert(std::is_floating_point_v<T>);
    return hn::Set(Lane1<T>(), v);
}

template <class D>
HWY_INLINE Vec3T<hn::TFromD<D>> Lane0(const V3T<D>& v) {
    return Vec3T<hn::TFromD<D>>(hn::GetLane(v.x), hn::GetLane(v.y), hn::GetLane(v.z));
}

template <class D>
HWY_INLINE bool Lane0(D d, MT<D> m) {
    return !hn::AllFalse(d, hn::And(m, hn::FirstN(d, 1)));
}

} // namespace lanes
} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#endif // include guard
