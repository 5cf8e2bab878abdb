// Post-processing parameters (spec §11).
// Defaults are the member initialisers; each field's key, range and description are in the
// scene loader's parameter table (src/scene/schema.h; docs/scene-format.md, section 4).
#pragma once

#include "sandref/core/types.h"

namespace sandref {

struct BloomParams {
    bool enabled = false;
    float threshold = 1.0f; // linear radiance above which light blooms
    float strength = 0.1f;
    float radius = 8.0f; // Gaussian sigma in pixels (at the output resolution)
};

struct ComposeParams {
    bool enabled = true;     // false: Copy pass (clamp + sRGB encode)
    float exposure = 1.0f;   // Ex
    float contrast = 1.0f;   // K
    float hueShift = 0.0f;   // delta h
    float saturation = 1.0f; // Sat
    Vec3 filter{1.0f};       // F
    BloomParams bloom;
};

} // namespace sandref
