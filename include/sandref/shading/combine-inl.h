// The final combination of spec §2 on Highway lanes (docs/shading.md, "Final combination" and
// "Lanes"): the per-pixel values, one light's terms, the sum in its fixed order, and the trace
// hooks that `sandref probe` records through. shadePixel (shading/shader.cpp) is this code at
// one lane; the lighting pass runs it on full vectors of pixels of one material.
//
// Declarations (D a tag of float or double lanes; every sum is the IEEE sum in the fixed order
// of "Final combination", so one lane is bit-identical to shadePixel and every SIMD target to
// every other; the whole pixel's float error against double is within 1e-5 + 4 u e_max |value|,
// docs/accuracy.md, "1. Float against double, term by term"):
//   InputL<D>            one pixel's G-buffer inputs per lane (ShadeInput)
//   TermL<D>, ZeroTerm(d), LightTerm(d, raw, k, E, added)   one term: raw, weighted = k raw,
//                        contribution = E weighted where `added`, else +0 (Term)
//   PixelL<D>, PixelTerms(d, in, m, ambient)   the per-pixel values: N = safeNormalize(N, +Y),
//                        ambient, rim, Oren-Nayar coefficients, k*C of the lobes
//   LightL<D>, LightTerms(d, px, m, L, E)   every value of one light's terms (LightTerms)
//   ResultL<D>, Accumulate(r, layer, t, reach)   each layer's sum and Lo (ShadeResult)
//   Shade(d, in, m, ambient, lights, rec)   the combination; `rec` sees the values at two hooks
//   NoTraceL, TraceRecorderL<T>   the render path's recorder (nothing) and the probe's (lane 0
//                        into a ShadeTrace); SetTraceLightCount, ToShadeResult, ShadePixelOneLane
//                        the one-lane glue of shadePixel
// Inputs: any values; a zero or NaN normal takes the +Y fallback and is flagged (spec §3).
//
// A per-target header: include it after <hwy/highway.h> (or foreach_target.h) inside the
// translation unit that instantiates it; its guard toggles with HWY_TARGET_TOGGLE.
#if defined(SANDREF_SHADING_COMBINE_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SANDREF_SHADING_COMBINE_INL_H_
#undef SANDREF_SHADING_COMBINE_INL_H_
#else
#define SANDREF_SHADING_COMBINE_INL_H_
#endif

#include <cstddef>
#include <span>
#include <tuple>

#include <hwy/highway.h>

#include "sandref/core/vec3-inl.h"
#include "sandref/shading/diffuse-inl.h"
#include "sandref/shading/lobes-inl.h"
#include "sandref/shading/pow-inl.h"
#include "sandref/shading/rim-inl.h"
#include "sandref/shading/shader.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace lanes {

// ---- the combination (scalar structs in shading/shader.h) ----------------------------------

// One pixel's inputs per lane.
template <class D>
struct InputL {
    V3T<D> N, V, albedo;
    VT<D> roughness, sparkle;
};

// The structs of shader.h per lane: their one definition on vectors and masks of tag D.
template <class D>
using TermL = TermT<VT<D>, MT<D>, V3T<D>>; // raw, weighted, contribution, added (a mask)
template <class D>
using LightL = LightTermsT<VT<D>, MT<D>, V3T<D>>; // every value of one light's terms
template <class D>
using ResultL = ShadeResultT<VT<D>, MT<D>, V3T<D>>; // the sums: each layer and Lo
template <class D>
using PixelValuesL = PixelValuesT<VT<D>, MT<D>, V3T<D>>;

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
// Nin, N, V, NoV and sigma are the base's (the values the trace records as they are).
template <class D>
struct PixelL : PixelValuesL<D> {
    V3T<D> A;
    MT<D> normalFallback;
    V3T<D> ambient;
    TermL<D> rim;
    OrenNayarL<D> orenNayar;
    V3T<D> kcOc, kcGl, kcSpP;
};

template <class D>
HWY_INLINE PixelL<D> PixelTerms(D d, const InputL<D>& in, const MaterialTerms<hn::TFromD<D>>& m,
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
        px.orenNayar = OrenNayarCoeffs(d, px.sigma);
    }
    px.kcOc = Set3(d, m.kcOc);
    px.kcGl = Set3(d, m.kcGl);
    px.kcSpP = MulS(Set3(d, m.kcSp), in.sparkle);
    return px;
}

// The bracket of spec §2 for one light: A*D + m (ocean + glint + sparkle). Raw lobe values are
// computed for every lane; a masked lane (m = 0) adds none of them.
template <class D>
HWY_INLINE LightL<D> LightTerms(D d, const PixelL<D>& px, const MaterialTerms<hn::TFromD<D>>& m,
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

// Adds a term to its layer and to Lo in the lanes where it is added and the light reaches.
template <class D>
HWY_INLINE void Accumulate(D, ResultL<D>& r, Layer layer, const TermL<D>& t, MT<D> reach) {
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
HWY_INLINE ResultL<D> Shade(D d, const InputL<D>& in, const MaterialTerms<hn::TFromD<D>>& m,
                            const Vec3T<hn::TFromD<D>>& ambient, const Lights& lights,
                            const Recorder& rec) {
    const VT<D> z = hn::Zero(d);
    PixelL<D> px = PixelTerms(d, in, m, ambient);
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
        const LightL<D> t = LightTerms(d, px, m, L, E);
        Accumulate(d, r, Layer::Diffuse, t.diffuse, reach);
        Accumulate(d, r, Layer::Ocean, t.ocean, reach);
        Accumulate(d, r, Layer::Glint, t.glint, reach);
        Accumulate(d, r, Layer::Sparkle, t.sparkle, reach);
        rec.light(d, t, reach); // trace hook 1 of 2
    });
    rec.pixel(d, px, r); // trace hook 2 of 2
    return r;
}

// ---- one lane: the scalar structs of shader.h ----------------------------------------------

// Lane 0 of a lane value into its scalar form: a vector into T, a V3 into Vec3T, a mask into
// bool, an array element by element, and a struct of shader.h field by field through its
// `fields` list. The one copy of the trace structs' fields.
template <class D>
HWY_INLINE void ToLane0(D, hn::TFromD<D>& s, VT<D> v) {
    s = hn::GetLane(v);
}
template <class D>
HWY_INLINE void ToLane0(D, Vec3T<hn::TFromD<D>>& s, const V3T<D>& v) {
    s = Lane0<D>(v);
}
template <class D>
HWY_INLINE void ToLane0(D d, bool& s, MT<D> m) {
    s = Lane0(d, m);
}
template <class D, class S, class L>
requires requires(S& s) {
    S::fields(s);
}
HWY_INLINE void ToLane0(D d, S& s, const L& l);
template <class D, class S, class L, std::size_t N>
HWY_INLINE void ToLane0(D d, S (&s)[N], const L (&l)[N]) {
    for (std::size_t k = 0; k < N; ++k) {
        ToLane0(d, s[k], l[k]);
    }
}
template <class D, class S, class L>
requires requires(S& s) {
    S::fields(s);
}
HWY_INLINE void ToLane0(D d, S& s, const L& l) {
    std::apply(
        [&](auto&... sf) {
            std::apply([&](const auto&... lf) { (ToLane0(d, sf, lf), ...); }, L::fields(l));
        },
        S::fields(s));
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
        ToLane0(d, trace->lights[j], t);
    }
    template <class D>
    void pixel(D d, const PixelL<D>& px, const ResultL<D>& r) const {
        ToLane0(d, static_cast<PixelValuesT<T, bool>&>(*trace),
                static_cast<const PixelValuesL<D>&>(px));
        ToLane0(d, static_cast<ShadeResult<T>&>(*trace), r); // r.normalFallback is px's
        trace->sand = m->sand;
        trace->model = m->model;
        trace->orenNayar =
            sandref::OrenNayarCoeffs<T>{hn::GetLane(px.orenNayar.A), hn::GetLane(px.orenNayar.B)};
        trace->rimRaw = hn::GetLane(px.rim.raw);
        trace->rim = Lane0<D>(px.rim.contribution);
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
    ToLane0(d, r, rl);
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
        rl = Shade(d, li, m, ambient, each, TraceRecorderL<T>{trace, &m, &count});
        SetTraceLightCount(*trace, lights.size());
    } else {
        rl = Shade(d, li, m, ambient, each, NoTraceL{});
    }
    return ToShadeResult(d, rl);
}

} // namespace lanes
} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#endif // include guard
