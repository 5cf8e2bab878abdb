// The shading terms and the final combination of spec §2, written once on Highway lanes
// (docs/shading.md, "Lanes"): every term takes vectors of pixels and returns vectors, with
// masks and selects where the formula has a case, never a data-dependent branch. The lighting
// pass runs it on full vectors of pixels of one material, compiled for every SIMD target;
// shadePixel (float and double) and `sandref probe` run the same functions at one lane.
//
// Every operation is the IEEE operation of the formula in its written order: Mul then Add (no
// MulAdd, which is fused on AVX2 and later), exact Div and Sqrt, selects where the scalar form
// has `?:`. Lanes a case does not take may compute NaN or infinity; the select discards them.
// Branches remain only on values that are the same for every lane (a material's switches, a
// light's type, "no lane needs this").
//
// A per-target header: include it after <hwy/highway.h> (or foreach_target.h) inside the
// translation unit that instantiates it; its guard toggles with HWY_TARGET_TOGGLE.
#if defined(SANDREF_SHADING_SHADE_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SANDREF_SHADING_SHADE_INL_H_
#undef SANDREF_SHADING_SHADE_INL_H_
#else
#define SANDREF_SHADING_SHADE_INL_H_
#endif

#include <cmath>
#include <cstddef>
#include <limits>
#include <type_traits>

#include <hwy/highway.h>

#include "sandref/core/vec3-inl.h"
#include "sandref/shading/pow-inl.h"
#include "sandref/shading/shader.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace lanes {
namespace hn = hwy::HWY_NAMESPACE;

// ---- the terms (docs/shading.md, layers 1-5) -----------------------------------------------

// Lambert: sat(N.L).
template <class D>
HWY_INLINE VT<D> Lambert(D d, VT<D> NoL) {
    return Sat(d, NoL);
}

// Diffuse contrast (spec §4.1): sat(g * ((N.x L.x + (ys N.y) L.y) + N.z L.z)).
template <class D>
HWY_INLINE VT<D> DiffuseContrast(D d, const V3T<D>& N, const V3T<D>& L, hn::TFromD<D> ys,
                                 hn::TFromD<D> g) {
    const VT<D> s = hn::Add(hn::Add(hn::Mul(N.x, L.x), hn::Mul(hn::Mul(hn::Set(d, ys), N.y), L.y)),
                            hn::Mul(N.z, L.z));
    return Sat(d, hn::Mul(hn::Set(d, g), s));
}

// Oren-Nayar coefficients (spec §4.2): A = 1 - 0.5 s2/(s2 + 0.33), B = 0.45 s2/(s2 + 0.09).
template <class D>
struct OrenNayarL {
    VT<D> A, B;
};

template <class D>
HWY_INLINE OrenNayarL<D> OrenNayarCoeffsL(D d, VT<D> sigma) {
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

// F_rim = powSafe(1 - sat(N.V), p_rim) (spec §6).
template <class D>
HWY_INLINE VT<D> RimFresnel(D d, VT<D> NoV, hn::TFromD<D> power) {
    using T = hn::TFromD<D>;
    return PowSafe(d, MakePowBase(d, hn::Sub(hn::Set(d, T(1)), Sat(d, NoV))), power);
}

// H = normalize(L + V), 0 where |L + V|^2 <= 1e-12 (then `valid` is false).
template <class D>
HWY_INLINE V3T<D> HalfVector(D d, const V3T<D>& L, const V3T<D>& V, MT<D>& valid) {
    const VT<D> z = hn::Zero(d);
    return SafeNormalize(d, Add3(L, V), V3T<D>{z, z, z}, &valid);
}

// ---- the combination (scalar structs in shading/shader.h) ----------------------------------

// One pixel's inputs per lane.
template <class D>
struct InputL {
    V3T<D> N, V, albedo;
    VT<D> roughness, sparkle;
};

// A term per lane: raw, weighted, contribution and whether it is added (a mask).
template <class D>
struct TermL {
    VT<D> raw;
    V3T<D> weighted;
    V3T<D> contribution;
    MT<D> added;
};

template <class D>
HWY_INLINE TermL<D> ZeroTerm(D d) {
    const VT<D> z = hn::Zero(d);
    return TermL<D>{z, {z, z, z}, {z, z, z}, hn::FirstN(d, 0)};
}

// weighted = k * raw; contribution = E * weighted where added, else 0.
template <class D>
HWY_INLINE TermL<D> LightTerm(D, VT<D> raw, const V3T<D>& k, const V3T<D>& E, MT<D> added) {
    TermL<D> t;
    t.raw = raw;
    t.weighted = MulS(k, raw);
    t.added = added;
    t.contribution = Zero3Unless(added, Mul3(E, t.weighted));
    return t;
}

// The per-pixel values (scalar PixelTerms). The material's constants are read from `m`.
template <class D>
struct PixelL {
    V3T<D> Nin, N, V, A;
    MT<D> normalFallback;
    VT<D> NoV;
    V3T<D> ambient;
    TermL<D> rim;
    VT<D> sigma;
    OrenNayarL<D> orenNayar;
    V3T<D> kcOc, kcGl, kcSpP;
};

template <class D>
HWY_INLINE PixelL<D> PixelTermsL(D d, const InputL<D>& in, const MaterialTerms<hn::TFromD<D>>& m,
                                 const Vec3T<hn::TFromD<D>>& ambient) {
    using T = hn::TFromD<D>;
    const VT<D> z = hn::Zero(d);
    PixelL<D> px;
    px.Nin = in.N;
    MT<D> ok;
    px.N = SafeNormalize(d, in.N, Set3(d, Vec3T<T>(T(0), T(1), T(0))), &ok);
    px.normalFallback = hn::Not(ok);
    px.V = in.V;
    px.A = in.albedo;
    px.ambient = Mul3(in.albedo, Set3(d, ambient));
    px.NoV = z;
    px.rim = ZeroTerm(d);
    px.sigma = z;
    px.orenNayar = OrenNayarL<D>{hn::Set(d, T(1)), z};
    px.kcOc = V3T<D>{z, z, z};
    px.kcGl = px.kcOc;
    px.kcSpP = px.kcOc;
    if (!m.sand) {
        return px; // spec §2: pixels with M = 0 get plain Lambert and nothing else
    }
    px.NoV = Dot3(px.N, px.V);
    if (m.rimOn) {
        px.rim.raw = RimFresnel(d, px.NoV, m.rimPower);
        px.rim.weighted = MulS(Set3(d, m.kcRim), px.rim.raw);
        px.rim.contribution = px.rim.weighted;
        px.rim.added = hn::FirstN(d, hn::Lanes(d));
    }
    if (m.diffuseOn &&
        (m.model == DiffuseModel::OrenNayar || m.model == DiffuseModel::OrenNayarContrast)) {
        px.sigma = hn::Mul(in.roughness, hn::Set(d, m.sigmaMax));
        px.orenNayar = OrenNayarCoeffsL(d, px.sigma);
    }
    px.kcOc = Set3(d, m.kcOc);
    px.kcGl = Set3(d, m.kcGl);
    px.kcSpP = MulS(Set3(d, m.kcSp), in.sparkle);
    return px;
}

// Every value of one light's terms per lane (scalar LightTerms).
template <class D>
struct LightL {
    V3T<D> L, E;
    VT<D> NoL, mask;
    V3T<D> H;
    MT<D> hValid;
    VT<D> NoH;
    V3T<D> R;
    VT<D> VoR;
    TermL<D> diffuse, ocean, glint, sparkle;
};

// The bracket of spec §2 for one light: A*D + m (ocean + glint + sparkle). Raw lobe values are
// computed for every lane; a masked lane (m = 0) adds none of them.
template <class D>
HWY_INLINE LightL<D> LightTermsL(D d, const PixelL<D>& px, const MaterialTerms<hn::TFromD<D>>& m,
                                 const V3T<D>& L, const V3T<D>& E) {
    using T = hn::TFromD<D>;
    const VT<D> z = hn::Zero(d);
    const MT<D> all = hn::FirstN(d, hn::Lanes(d));
    LightL<D> t;
    t.L = L;
    t.E = E;
    t.NoL = Dot3(px.N, L);
    t.mask = z;
    t.H = V3T<D>{z, z, z};
    t.hValid = hn::FirstN(d, 0);
    t.NoH = z;
    t.R = t.H;
    t.VoR = z;
    t.diffuse = ZeroTerm(d);
    t.ocean = t.diffuse;
    t.glint = t.diffuse;
    t.sparkle = t.diffuse;
    if (!m.sand) { // spec §2: plain Lambert
        if (m.diffuseOn) {
            t.diffuse = LightTerm(d, Lambert(d, t.NoL), px.A, E, all);
        }
        return t;
    }
    if (m.diffuseOn) {
        const VT<D> Dv = EvalDiffuse(d, m.model, px.N, L, px.V, t.NoL, m.ys, m.gain, px.orenNayar);
        t.diffuse = LightTerm(d, Dv, px.A, E, all);
    }
    const MT<D> lit = m.maskSpec ? hn::Gt(t.NoL, z) : all; // m_j = (N.L > 0)
    t.mask = hn::IfThenElseZero(lit, hn::Set(d, T(1)));
    if (m.oceanOn || m.glintOn) {
        t.H = HalfVector(d, L, px.V, t.hValid);
        t.NoH = hn::IfThenElseZero(t.hValid, Dot3(px.N, t.H));
        const PowBaseL<D> base = LobeBase(d, t.NoH); // ocean and glint share log2(max(N.H, 0))
        if (m.oceanOn) {
            t.ocean = LightTerm(d, BlinnPhongLobe(d, base, t.hValid, m.eOc), px.kcOc, E, lit);
        }
        if (m.glintOn) {
            t.glint = LightTerm(d, BlinnPhongLobe(d, base, t.hValid, m.eGl), px.kcGl, E, lit);
        }
    }
    if (m.sparkleOn) {
        t.R = ReflectLight(d, L, px.N, t.NoL);
        t.VoR = Dot3(px.V, t.R);
        t.sparkle = LightTerm(d, SpecularLobe(d, LobeBase(d, t.VoR), m.eSp), px.kcSpP, E, lit);
    }
    return t;
}

// The sums per lane: each layer and Lo.
template <class D>
struct ResultL {
    V3T<D> layer[static_cast<int>(Layer::Count)];
    V3T<D> ambient; // A * C_amb
    V3T<D> total;
    MT<D> normalFallback;
};

// Adds a term to its layer and to Lo in the lanes where it is added and the light reaches.
template <class D>
HWY_INLINE void Accumulate(ResultL<D>& r, Layer layer, const TermL<D>& t, MT<D> reach) {
    const MT<D> m = hn::And(t.added, reach);
    V3T<D>& l = r.layer[static_cast<int>(layer)];
    l = Select3(m, Add3(l, t.contribution), l);
    r.total = Select3(m, Add3(r.total, t.contribution), r.total);
}

// The render path's recorder: nothing recorded.
struct NoTraceL {
    template <class D>
    void light(D, const LightL<D>&, MT<D>) const {}
    template <class D>
    void pixel(D, const PixelL<D>&, const ResultL<D>&) const {}
};

// The combination of spec §2 in the fixed order of docs/shading.md ("Final combination"):
// total = ambient; total += rim; then for each light in order total += diffuse, ocean, glint,
// sparkle. `lights(f)` calls f(L, E, reach) for each light in order, `reach` the lanes it
// reaches (a light reaching no lane may be left out). `rec` sees each light's terms and the
// pixel's values.
template <class D, class Lights, class Recorder>
HWY_INLINE ResultL<D> ShadeL(D d, const InputL<D>& in, const MaterialTerms<hn::TFromD<D>>& m,
                             const Vec3T<hn::TFromD<D>>& ambient, const Lights& lights,
                             const Recorder& rec) {
    const VT<D> z = hn::Zero(d);
    PixelL<D> px = PixelTermsL(d, in, m, ambient);
    ResultL<D> r;
    for (V3T<D>& l : r.layer) {
        l = V3T<D>{z, z, z};
    }
    r.normalFallback = px.normalFallback;
    r.ambient = px.ambient;
    r.total = px.ambient;
    if (m.sand && m.rimOn) {
        r.layer[static_cast<int>(Layer::Rim)] = px.rim.contribution;
        r.total = Add3(r.total, px.rim.contribution);
    }
    // The lights are gathered (and counted) for every pixel; a non-sand pixel's only light term
    // is its Lambert diffuse, so without it no light term runs.
    const bool anyLightTerm = m.sand || m.diffuseOn;
    lights([&](const V3T<D>& L, const V3T<D>& E, MT<D> reach) {
        if (!anyLightTerm) {
            return;
        }
        const LightL<D> t = LightTermsL(d, px, m, L, E);
        Accumulate(r, Layer::Diffuse, t.diffuse, reach);
        Accumulate(r, Layer::Ocean, t.ocean, reach);
        Accumulate(r, Layer::Glint, t.glint, reach);
        Accumulate(r, Layer::Sparkle, t.sparkle, reach);
        rec.light(d, t, reach); // trace hook 1 of 2
    });
    rec.pixel(d, px, r); // trace hook 2 of 2
    return r;
}

// ---- one lane: the scalar structs of shader.h ----------------------------------------------

template <class D>
HWY_INLINE Term<hn::TFromD<D>> Lane0(D d, const TermL<D>& t) {
    Term<hn::TFromD<D>> s;
    s.raw = hn::GetLane(t.raw);
    s.weighted = Lane0<D>(t.weighted);
    s.contribution = Lane0<D>(t.contribution);
    s.added = Lane0(d, t.added);
    return s;
}

// The probe's recorder at one lane: copies lane 0 into a ShadeTrace (reset by the caller);
// lights are numbered in the order they reach the pixel. The caller sets lightCount and
// tracedLights (every light reaching the pixel counts, also where no light term runs).
template <typename T>
struct TraceRecorderL {
    ShadeTrace<T>* trace = nullptr;
    const MaterialTerms<T>* m = nullptr;
    int* count = nullptr;

    template <class D>
    void light(D d, const LightL<D>& t, MT<D> reach) const {
        if (!Lane0(d, reach)) {
            return;
        }
        const int j = (*count)++;
        if (j >= kMaxTraceLights) {
            return;
        }
        LightTerms<T>& s = trace->lights[j];
        s.L = Lane0<D>(t.L);
        s.E = Lane0<D>(t.E);
        s.NoL = hn::GetLane(t.NoL);
        s.mask = hn::GetLane(t.mask);
        s.H = Lane0<D>(t.H);
        s.hValid = Lane0(d, t.hValid);
        s.NoH = hn::GetLane(t.NoH);
        s.R = Lane0<D>(t.R);
        s.VoR = hn::GetLane(t.VoR);
        s.diffuse = Lane0(d, t.diffuse);
        s.ocean = Lane0(d, t.ocean);
        s.glint = Lane0(d, t.glint);
        s.sparkle = Lane0(d, t.sparkle);
    }
    template <class D>
    void pixel(D d, const PixelL<D>& px, const ResultL<D>& r) const {
        trace->Nin = Lane0<D>(px.Nin);
        trace->N = Lane0<D>(px.N);
        trace->normalFallback = Lane0(d, px.normalFallback);
        trace->V = Lane0<D>(px.V);
        trace->NoV = hn::GetLane(px.NoV);
        trace->sand = m->sand;
        trace->model = m->model;
        trace->sigma = hn::GetLane(px.sigma);
        trace->orenNayar =
            OrenNayarCoeffs<T>{hn::GetLane(px.orenNayar.A), hn::GetLane(px.orenNayar.B)};
        trace->rimRaw = hn::GetLane(px.rim.raw);
        trace->rim = Lane0<D>(px.rim.contribution);
        trace->ambient = Lane0<D>(px.ambient);
        for (int l = 0; l < static_cast<int>(Layer::Count); ++l) {
            trace->layer[l] = Lane0<D>(r.layer[l]);
        }
        trace->total = Lane0<D>(r.total);
    }
};

template <typename T>
HWY_INLINE void SetTraceLightCount(ShadeTrace<T>& trace, std::size_t n) {
    trace.lightCount = static_cast<int>(n);
    trace.tracedLights = static_cast<int>(n < static_cast<std::size_t>(kMaxTraceLights)
                                              ? n
                                              : static_cast<std::size_t>(kMaxTraceLights));
}

template <class D>
HWY_INLINE ShadeResult<hn::TFromD<D>> ToShadeResult(D d, const ResultL<D>& rl) {
    ShadeResult<hn::TFromD<D>> r;
    r.ambient = Lane0<D>(rl.ambient);
    for (int l = 0; l < static_cast<int>(Layer::Count); ++l) {
        r.layer[l] = Lane0<D>(rl.layer[l]);
    }
    r.total = Lane0<D>(rl.total);
    r.normalFallback = Lane0(d, rl.normalFallback);
    return r;
}

// shadePixel at one lane: the inputs and gathered lights of shader.h in, ShadeResult out.
template <typename T>
HWY_INLINE ShadeResult<T>
ShadePixelOneLane(const ShadeInput<T>& in, const MaterialTerms<T>& m, const Vec3T<T>& ambient,
                  std::span<const LightSample<T>> lights, ShadeTrace<T>* trace) {
    using D = hn::CappedTag<T, 1>;
    const D d;
    InputL<D> li;
    li.N = Set3(d, in.N);
    li.V = Set3(d, in.V);
    li.albedo = Set3(d, in.albedo);
    li.roughness = hn::Set(d, in.roughness);
    li.sparkle = hn::Set(d, in.sparkle);
    const auto each = [&](const auto& f) {
        for (const LightSample<T>& ls : lights) {
            f(Set3(d, ls.L), Set3(d, ls.E), hn::FirstN(d, 1));
        }
    };
    ResultL<D> rl;
    if (trace != nullptr) {
        *trace = ShadeTrace<T>{};
        int count = 0;
        rl = ShadeL(d, li, m, ambient, each, TraceRecorderL<T>{trace, &m, &count});
        SetTraceLightCount(*trace, lights.size());
    } else {
        rl = ShadeL(d, li, m, ambient, each, NoTraceL{});
    }
    return ToShadeResult(d, rl);
}

} // namespace lanes
} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#endif
