// Parameter blocks of the lighting layers (spec §2.1). Plain values; the scene
// loader fills them from a material's JSON blocks.
// Defaults are the member initialisers; each field's key, range and description are in the
// scene loader's parameter table (src/scene/schema.h; docs/scene-format.md, section 4).
#pragma once

#include <cstdint>

#include "sandref/core/types.h"

namespace sandref {

// The lighting layers. This order indexes the layer planes (ShadeResult::layer,
// LayerBuffers::layer) and is the order of the EXR layer channels and of the probe's "layers".
// It is not the summation order, which is rim first: Lo = ambient + rim, then for each light
// diffuse, ocean, glint, sparkle (docs/shading.md, "Final combination"). The enum lists those
// per-light terms in their summation order and the once-per-pixel rim after them.
enum class Layer : std::uint8_t { Diffuse, Ocean, Glint, Sparkle, Rim, Count };

enum class DiffuseModel : std::uint8_t { Contrast, Lambert, OrenNayar, OrenNayarContrast };

struct DiffuseParams {
    bool enabled = true; // false: the diffuse layer contributes exactly 0 and runs no code
    DiffuseModel model = DiffuseModel::Contrast;
    float ys = 0.3f;       // scale of N.y in the contrast model
    float gain = 4.0f;     // g
    float sigmaMax = 1.0f; // Oren-Nayar slope deviation at roughness 1, radians
};

// Parameters of a specular lobe (shading/lobes.h): glint and ocean (Blinn-Phong), sparkle (Phong).
struct LobeParams {
    bool enabled = true;
    float exponent = 32.0f;
    float strength = 1.0f;
    Vec3 color{1.0f};
};

struct RimParams {
    bool enabled = true;
    float power = 5.0f;    // p_rim
    float strength = 0.5f; // k_rim
    Vec3 color{1.0f, 0.9f, 0.8f};
};

// Every lighting parameter of one material.
struct ShadingParams {
    bool sand = true; // sand mask M: false -> plain Lambert (spec §2)
    DiffuseParams diffuse;
    LobeParams glint{true, 512.0f, 2.0f, Vec3{1.0f}}; // e_gl, k_gl, C_gl
    RimParams rim;
    LobeParams ocean{true, 32.0f, 0.6f, Vec3{1.0f}};    // e_oc, k_oc, C_oc
    LobeParams sparkle{false, 32.0f, 3.0f, Vec3{1.0f}}; // e_sp, k_sp, C_sp
    bool maskSpecByNdotL = true;
};

} // namespace sandref
