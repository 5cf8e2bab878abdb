// Layer 1, the diffuse models of spec §4, on Highway lanes (docs/shading.md, "Layer 1: diffuse").
// The scalar functions of shading/diffuse.h are this code at one lane (shading/terms.cpp).
//
// Declarations (D a tag of float or double lanes; N, L, V unit 3-vectors per lane; every
// function is bit-identical to its scalar form; the float error against double is measured in
// docs/accuracy.md, "1. Float against double, term by term"):
//   Lambert(d, NoL)      sat(N.L); exact (0 u). Any NoL.
//   ContrastDot(d, N, L, ys)   the contrast dot of spec §4.1, (N.x L.x + (ys N.y) L.y) + N.z L.z:
//                        the scaled normal (N.x, ys N.y, N.z), not re-normalised, dotted with L;
//                        as contrastDot, the one definition (the lighting pass's tile culling
//                        tests it too). Abs error about 3 u. Any input.
//   DiffuseContrast(d, N, L, ys, g)   sat(g ContrastDot); abs error 16 u for g = 4.
//   OrenNayarL<D>, OrenNayarCoeffs(d, sigma)   A = 1 - 0.5 s2/(s2 + 0.33),
//                        B = 0.45 s2/(s2 + 0.09), s2 = sigma^2 (spec §4.2). sigma >= 0.
//   OrenNayarCosPhi(d, N, L, V, NoL, NoV)   cos(phi_r - phi_i) from the tangent-plane
//                        projections; 0 where either is shorter than 1e-4.
//   OrenNayarCore(d, ci, crRaw, cosPhi, c)   the division-free form of spec §4.2; 0 where
//                        !(ci > 0); cr = max(crRaw, 0); ci floored at the smallest normal
//                        number and cr at 1e-4 inside tan(beta). Any input.
//   OrenNayar(d, N, L, V, c)   the qualitative model; abs error 4 u / max(min(N.L, N.V), 1e-4).
//   OrenNayarContrast(d, N, L, V, ys, g, c)   cos(theta_i) := DiffuseContrast (spec §4.2, end).
//   EvalDiffuse(d, model, N, L, V, NoL, ys, g, c)   the model of a material, one for all lanes.
//
// A per-target header: include it after <hwy/highway.h> (or foreach_target.h) inside the
// translation unit that instantiates it; its guard toggles with HWY_TARGET_TOGGLE.
#if defined(SANDREF_SHADING_DIFFUSE_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SANDREF_SHADING_DIFFUSE_INL_H_
#undef SANDREF_SHADING_DIFFUSE_INL_H_
#else
#define SANDREF_SHADING_DIFFUSE_INL_H_
#endif

#include <limits>

#include <hwy/highway.h>

#include "sandref/core/vec3-inl.h"
#include "sandref/shading/diffuse.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace lanes {

// Lambert: sat(N.L).
template <class D>
HWY_INLINE VT<D> Lambert(D d, VT<D> NoL) {
    return Sat(d, NoL);
}

// The contrast dot of spec §4.1: (N.x L.x + (ys N.y) L.y) + N.z L.z.
template <class D>
HWY_INLINE VT<D> ContrastDot(D d, const V3T<D>& N, const V3T<D>& L, hn::TFromD<D> ys) {
    return hn::Add(hn::Add(hn::Mul(N.x, L.x), hn::Mul(hn::Mul(hn::Set(d, ys), N.y), L.y)),
                   hn::Mul(N.z, L.z));
}

// Diffuse contrast (spec §4.1): sat(g * ContrastDot).
template <class D>
HWY_INLINE VT<D> DiffuseContrast(D d, const V3T<D>& N, const V3T<D>& L, hn::TFromD<D> ys,
                                 hn::TFromD<D> g) {
    return Sat(d, hn::Mul(hn::Set(d, g), ContrastDot(d, N, L, ys)));
}

// Oren-Nayar coefficients (spec §4.2): A = 1 - 0.5 s2/(s2 + 0.33), B = 0.45 s2/(s2 + 0.09).
template <class D>
struct OrenNayarL {
    VT<D> A, B;
};

template <class D>
HWY_INLINE OrenNayarL<D> OrenNayarCoeffs(D d, VT<D> sigma) {
    using T = hn::TFromD<D>;
    const VT<D> s2 = hn::Mul(sigma, sigma);
    const VT<D> A = hn::Sub(hn::Set(d, T(1)), hn::Div(hn::Mul(hn::Set(d, T(0.5)), s2),
                                                      hn::Add(s2, hn::Set(d, T(0.33)))));
    const VT<D> B = hn::Div(hn::Mul(hn::Set(d, T(0.45)), s2), hn::Add(s2, hn::Set(d, T(0.09))));
    return OrenNayarL<D>{A, B};
}

// cos(phi_r - phi_i) from the tangent-plane projections; 0 where either is shorter than 1e-4.
template <class D>
HWY_INLINE VT<D> OrenNayarCosPhi(D d, const V3T<D>& N, const V3T<D>& L, const V3T<D>& V, VT<D> NoL,
                                 VT<D> NoV) {
    using T = hn::TFromD<D>;
    const V3T<D> pL = Sub3(L, SMul(NoL, N));
    const V3T<D> pV = Sub3(V, SMul(NoV, N));
    const VT<D> lenL = hn::Sqrt(Dot3(pL, pL));
    const VT<D> lenV = hn::Sqrt(Dot3(pV, pV));
    const VT<D> eps = hn::Set(d, kOrenNayarProjEps<T>);
    const MT<D> ok = hn::And(hn::Gt(lenL, eps), hn::Gt(lenV, eps));
    return hn::IfThenElseZero(ok, hn::Div(Dot3(pL, pV), hn::Mul(lenL, lenV)));
}

// The division-free evaluation of spec §4.2 with cos(theta_i) = ci.
template <class D>
HWY_INLINE VT<D> OrenNayarCore(D d, VT<D> ci, VT<D> crRaw, VT<D> cosPhi, const OrenNayarL<D>& c) {
    using T = hn::TFromD<D>;
    const VT<D> zero = hn::Zero(d);
    const VT<D> one = hn::Set(d, T(1));
    const VT<D> cr = PosPart(d, crRaw);
    // std::max(0, v) is (0 < v) ? v : 0
    const VT<D> si = hn::Sqrt(PosPart(d, hn::Sub(one, hn::Mul(ci, ci))));
    const VT<D> sr = hn::Sqrt(PosPart(d, hn::Sub(one, hn::Mul(cr, cr))));
    const MT<D> iSmaller = hn::Gt(ci, cr); // theta_i < theta_r
    const VT<D> sinA = hn::IfThenElse(iSmaller, sr, si);
    // std::max(v, m) is (v < m) ? m : v
    const VT<D> minNormal = hn::Set(d, std::numeric_limits<T>::min());
    const VT<D> ciFloor = hn::IfThenElse(hn::Lt(ci, minNormal), minNormal, ci);
    const VT<D> grazing = hn::Set(d, T(1e-4));
    const VT<D> crFloor = hn::IfThenElse(hn::Lt(cr, grazing), grazing, cr);
    const VT<D> tanB = hn::IfThenElse(iSmaller, hn::Div(si, ciFloor), hn::Div(sr, crFloor));
    const VT<D> cosPhiPos = PosPart(d, cosPhi);
    const VT<D> r =
        hn::Mul(ci, hn::Add(c.A, hn::Mul(hn::Mul(hn::Mul(c.B, cosPhiPos), sinA), tanB)));
    return hn::IfThenElse(hn::Gt(ci, zero), r, zero); // light below the horizon: 0
}

// Oren-Nayar, qualitative model (spec §4.2).
template <class D>
HWY_INLINE VT<D> OrenNayar(D d, const V3T<D>& N, const V3T<D>& L, const V3T<D>& V,
                           const OrenNayarL<D>& c) {
    const VT<D> NoL = Dot3(N, L);
    const VT<D> NoV = Dot3(N, V);
    return OrenNayarCore(d, NoL, NoV, OrenNayarCosPhi(d, N, L, V, NoL, NoV), c);
}

// Variant orenNayarContrast (spec §4.2, end): cos(theta_i) := the contrast value.
template <class D>
HWY_INLINE VT<D> OrenNayarContrast(D d, const V3T<D>& N, const V3T<D>& L, const V3T<D>& V,
                                   hn::TFromD<D> ys, hn::TFromD<D> g, const OrenNayarL<D>& c) {
    const VT<D> ci = DiffuseContrast(d, N, L, ys, g);
    const VT<D> NoL = Dot3(N, L);
    const VT<D> NoV = Dot3(N, V);
    return OrenNayarCore(d, ci, NoV, OrenNayarCosPhi(d, N, L, V, NoL, NoV), c);
}

// The diffuse model of a sand pixel (one model for every lane: a material's).
template <class D>
HWY_INLINE VT<D> EvalDiffuse(D d, DiffuseModel model, const V3T<D>& N, const V3T<D>& L,
                             const V3T<D>& V, VT<D> NoL, hn::TFromD<D> ys, hn::TFromD<D> g,
                             const OrenNayarL<D>& c) {
    switch (model) {
    case DiffuseModel::Contrast: return DiffuseContrast(d, N, L, ys, g);
    case DiffuseModel::Lambert: return Lambert(d, NoL);
    case DiffuseModel::OrenNayar: return OrenNayar(d, N, L, V, c);
    case DiffuseModel::OrenNayarContrast: return OrenNayarContrast(d, N, L, V, ys, g, c);
    }
    return hn::Zero(d);
}

} // namespace lanes
} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#endif // include guard
