// Per-pixel combination of the lighting layers (spec §2, "Final combination").
// Everything here is a pure function of its arguments, templated on the scalar type so the
// same code runs as the float32 "match" path and as a double-precision oracle.
//
// The kernel is written once, as the formula: per-pixel values (PixelTerms), per-light terms
// (LightTerms: raw, weighted, contribution), and a sum that adds the contributions in the fixed
// order. The trace for `sandref probe` records those same structs through a recorder policy at
// two marked hook points; the render path's recorder is empty and compiles away.
//
// The definition of shadePixel lives in this header (so it inlines into the lighting loop);
// src/shading/shader.cpp also instantiates it explicitly for float and double.
#pragma once

#include <algorithm>
#include <cstddef>
#include <span>

#include "sandref/core/types.h"
#include "sandref/shading/common.h"
#include "sandref/shading/diffuse.h"
#include "sandref/shading/lobes.h"
#include "sandref/shading/params.h"
#include "sandref/shading/rim.h"

namespace sandref {

// G-buffer inputs of one pixel, already decoded (N from G1, V from the reconstructed position).
template <typename T>
struct ShadeInput {
    Vec3T<T> N{T(0), T(1), T(0)}; // shading normal; safeNormalize'd by shadePixel
    Vec3T<T> V{T(0), T(1), T(0)}; // towards the camera, unit
    Vec3T<T> albedo{T(1)};        // linear
    T roughness = T(1);
    T sparkle = T(0); // P
};

// One light as seen from the pixel: direction towards it (unit) and E = C_L * I_L * attenuation.
template <typename T>
struct LightSample {
    Vec3T<T> L{T(0), T(1), T(0)};
    Vec3T<T> E{T(1)};
};

// Every layer of one pixel (before ambient/rim/lights are summed) and the beauty sum.
template <typename T>
struct ShadeResult {
    Vec3T<T> ambient{T(0)};
    Vec3T<T> layer[static_cast<int>(Layer::Count)]{}; // each already includes E and k*C
    Vec3T<T> total{T(0)};                             // Lo
    bool normalFallback = false; // N was zero/NaN and (0,1,0) was used (spec §3: count these)
};

// One term of the sum. "Raw" is the bare term (D, F_rim, S_oc, S_gl, S_sp), "weighted" the term
// after its own parameters (A*D, k*C*F, k*C*S, or k*C*P*S for sparkles) and "contribution" what
// Lo receives (times E for a light's term). `added` is false where the term ran no code (its
// layer is disabled) or its light is masked; the contribution is then 0 and Lo does not see it.
template <typename T>
struct Term {
    T raw = T(0);
    Vec3T<T> weighted{T(0)};
    Vec3T<T> contribution{T(0)};
    bool added = false;
};

// Every value the combination computes for one light. The sum adds the four contributions; the
// trace records the struct as it is. Values of a lobe that did not run stay 0.
template <typename T>
struct LightTerms {
    Vec3T<T> L{T(0)};
    Vec3T<T> E{T(0)};
    T NoL = T(0);
    T mask = T(0); // m_j (1 when maskSpecByNdotL is off; 0 for non-sand pixels)
    Vec3T<T> H{T(0)};
    bool hValid = false; // |L+V|^2 > 1e-12
    T NoH = T(0);
    Vec3T<T> R{T(0)}; // reflect(-L, N)
    T VoR = T(0);
    Term<T> diffuse; // raw D, contribution E * (A * D)
    Term<T> ocean;   // contribution E * ((k_oc*C_oc) * S_oc)
    Term<T> glint;   // contribution E * ((k_gl*C_gl) * S_gl)
    Term<T> sparkle; // contribution E * (((k_sp*C_sp) * P) * S_sp)
};

// Lights recorded individually by ShadeTrace (later lights are shaded but not recorded).
inline constexpr int kMaxTraceLights = 8;

// Optional record of every intermediate value, for `sandref probe` (filled when non-null).
// Raw lobe values of a masked light are recorded too (its contributions stay 0), so a probe
// shows what the mask did.
template <typename T>
struct ShadeTrace {
    Vec3T<T> Nin{T(0)}; // the G-buffer normal as given
    Vec3T<T> N{T(0)};   // after safeNormalize
    bool normalFallback = false;
    Vec3T<T> V{T(0)};
    T NoV = T(0);
    bool sand = true;
    DiffuseModel model = DiffuseModel::Contrast;
    T sigma = T(0); // roughness * sigmaMax
    OrenNayarCoeffs<T> orenNayar{};
    T rimRaw = T(0);        // F_rim
    Vec3T<T> rim{T(0)};     // k_rim * C_rim * F_rim
    Vec3T<T> ambient{T(0)}; // A * C_amb
    int lightCount = 0;     // lights shaded
    int tracedLights = 0;   // min(lightCount, kMaxTraceLights)
    LightTerms<T> lights[kMaxTraceLights]{};
    Vec3T<T> layer[static_cast<int>(Layer::Count)]{};
    Vec3T<T> total{T(0)};
};

// The constants of the combination that depend on the material alone: each layer's switch and
// exponent and the products k*C (spec §2: "k*C formed once"), resolved once per material and
// frame by materialTerms, not per pixel. The lighting pass keeps one per material; shadePixel's
// ShadingParams overload resolves them for its one call.
template <typename T>
struct MaterialTerms {
    bool sand = true;
    bool diffuseOn = false;
    DiffuseModel model = DiffuseModel::Contrast;
    T ys = T(0);
    T gain = T(0);
    T sigmaMax = T(0);
    bool rimOn = false;
    T rimPower = T(0);
    Vec3T<T> kcRim{T(0)}; // k_rim * C_rim
    bool maskSpec = true;
    bool oceanOn = false;
    bool glintOn = false;
    bool sparkleOn = false;
    T eOc = T(0);
    T eGl = T(0);
    T eSp = T(0);
    Vec3T<T> kcOc{T(0)};
    Vec3T<T> kcGl{T(0)};
    Vec3T<T> kcSp{T(0)}; // k_sp * C_sp (times the pixel's P in PixelTerms)
};

template <typename T>
[[nodiscard]] inline MaterialTerms<T> materialTerms(const ShadingParams& p) noexcept {
    MaterialTerms<T> m;
    m.sand = p.sand;
    m.diffuseOn = p.diffuse.enabled;
    m.model = p.diffuse.model;
    m.ys = T(p.diffuse.ys);
    m.gain = T(p.diffuse.gain);
    m.sigmaMax = T(p.diffuse.sigmaMax);
    m.rimOn = p.rim.enabled;
    m.rimPower = T(p.rim.power);
    m.kcRim = T(p.rim.strength) * Vec3T<T>(p.rim.color);
    m.maskSpec = p.maskSpecByNdotL;
    m.oceanOn = p.ocean.enabled;
    m.glintOn = p.glint.enabled;
    m.sparkleOn = p.sparkle.enabled;
    m.eOc = T(p.ocean.exponent);
    m.eGl = T(p.glint.exponent);
    m.eSp = T(p.sparkle.exponent);
    m.kcOc = T(p.ocean.strength) * Vec3T<T>(p.ocean.color);
    m.kcGl = T(p.glint.strength) * Vec3T<T>(p.glint.color);
    m.kcSp = T(p.sparkle.strength) * Vec3T<T>(p.sparkle.color);
    return m;
}

template <typename T>
[[nodiscard]] ShadeResult<T>
shadePixel(const ShadeInput<T>& in, const MaterialTerms<T>& m, const Vec3T<T>& ambient,
           std::span<const LightSample<T>> lights, ShadeTrace<T>* trace = nullptr) noexcept;
// The same with the material's terms resolved from `p` for this one call.
template <typename T>
[[nodiscard]] ShadeResult<T>
shadePixel(const ShadeInput<T>& in, const ShadingParams& p, const Vec3T<T>& ambient,
           std::span<const LightSample<T>> lights, ShadeTrace<T>* trace = nullptr) noexcept;

namespace detail {

constexpr int layerIndex(Layer l) noexcept {
    return static_cast<int>(l);
}

// The per-pixel values of the combination: the normal and view terms, ambient and rim, and the
// constants of the light loop (each layer's switch, exponent and k*C, copied from the material's
// MaterialTerms; only (k_sp*C_sp)*P depends on the pixel).
template <typename T>
struct PixelTerms {
    Vec3T<T> Nin{T(0)};
    Vec3T<T> N{T(0)};
    bool normalFallback = false;
    Vec3T<T> V{T(0)};
    Vec3T<T> A{T(0)};
    bool sand = true;
    T NoV = T(0);           // sand pixels only
    Vec3T<T> ambient{T(0)}; // A * C_amb
    Term<T> rim;            // raw F_rim; contribution k_rim * C_rim * F_rim
    bool diffuseOn = false;
    DiffuseModel model = DiffuseModel::Contrast;
    T ys = T(0);
    T gain = T(0);
    T sigma = T(0);
    OrenNayarCoeffs<T> orenNayar{};
    bool maskSpec = true;
    bool oceanOn = false;
    bool glintOn = false;
    bool sparkleOn = false;
    T eOc = T(0);
    T eGl = T(0);
    T eSp = T(0);
    Vec3T<T> kcOc{T(0)};
    Vec3T<T> kcGl{T(0)};
    Vec3T<T> kcSpP{T(0)}; // (k_sp * C_sp) * P
};

template <typename T>
[[nodiscard]] inline PixelTerms<T> pixelTerms(const ShadeInput<T>& in, const MaterialTerms<T>& m,
                                              const Vec3T<T>& ambient) noexcept {
    PixelTerms<T> px;
    px.Nin = in.N;
    px.normalFallback = !(lengthSq(in.N) > kNormalizeEps<T>); // the test safeNormalize makes
    px.N = safeNormalize(in.N, Vec3T<T>(T(0), T(1), T(0)));   // spec §2/3: (0,1,0) fallback
    px.V = in.V;
    px.A = in.albedo;
    px.sand = m.sand;
    px.ambient = in.albedo * ambient;
    px.diffuseOn = m.diffuseOn;
    px.model = m.model;
    if (!m.sand) {
        return px; // spec §2: pixels with M = 0 get plain Lambert and nothing else
    }
    px.NoV = dot3(px.N, px.V);
    if (m.rimOn) { // spec §6: once per pixel, no albedo, no light colour
        px.rim.raw = rimFresnel(px.NoV, m.rimPower);
        px.rim.weighted = m.kcRim * px.rim.raw;
        px.rim.contribution = px.rim.weighted;
        px.rim.added = true;
    }
    px.ys = m.ys;
    px.gain = m.gain;
    if (px.diffuseOn &&
        (px.model == DiffuseModel::OrenNayar || px.model == DiffuseModel::OrenNayarContrast)) {
        px.sigma = in.roughness * m.sigmaMax; // spec §4.2: sigma = rho_r sigma_max
        px.orenNayar = orenNayarCoeffs(px.sigma);
    }
    px.maskSpec = m.maskSpec;
    px.oceanOn = m.oceanOn;
    px.glintOn = m.glintOn;
    px.sparkleOn = m.sparkleOn;
    px.eOc = m.eOc;
    px.eGl = m.eGl;
    px.eSp = m.eSp;
    px.kcOc = m.kcOc;
    px.kcGl = m.kcGl;
    px.kcSpP = m.kcSp * in.sparkle;
    return px;
}

// A light's term from its raw value: weighted = k * raw, contribution = E * weighted when the
// term is added (its light passes the mask).
template <typename T>
[[nodiscard]] inline Term<T> lightTerm(T raw, const Vec3T<T>& k, const Vec3T<T>& E,
                                       bool added) noexcept {
    Term<T> t;
    t.raw = raw;
    t.weighted = k * raw;
    t.added = added;
    if (added) {
        t.contribution = E * t.weighted;
    }
    return t;
}

// The bracket of spec §2 for light j: A*D_j + m_j * (ocean + glint + sparkle), term by term.
// A disabled layer runs no code; a masked light (m_j = 0) runs no specular code either, unless
// `rawWhenMasked` asks for its raw lobe values (then they are computed but not added).
template <typename T>
[[nodiscard]] inline LightTerms<T> lightTerms(const PixelTerms<T>& px, const LightSample<T>& ls,
                                              bool rawWhenMasked) noexcept {
    LightTerms<T> t;
    t.L = ls.L;
    t.E = ls.E;
    t.NoL = dot3(px.N, ls.L);
    if (!px.sand) { // spec §2: plain Lambert
        if (px.diffuseOn) {
            t.diffuse = lightTerm(lambert(t.NoL), px.A, ls.E, true);
        }
        return t;
    }
    if (px.diffuseOn) {
        const T D = evalDiffuse(px.model, px.N, ls.L, px.V, t.NoL, px.ys, px.gain, px.orenNayar);
        t.diffuse = lightTerm(D, px.A, ls.E, true);
    }
    const bool lit = !px.maskSpec || t.NoL > T(0); // m_j = (N.L > 0) when maskSpecByNdotL
    t.mask = lit ? T(1) : T(0);
    if (!(lit || rawWhenMasked)) {
        return t;
    }
    if (px.oceanOn || px.glintOn) {
        const HalfVector<T> hv = halfVector(ls.L, px.V);
        t.H = hv.H;
        t.hValid = hv.valid;
        t.NoH = hv.valid ? dot3(px.N, hv.H) : T(0);
        const PowBase<T> base = lobeBase(t.NoH); // ocean and glint share log2(max(N.H, 0))
        if (px.oceanOn) {
            t.ocean = lightTerm(blinnPhongLobe(base, hv.valid, px.eOc), px.kcOc, ls.E, lit);
        }
        if (px.glintOn) {
            t.glint = lightTerm(blinnPhongLobe(base, hv.valid, px.eGl), px.kcGl, ls.E, lit);
        }
    }
    if (px.sparkleOn) {
        t.R = reflectLight(ls.L, px.N, t.NoL);
        t.VoR = dot3(px.V, t.R);
        t.sparkle = lightTerm(specularLobe(t.VoR, px.eSp), px.kcSpP, ls.E, lit);
    }
    return t;
}

// Adds a light's term to its layer and to Lo (nothing when the term was not added: a disabled
// or masked term contributes exactly 0).
template <typename T>
inline void accumulate(ShadeResult<T>& r, Layer layer, const Term<T>& t) noexcept {
    if (t.added) {
        r.layer[layerIndex(layer)] += t.contribution;
        r.total += t.contribution;
    }
}

// The render path's recorder: no trace, and nothing of it in the compiled kernel.
struct NoTrace {
    static constexpr bool kRawWhenMasked = false;
    template <typename T>
    void light(std::size_t, const LightTerms<T>&) const noexcept {}
    template <typename T>
    void pixel(const PixelTerms<T>&, std::size_t, const ShadeResult<T>&) const noexcept {}
};

// The probe's recorder: copies the kernel's structs into a ShadeTrace (reset by the caller).
template <typename T>
struct TraceRecorder {
    static constexpr bool kRawWhenMasked = true;
    ShadeTrace<T>* trace = nullptr;

    void light(std::size_t j, const LightTerms<T>& t) const noexcept {
        if (j < static_cast<std::size_t>(kMaxTraceLights)) {
            trace->lights[j] = t;
        }
    }
    void pixel(const PixelTerms<T>& px, std::size_t lightCount,
               const ShadeResult<T>& r) const noexcept {
        trace->Nin = px.Nin;
        trace->N = px.N;
        trace->normalFallback = px.normalFallback;
        trace->V = px.V;
        trace->NoV = px.NoV;
        trace->sand = px.sand;
        trace->model = px.model;
        trace->sigma = px.sigma;
        trace->orenNayar = px.orenNayar;
        trace->rimRaw = px.rim.raw;
        trace->rim = px.rim.contribution;
        trace->ambient = px.ambient;
        trace->lightCount = static_cast<int>(lightCount);
        trace->tracedLights =
            static_cast<int>(std::min(lightCount, static_cast<std::size_t>(kMaxTraceLights)));
        for (int l = 0; l < static_cast<int>(Layer::Count); ++l) {
            trace->layer[l] = r.layer[l];
        }
        trace->total = r.total;
    }
};

// The combination of spec §2:
//   Lo = A*C_amb + k_rim*C_rim*F_rim + sum_j E_j * [A*D_j + m_j*(ocean + glint + sparkle)_j]
// Float order (fixed, docs/shading.md "Final combination"): total = ambient; total += rim; then
// for each light in order total += diffuse, += ocean, += glint, += sparkle.
template <typename T, typename Recorder>
[[nodiscard]] inline ShadeResult<T>
shadePixelImpl(const ShadeInput<T>& in, const MaterialTerms<T>& m, const Vec3T<T>& ambient,
               std::span<const LightSample<T>> lights, const Recorder& rec) noexcept {
    // Not const: GCC then scalarises the struct into registers; as a const object initialised
    // from the call it is kept in memory and zero-filled for every pixel (about 15% slower).
    PixelTerms<T> px = pixelTerms(in, m, ambient);
    ShadeResult<T> r;
    r.normalFallback = px.normalFallback;
    r.ambient = px.ambient;
    r.total = px.ambient;
    if (px.rim.added) {
        r.layer[layerIndex(Layer::Rim)] = px.rim.contribution;
        r.total += px.rim.contribution;
    }
    if (px.sand || px.diffuseOn) { // a non-sand pixel's only light term is its Lambert diffuse
        for (std::size_t j = 0; j < lights.size(); ++j) {
            const LightTerms<T> t = lightTerms(px, lights[j], Recorder::kRawWhenMasked);
            accumulate(r, Layer::Diffuse, t.diffuse);
            accumulate(r, Layer::Ocean, t.ocean);
            accumulate(r, Layer::Glint, t.glint);
            accumulate(r, Layer::Sparkle, t.sparkle);
            rec.light(j, t); // trace hook 1 of 2: the light's terms
        }
    }
    rec.pixel(px, lights.size(), r); // trace hook 2 of 2: the pixel's values and the sum
    return r;
}

} // namespace detail

template <typename T>
ShadeResult<T> shadePixel(const ShadeInput<T>& in, const MaterialTerms<T>& m,
                          const Vec3T<T>& ambient, std::span<const LightSample<T>> lights,
                          ShadeTrace<T>* trace) noexcept {
    if (trace != nullptr) {
        *trace = ShadeTrace<T>{};
        return detail::shadePixelImpl(in, m, ambient, lights, detail::TraceRecorder<T>{trace});
    }
    return detail::shadePixelImpl(in, m, ambient, lights, detail::NoTrace{});
}

template <typename T>
ShadeResult<T> shadePixel(const ShadeInput<T>& in, const ShadingParams& p, const Vec3T<T>& ambient,
                          std::span<const LightSample<T>> lights, ShadeTrace<T>* trace) noexcept {
    return shadePixel(in, materialTerms<T>(p), ambient, lights, trace);
}

} // namespace sandref
