// Per-pixel combination of the lighting layers (shading spec section 2, "Final combination").
// Everything here is a pure function of its arguments, templated on the scalar type so the
// same code runs as the float32 "match" path and as a double-precision oracle.
//
// The definition of shadePixel lives in this header (so it inlines into the lighting loop);
// src/lighting/shader.cpp also instantiates it explicitly for float and double.
#pragma once

#include <algorithm>
#include <cstddef>
#include <span>

#include "sandref/core/types.h"
#include "sandref/shading/common.h"
#include "sandref/shading/diffuse.h"
#include "sandref/shading/glint.h"
#include "sandref/shading/ocean.h"
#include "sandref/shading/params.h"
#include "sandref/shading/rim.h"
#include "sandref/shading/sparkle.h"

namespace sandref {

// G-buffer inputs of one pixel, already decoded (N from G1, V from the reconstructed position).
template <typename T>
struct ShadeInput {
    Vec3T<T> N{T(0), T(1), T(0)}; // shading normal; safeNormalize'd by shadePixel
    Vec3T<T> V{T(0), T(1), T(0)}; // towards the camera, unit
    Vec3T<T> albedo{T(1)};        // linear
    T roughness = T(1);
    T sparkle = T(0);             // P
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
    Vec3T<T> layer[static_cast<int>(ELayer::Count)]{}; // each already includes E and k*C
    Vec3T<T> total{T(0)};                              // Lo
    bool normalFallback = false; // N was zero/NaN and (0,1,0) was used (spec 3: count these)
};

// Lights recorded individually by ShadeTrace (later lights are shaded but not recorded).
inline constexpr int kMaxTraceLights = 8;

// Intermediate values of one light. "Raw" is the bare term (D, S_oc, S_gl, S_sp), "weighted"
// the term after its own parameters (k*C*S, or k*C*P*S for sparkles), and the plain name the
// contribution added to Lo (times E, after the mask). Raw lobe values are recorded even where
// the mask removes them, so a probe shows what the mask did.
template <typename T>
struct LightTrace {
    Vec3T<T> L{T(0)};
    Vec3T<T> E{T(0)};
    T NoL = T(0);
    T mask = T(0);              // m_j (1 when maskSpecByNdotL is off)
    Vec3T<T> H{T(0)};
    bool hValid = false;        // |L+V|^2 > 1e-12
    T NoH = T(0);
    Vec3T<T> R{T(0)};           // reflect(-L, N)
    T VoR = T(0);
    T diffuseRaw = T(0);        // D
    Vec3T<T> diffuse{T(0)};     // E * (A * D)
    T oceanRaw = T(0);
    Vec3T<T> oceanWeighted{T(0)};
    Vec3T<T> ocean{T(0)};
    T glintRaw = T(0);
    Vec3T<T> glintWeighted{T(0)};
    Vec3T<T> glint{T(0)};
    T sparkleRaw = T(0);
    Vec3T<T> sparkleWeighted{T(0)};
    Vec3T<T> sparkle{T(0)};
};

// Optional record of every intermediate value, for `sandref probe` (filled when non-null).
template <typename T>
struct ShadeTrace {
    Vec3T<T> Nin{T(0)};          // the G-buffer normal as given
    Vec3T<T> N{T(0)};            // after safeNormalize
    bool normalFallback = false;
    Vec3T<T> V{T(0)};
    T NoV = T(0);
    bool sand = true;
    DiffuseModel model = DiffuseModel::Contrast;
    T sigma = T(0);              // roughness * sigmaMax
    OrenNayarCoeffs<T> orenNayar{};
    T rimRaw = T(0);             // F_rim
    Vec3T<T> rim{T(0)};          // k_rim * C_rim * F_rim
    Vec3T<T> ambient{T(0)};      // A * C_amb
    int lightCount = 0;          // lights shaded
    int tracedLights = 0;        // min(lightCount, kMaxTraceLights)
    LightTrace<T> lights[kMaxTraceLights]{};
    Vec3T<T> layer[static_cast<int>(ELayer::Count)]{};
    Vec3T<T> total{T(0)};
};

template <typename T>
[[nodiscard]] ShadeResult<T> shadePixel(const ShadeInput<T>& in, const ShadingParams& p,
                                        const Vec3T<T>& ambient,
                                        std::span<const LightSample<T>> lights,
                                        ShadeTrace<T>* trace = nullptr) noexcept;

namespace detail {

constexpr int layerIndex(ELayer l) noexcept {
    return static_cast<int>(l);
}

// The whole combination of spec 2. kTrace selects at compile time whether intermediate values
// are recorded, so the plain path carries no trace code at all.
//
// Float order (fixed, spec 2): total = ambient; total += rim; then for each light in order:
// total += diffuse, += ocean, += glint, += sparkle, each contribution formed as
// E * (A * D), E * ((k*C) * S) and E * (((k*C) * P) * S). A masked (m_j = 0) or disabled term
// adds nothing; that equals adding +0 exactly.
// A specular term's contribution E * w, added to its layer and to the total when the light
// passes the mask (lit); returns what was added (0 when masked).
template <typename T>
inline Vec3T<T> addContribution(ShadeResult<T>& r, int layer, bool lit, const Vec3T<T>& E,
                                const Vec3T<T>& w) noexcept {
    if (!lit) {
        return Vec3T<T>(T(0));
    }
    const Vec3T<T> c = E * w;
    r.layer[layer] += c;
    r.total += c;
    return c;
}

template <typename T, bool kTrace>
[[nodiscard]] inline ShadeResult<T> shadePixelImpl(const ShadeInput<T>& in,
                                                   const ShadingParams& p,
                                                   const Vec3T<T>& ambient,
                                                   std::span<const LightSample<T>> lights,
                                                   ShadeTrace<T>* trace) noexcept {
    constexpr int kDiffuse = layerIndex(ELayer::Diffuse);
    constexpr int kOcean = layerIndex(ELayer::Ocean);
    constexpr int kGlint = layerIndex(ELayer::Glint);
    constexpr int kSparkle = layerIndex(ELayer::Sparkle);
    constexpr int kRim = layerIndex(ELayer::Rim);

    ShadeResult<T> r;
    const Vec3T<T> up(T(0), T(1), T(0));
    r.normalFallback = !(lengthSq(in.N) > kNormalizeEps<T>); // the test safeNormalize makes
    const Vec3T<T> N = safeNormalize(in.N, up);               // spec 2/3: (0,1,0) fallback
    const Vec3T<T>& V = in.V;
    const Vec3T<T>& A = in.albedo;
    r.ambient = A * ambient;
    r.total = r.ambient;
    if constexpr (kTrace) {
        *trace = ShadeTrace<T>{};
        trace->Nin = in.N;
        trace->N = N;
        trace->normalFallback = r.normalFallback;
        trace->V = V;
        trace->sand = p.sand;
        trace->model = p.diffuse.model;
        trace->ambient = r.ambient;
        trace->lightCount = static_cast<int>(lights.size());
    }

    if (!p.sand) { // spec 2: pixels with M = 0 get plain Lambert and nothing else
        if (p.diffuse.enabled) {
            std::size_t j = 0;
            for (const LightSample<T>& ls : lights) {
                const T NoL = dot3(N, ls.L);
                const T D = lambert(NoL);
                const Vec3T<T> c = ls.E * (A * D);
                r.layer[kDiffuse] += c;
                r.total += c;
                if constexpr (kTrace) {
                    if (j < static_cast<std::size_t>(kMaxTraceLights)) {
                        LightTrace<T>& lt = trace->lights[j];
                        lt.L = ls.L;
                        lt.E = ls.E;
                        lt.NoL = NoL;
                        lt.diffuseRaw = D;
                        lt.diffuse = c;
                    }
                }
                ++j;
            }
        }
        if constexpr (kTrace) {
            trace->tracedLights = static_cast<int>(
                std::min(lights.size(), static_cast<std::size_t>(kMaxTraceLights)));
            for (int l = 0; l < static_cast<int>(ELayer::Count); ++l) {
                trace->layer[l] = r.layer[l];
            }
            trace->total = r.total;
        }
        return r;
    }

    const T NoV = dot3(N, V);
    if constexpr (kTrace) {
        trace->NoV = NoV;
    }
    if (p.rim.enabled) { // spec 6: once per pixel, no albedo, no light colour
        const T F = rimFresnel(NoV, T(p.rim.power));
        const Vec3T<T> c = (T(p.rim.strength) * Vec3T<T>(p.rim.color)) * F;
        r.layer[kRim] = c;
        r.total += c;
        if constexpr (kTrace) {
            trace->rimRaw = F;
            trace->rim = c;
        }
    }

    // Per-pixel constants of the light loop.
    const bool diffuseOn = p.diffuse.enabled;
    const DiffuseModel model = p.diffuse.model;
    const T ys = T(p.diffuse.ys);
    const T gain = T(p.diffuse.gain);
    OrenNayarCoeffs<T> on{};
    if (diffuseOn &&
        (model == DiffuseModel::OrenNayar || model == DiffuseModel::OrenNayarContrast)) {
        const T sigma = in.roughness * T(p.diffuse.sigmaMax); // spec 4.2: sigma = rho_r sigma_max
        on = orenNayarCoeffs(sigma);
        if constexpr (kTrace) {
            trace->sigma = sigma;
            trace->orenNayar = on;
        }
    }
    const bool oceanOn = p.ocean.enabled;
    const bool glintOn = p.glint.enabled;
    const bool sparkleOn = p.sparkle.enabled;
    const bool blinnOn = oceanOn || glintOn;
    const T eOc = clampLobeExponent(T(p.ocean.exponent));
    const T eGl = clampLobeExponent(T(p.glint.exponent));
    const T eSp = clampLobeExponent(T(p.sparkle.exponent));
    const Vec3T<T> kcOc = T(p.ocean.strength) * Vec3T<T>(p.ocean.color);
    const Vec3T<T> kcGl = T(p.glint.strength) * Vec3T<T>(p.glint.color);
    const Vec3T<T> kcSpP = (T(p.sparkle.strength) * Vec3T<T>(p.sparkle.color)) * in.sparkle;

    std::size_t j = 0;
    for (const LightSample<T>& ls : lights) {
        const Vec3T<T>& L = ls.L;
        const Vec3T<T>& E = ls.E;
        const T NoL = dot3(N, L);
        [[maybe_unused]] LightTrace<T>* lt = nullptr;
        if constexpr (kTrace) {
            if (j < static_cast<std::size_t>(kMaxTraceLights)) {
                lt = &trace->lights[j];
                lt->L = L;
                lt->E = E;
                lt->NoL = NoL;
            }
        }
        ++j;

        if (diffuseOn) {
            const T D = evalDiffuse(model, N, L, V, NoL, ys, gain, on);
            const Vec3T<T> c = E * (A * D);
            r.layer[kDiffuse] += c;
            r.total += c;
            if constexpr (kTrace) {
                if (lt) {
                    lt->diffuseRaw = D;
                    lt->diffuse = c;
                }
            }
        }

        // m_j = (N.L > 0) when maskSpecByNdotL (spec 2); a masked light runs no specular code
        // unless a trace wants the raw values.
        const bool lit = !p.maskSpecByNdotL || NoL > T(0);
        if constexpr (kTrace) {
            if (lt) {
                lt->mask = lit ? T(1) : T(0);
            }
        }
        if (!(lit || kTrace)) {
            continue;
        }
        if (blinnOn) {
            const HalfVector<T> hv = halfVector(L, V);
            const T NoH = hv.valid ? dot3(N, hv.H) : T(0);
            const PowBase<T> base = makePowBase(NoH > T(0) ? NoH : T(0)); // shared log2(N.H)
            if constexpr (kTrace) {
                if (lt) {
                    lt->H = hv.H;
                    lt->hValid = hv.valid;
                    lt->NoH = NoH;
                }
            }
            if (oceanOn) {
                const T S = oceanSpecular(base, hv.valid, eOc);
                const Vec3T<T> w = kcOc * S;
                const Vec3T<T> c = addContribution(r, kOcean, lit, E, w);
                if constexpr (kTrace) {
                    if (lt) {
                        lt->oceanRaw = S;
                        lt->oceanWeighted = w;
                        lt->ocean = c;
                    }
                }
            }
            if (glintOn) {
                const T S = glintSpecular(base, hv.valid, eGl);
                const Vec3T<T> w = kcGl * S;
                const Vec3T<T> c = addContribution(r, kGlint, lit, E, w);
                if constexpr (kTrace) {
                    if (lt) {
                        lt->glintRaw = S;
                        lt->glintWeighted = w;
                        lt->glint = c;
                    }
                }
            }
        }
        if (sparkleOn) {
            const Vec3T<T> R = reflectLight(L, N, NoL);
            const T VoR = dot3(V, R);
            const T S = sparkleSpecular(VoR, eSp);
            const Vec3T<T> w = kcSpP * S;
            const Vec3T<T> c = addContribution(r, kSparkle, lit, E, w);
            if constexpr (kTrace) {
                if (lt) {
                    lt->R = R;
                    lt->VoR = VoR;
                    lt->sparkleRaw = S;
                    lt->sparkleWeighted = w;
                    lt->sparkle = c;
                }
            }
        }
    }

    if constexpr (kTrace) {
        trace->tracedLights = static_cast<int>(
            std::min(lights.size(), static_cast<std::size_t>(kMaxTraceLights)));
        for (int l = 0; l < static_cast<int>(ELayer::Count); ++l) {
            trace->layer[l] = r.layer[l];
        }
        trace->total = r.total;
    }
    return r;
}

} // namespace detail

template <typename T>
ShadeResult<T> shadePixel(const ShadeInput<T>& in, const ShadingParams& p,
                          const Vec3T<T>& ambient, std::span<const LightSample<T>> lights,
                          ShadeTrace<T>* trace) noexcept {
    if (trace != nullptr) {
        return detail::shadePixelImpl<T, true>(in, p, ambient, lights, trace);
    }
    return detail::shadePixelImpl<T, false>(in, p, ambient, lights, nullptr);
}

} // namespace sandref
