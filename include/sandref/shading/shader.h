// Per-pixel combination of the lighting layers (spec §2, "Final combination"), a pure function
// of its arguments. It is Highway lane code whose precision is the lane type of its descriptor:
// float lanes are the "match" path, double lanes the oracle and `--precision double`. The
// structs below hold one pixel's values in that scalar type T.
//
// The kernel is written once, on Highway lanes (shading/shade-inl.h): per-pixel values,
// per-light terms (raw, weighted, contribution) and a sum that adds the contributions in the
// fixed order. The lighting pass runs it on vectors of pixels; shadePixel runs the same
// code at one lane for the tests and benchmarks (shading/detail/shade_pixel.h, float and double),
// and the trace for `sandref probe` records its values at two marked hook points into the structs
// declared here.
#pragma once

#include <algorithm>
#include <cstddef>
#include <span>
#include <tuple>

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

// The structs of the combination's values are written once for one pixel and for a vector of
// pixels: templated on the value type (T, or a Highway vector) and the mask type (bool, or a
// Highway mask), with the 3-vector of the value (Vec3T<T>, or V3 of core/vec3-inl.h). The
// lanes name them TermL, LightL, ResultL (shading/combine-inl.h). Every field starts at 0 (false).
// `fields` lists a struct's fields once, for the code that treats every field alike: the copy of
// lane 0 into the scalar struct (ToLane0, shading/combine-inl.h).

// Every layer of one pixel (before ambient/rim/lights are summed) and the beauty sum.
template <class Value, class Mask, class Value3 = Vec3T<Value>>
struct ShadeResultT {
    Value3 ambient{};
    Value3 layer[static_cast<int>(Layer::Count)]{}; // each already includes E and k*C
    Value3 total{};                                 // Lo
    Mask normalFallback{}; // N was zero/NaN and (0,1,0) was used (spec §3: count these)

    template <class S>
    static constexpr auto fields(S& s) noexcept {
        return std::tie(s.ambient, s.layer, s.total, s.normalFallback);
    }
};
template <typename T>
using ShadeResult = ShadeResultT<T, bool>;

// One term of the sum. "Raw" is the bare term (D, F_rim, S_oc, S_gl, S_sp), "weighted" the term
// after its own parameters (A*D, k*C*F, k*C*S, or k*C*P*S for sparkles) and "contribution" what
// Lo receives (times E for a light's term). `added` is false where the term ran no code (its
// layer is disabled) or its light is masked; the contribution is then 0 and Lo does not see it.
template <class Value, class Mask, class Value3 = Vec3T<Value>>
struct TermT {
    Value raw{};
    Value3 weighted{};
    Value3 contribution{};
    Mask added{};

    template <class S>
    static constexpr auto fields(S& s) noexcept {
        return std::tie(s.raw, s.weighted, s.contribution, s.added);
    }
};
template <typename T>
using Term = TermT<T, bool>;

// Every value the combination computes for one light. The sum adds the four contributions; the
// trace records the struct as it is. Values of a lobe that did not run stay 0.
template <class Value, class Mask, class Value3 = Vec3T<Value>>
struct LightTermsT {
    Value3 L{};
    Value3 E{};
    Value NoL{};
    Value mask{}; // m_j (1 when maskSpecByNdotL is off; 0 for non-sand pixels)
    Value3 H{};
    Mask hValid{}; // |L+V|^2 > 1e-12
    Value NoH{};
    Value3 R{}; // reflect(-L, N)
    Value VoR{};
    TermT<Value, Mask, Value3> diffuse; // raw D, contribution E * (A * D)
    TermT<Value, Mask, Value3> ocean;   // contribution E * ((k_oc*C_oc) * S_oc)
    TermT<Value, Mask, Value3> glint;   // contribution E * ((k_gl*C_gl) * S_gl)
    TermT<Value, Mask, Value3> sparkle; // contribution E * (((k_sp*C_sp) * P) * S_sp)

    template <class S>
    static constexpr auto fields(S& s) noexcept {
        return std::tie(s.L, s.E, s.NoL, s.mask, s.H, s.hValid, s.NoH, s.R, s.VoR, s.diffuse,
                        s.ocean, s.glint, s.sparkle);
    }
};
template <typename T>
using LightTerms = LightTermsT<T, bool>;

// The per-pixel values the trace records as they are (the lanes' PixelL holds more).
template <class Value, class Mask, class Value3 = Vec3T<Value>>
struct PixelValuesT {
    Value3 Nin{}; // the G-buffer normal as given
    Value3 N{};   // after safeNormalize
    Value3 V{};
    Value NoV{};
    Value sigma{}; // roughness * sigmaMax

    template <class S>
    static constexpr auto fields(S& s) noexcept {
        return std::tie(s.Nin, s.N, s.V, s.NoV, s.sigma);
    }
};

// Lights recorded individually by ShadeTrace (later lights are shaded but not recorded).
inline constexpr int kMaxTraceLights = 8;

// Optional record of every intermediate value, for `sandref probe` (filled when non-null): the
// pixel's values and sums (its two bases) and the rest below. Raw lobe values of a masked light
// are recorded too (its contributions stay 0), so a probe shows what the mask did.
template <typename T>
struct ShadeTrace : PixelValuesT<T, bool>, ShadeResult<T> {
    bool sand = true;
    DiffuseModel model = DiffuseModel::Contrast;
    OrenNayarCoeffs<T> orenNayar{};
    T rimRaw = T(0);      // F_rim
    Vec3T<T> rim{T(0)};   // k_rim * C_rim * F_rim
    int lightCount = 0;   // lights shaded
    int tracedLights = 0; // min(lightCount, kMaxTraceLights)
    LightTerms<T> lights[kMaxTraceLights]{};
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

    // Whether this material's combination reads the view vector V, and through it the
    // position P, besides the lights' directions: the rim, ocean, glint and sparkle terms do,
    // and so does an Oren-Nayar diffuse; a switched-off diffuse, Contrast and Lambert do not.
    // Where it is false and every light is directional, a pixel's values depend on its
    // G-buffer inputs alone (docs/sampling.md, "Tiles that do not change").
    [[nodiscard]] bool readsViewOrPosition() const noexcept {
        const bool viewFreeDiffuse =
            !diffuseOn || model == DiffuseModel::Contrast || model == DiffuseModel::Lambert;
        return rimOn || oceanOn || glintOn || sparkleOn || !viewFreeDiffuse;
    }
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

} // namespace sandref
