// The light inputs of the combination on Highway lanes, the one definition the lighting pass,
// `sandref probe` and the tests use (at one lane for the last two):
//
//   Attenuation(d, light, dist)   a point light's distance attenuation a(d) per lane
//                                 (docs/scene-format.md, "Light intensity"), in T = TFromD<D>:
//                                   InverseSquare: a = 1 / max(d*d, 1e-4) (the floor keeps a
//                                                  light at d = 0 finite)
//                                   None:          a = 1
//                                   range > 0:     a *= w, w = (sat(1 - (d/range)^4))^2 for
//                                                  InverseSquare (reaches 0 at range), and
//                                                  w = (d <= range ? 1 : 0) for None.
//                                 Each operation in exactly this order, so a GPU port can
//                                 reproduce it; exact for every finite d >= 0.
//   ViewVector(d, eye, fwd, P)    V = safeNormalize(eye - P, -fwd) per lane (spec §2, spec §3:
//                                 V zero gives -fwd); eye and fwd the camera's float values,
//                                 widened for double lanes.
//   ForEachLight(d, lights, P, valid, reaching, skipped, f)
//                                 f(L, E, reach) for each light reaching at least one lane of
//                                 `valid`, in order: E = C I for a directional light, C I a(|dv|)
//                                 for a point light (C I first, spec §2), L its unit direction.
//                                 A lane at zero irradiance, out of range or on the light is
//                                 skipped and counted in `skipped`; `reaching` counts the (lane,
//                                 light) pairs shaded.
//
// A per-target header: include it after <hwy/highway.h> (or foreach_target.h) inside the
// translation unit that instantiates it; its guard toggles with HWY_TARGET_TOGGLE.
#if defined(SANDREF_SHADING_LIGHTS_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SANDREF_SHADING_LIGHTS_INL_H_
#undef SANDREF_SHADING_LIGHTS_INL_H_
#else
#define SANDREF_SHADING_LIGHTS_INL_H_
#endif

#include <cstdint>
#include <span>

#include <hwy/highway.h>

#include "sandref/shading/lights.h"
#include "sandref/shading/shade-inl.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace lanes {
namespace hn = hwy::HWY_NAMESPACE;

template <class D>
HWY_INLINE VT<D> Attenuation(D d, const Light& light, VT<D> dist) {
    using T = hn::TFromD<D>;
    const VT<D> d2 = hn::Mul(dist, dist);
    const VT<D> minD2 = hn::Set(d, static_cast<T>(1e-4));
    const VT<D> d2Floored = hn::IfThenElse(hn::Gt(d2, minD2), d2, minD2);
    const VT<D> one = hn::Set(d, T(1));
    VT<D> a = light.falloff == Falloff::InverseSquare ? hn::Div(one, d2Floored) : one;
    if (light.range > 0.0f) {
        if (light.falloff == Falloff::InverseSquare) {
            const VT<D> r = hn::Div(dist, hn::Set(d, static_cast<T>(light.range)));
            const VT<D> r2 = hn::Mul(r, r);
            const VT<D> w = Sat(d, hn::Sub(one, hn::Mul(r2, r2))); // no light beyond range
            a = hn::Mul(a, hn::Mul(w, w));
        } else {
            a = hn::IfThenZeroElse(hn::Gt(dist, hn::Set(d, static_cast<T>(light.range))), a);
        }
    }
    return a;
}

template <class D, typename T = hn::TFromD<D>>
HWY_INLINE V3T<D> ViewVector(D d, const Vec3& eye, const Vec3& forward, const V3T<D>& P) {
    return SafeNormalize(d, Sub3(Set3(d, Vec3T<T>(eye)), P), Set3(d, -Vec3T<T>(forward)));
}

template <class D, class F>
HWY_INLINE void ForEachLight(D d, std::span<const FrameLightT<hn::TFromD<D>>> lights,
                             const V3T<D>& P, MT<D> valid, std::uint64_t& reaching,
                             std::uint64_t& skipped, const F& f) {
    using T = hn::TFromD<D>;
    const VT<D> z = hn::Zero(d);
    const std::uint64_t lanes = hn::CountTrue(d, valid);
    for (const FrameLightT<T>& fl : lights) {
        const Light& light = fl.light;
        const Vec3T<T>& CI = fl.CI;
        if (light.type == LightType::Directional) {
            const Vec3T<T>& E = CI; // spec §2: C I per channel
            if (E.x == T(0) && E.y == T(0) && E.z == T(0)) {
                skipped += lanes;
                continue;
            }
            reaching += lanes;
            f(Set3(d, Vec3T<T>(light.direction)), Set3(d, E), valid);
            continue;
        }
        const V3T<D> dv = Sub3(Set3(d, Vec3T<T>(light.position)), P);
        const VT<D> dist = hn::Sqrt(Dot3(dv, dv));
        const VT<D> att = Attenuation(d, light, dist);
        const V3T<D> E = MulS(Set3(d, CI), att); // spec §2: C I first
        const MT<D> black = hn::And(hn::And(hn::Eq(E.x, z), hn::Eq(E.y, z)), hn::Eq(E.z, z));
        const MT<D> reach = hn::And(valid, hn::AndNot(black, hn::Gt(dist, z)));
        const std::uint64_t n = hn::CountTrue(d, reach);
        reaching += n;
        skipped += lanes - n;
        if (n != 0) {
            f(DivS(dv, dist), E, reach);
        }
    }
}

} // namespace lanes
} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#endif // SANDREF_SHADING_LIGHTS_INL_H_
