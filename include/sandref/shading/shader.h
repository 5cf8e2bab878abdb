// Per-pixel combination of the lighting layers (spec §2, "Final combination").
// Everything here is a pure function of its arguments, templated on the scalar type so the
// same code runs as the float32 "match" path and as a double-precision oracle.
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
