// The normal operations of spec §8 (surface/normals.h) written once on Highway lanes: the
// world-planar and mesh tangent frames, the decode of a normal-map texel, slerp, reoriented
// normal mapping, the detail/glitter composition and the tangent-to-world transform. The
// resolve (surface/surface_lanes.cpp) runs them on full vectors of pixels; the scalar functions of
// normals.h are the same code at one lane, for float and double.
//
// The rules of the shading lanes (shading/shade-inl.h) hold: each operation is the IEEE operation
// of the formula in its written order (no MulAdd), `?:` becomes a select, and lanes a case does not
// take may compute NaN that the select discards. Float lanes use sandref's sin/atan2
// (core/trig-inl.h), double lanes the C library's.
//
// A per-target header: include it after <hwy/highway.h> (or foreach_target.h) inside the
// translation unit that instantiates it; its guard toggles with HWY_TARGET_TOGGLE.
#if defined(SANDREF_SURFACE_NORMALS_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SANDREF_SURFACE_NORMALS_INL_H_
#undef SANDREF_SURFACE_NORMALS_INL_H_
#else
#define SANDREF_SURFACE_NORMALS_INL_H_
#endif

#include <hwy/highway.h>

#include "sandref/core/trig-inl.h"
#include "sandref/core/vec3-inl.h"
#include "sandref/shading/pow-inl.h"
#include "sandref/surface/normals.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace lanes {

template <class V>
HWY_INLINE V3<V> Cross3(const V3<V>& a, const V3<V>& b) {
    return {hn::Sub(hn::Mul(a.y, b.z), hn::Mul(a.z, b.y)),
            hn::Sub(hn::Mul(a.z, b.x), hn::Mul(a.x, b.z)),
            hn::Sub(hn::Mul(a.x, b.y), hn::Mul(a.y, b.x))};
}

// mix(a, b, t) = a + t (b - a), t per lane.
template <class V>
HWY_INLINE V3<V> Mix3(const V3<V>& a, const V3<V>& b, V t) {
    return Add3(a, SMul(t, Sub3(b, a)));
}

template <class D>
struct FrameL {
    V3T<D> tangent, bitangent;
};

// worldPlanarFrame (spec §8.1) of the front-face normal n.
template <class D>
HWY_INLINE FrameL<D> WorldPlanarFrame(D d, const V3T<D>& n) {
    using T = hn::TFromD<D>;
    const VT<D> zero = hn::Zero(d);
    FrameL<D> f;
    f.tangent = SafeNormalize(d, V3T<D>{n.y, hn::Neg(n.x), zero}, Set3(d, Vec3T<T>(1, 0, 0)));
    f.bitangent = Cross3(n, f.tangent);
    const MT<D> flip = hn::Lt(Dot3(f.bitangent, V3T<D>{zero, hn::Neg(n.z), n.y}), zero);
    f.bitangent = Select3(flip, Neg3(f.bitangent), f.bitangent);
    return f;
}

// The mesh-UV frame (spec §8.1): T = Gram-Schmidt of the interpolated tangent t against N,
// B = cross(N, T) * sign.
template <class D>
HWY_INLINE FrameL<D> MeshTangentFrame(D d, const V3T<D>& N, const V3T<D>& t, VT<D> sign) {
    using T = hn::TFromD<D>;
    FrameL<D> f;
    f.tangent = SafeNormalize(d, Sub3(t, MulS(N, Dot3(N, t))), Set3(d, Vec3T<T>(1, 0, 0)));
    f.bitangent = MulS(Cross3(N, f.tangent), sign);
    return f;
}

// decodeNormal: safeNormalize(2c - 1, +z).
template <class D>
HWY_INLINE V3T<D> DecodeNormal(D d, const V3T<D>& c) {
    using T = hn::TFromD<D>;
    const VT<D> two = hn::Set(d, T(2)), one = hn::Set(d, T(1));
    const V3T<D> v{hn::Sub(hn::Mul(two, c.x), one), hn::Sub(hn::Mul(two, c.y), one),
                   hn::Sub(hn::Mul(two, c.z), one)};
    return SafeNormalize(d, v, Set3(d, Vec3T<T>(0, 0, 1)));
}

// slerp(a, b, t) of unit vectors (spec §8.2), every case of the scalar form as a select; the
// trigonometric case is evaluated only when a lane needs it.
template <class D>
HWY_INLINE V3T<D> Slerp(D d, const V3T<D>& a, const V3T<D>& b, VT<D> tIn) {
    using T = hn::TFromD<D>;
    const VT<D> t = Sat(d, tIn);
    const VT<D> one = hn::Set(d, T(1));
    const MT<D> t0 = hn::Eq(t, hn::Zero(d));
    const MT<D> t1 = hn::Eq(t, one);
    const VT<D> dd = Dot3(a, b);
    const MT<D> nearA = hn::Gt(dd, hn::Set(d, kSlerpNlerpDot<T>));
    const MT<D> antipodal = hn::Lt(dd, hn::Set(d, kSlerpAntipodalDot<T>));
    const MT<D> endpoint = hn::Or(t0, t1);
    V3T<D> r = Select3(hn::Lt(t, hn::Set(d, T(0.5))), a, b); // the antipodal rule
    if (!hn::AllFalse(d, hn::AndNot(endpoint, nearA))) {
        r = Select3(nearA, SafeNormalize(d, Mix3(a, b, t), a), r);
    }
    const MT<D> general = hn::Not(hn::Or(endpoint, hn::Or(nearA, antipodal)));
    if (!hn::AllFalse(d, general)) {
        const VT<D> omega = Atan2T(d, hn::Sqrt(Dot3(Cross3(a, b), Cross3(a, b))), dd);
        const VT<D> s = SinT(d, omega);
        const VT<D> sa = SinT(d, hn::Mul(hn::Sub(one, t), omega));
        const VT<D> sb = SinT(d, hn::Mul(t, omega));
        const V3T<D> g = DivS(Add3(SMul(sa, a), SMul(sb, b)), s);
        r = Select3(general, g, r);
    }
    r = Select3(t1, b, r);
    return Select3(t0, a, r);
}

// Reoriented normal mapping (spec §8.3): detail rotated by the rotation taking +z to base.
template <class D>
HWY_INLINE V3T<D> Rnm(D d, const V3T<D>& base, const V3T<D>& detail) {
    using T = hn::TFromD<D>;
    const VT<D> zero = hn::Zero(d);
    const V3T<D> t{hn::Add(base.x, zero), hn::Add(base.y, zero), hn::Add(base.z, hn::Set(d, T(1)))};
    const V3T<D> u{hn::Neg(detail.x), hn::Neg(detail.y), detail.z};
    const V3T<D> r = SafeNormalize(d, Sub3(DivS(MulS(t, Dot3(t, u)), t.z), u), base);
    return Select3(hn::Lt(t.z, hn::Set(d, T(1e-4))), base, r);
}

// composeShadingNormal (spec §8.3); s = steepness per lane, p_s, k_d, k_g one per material.
template <class D>
HWY_INLINE V3T<D> ComposeShadingNormal(D d, const V3T<D>& nSmall, const V3T<D>& nWavy,
                                       const V3T<D>& nGlitter, VT<D> s, hn::TFromD<D> ps,
                                       hn::TFromD<D> kd, hn::TFromD<D> kg) {
    using T = hn::TFromD<D>;
    const V3T<D> z = Set3(d, Vec3T<T>(0, 0, 1));
    V3T<D> nd = z;
    if (kd != T(0)) {
        const VT<D> w = PowSafe(d, MakePowBase(d, Sat(d, s)), ps);
        nd = Slerp(d, z, Slerp(d, nSmall, nWavy, w), hn::Set(d, kd));
    }
    const V3T<D> ng = Slerp(d, z, nGlitter, hn::Set(d, kg));
    return Rnm(d, nd, ng);
}

// applyTangentFrame: safeNormalize(nt.x T + nt.y B + nt.z N, N).
template <class D>
HWY_INLINE V3T<D> ApplyTangentFrame(D d, const V3T<D>& nt, const V3T<D>& t, const V3T<D>& b,
                                    const V3T<D>& n) {
    return SafeNormalize(d, Add3(Add3(SMul(nt.x, t), SMul(nt.y, b)), SMul(nt.z, n)), n);
}

} // namespace lanes
} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#endif // include guard
