// Post-processing parameters (shading spec section 11).
#pragma once

#include "sandref/core/types.h"

namespace sandref {

struct BloomParams {
    bool enabled = false;
    float threshold = 1.0f; // linear radiance above which light blooms
    float strength = 0.1f;
    float radius = 8.0f;    // Gaussian sigma in pixels (at the output resolution)
};

struct ComposeParams {
    bool enabled = true;   // false: Copy pass (clamp + sRGB encode)
    float exposure = 1.0f; // Ex, (0, 64]
    float contrast = 1.0f; // K, [0, 4]
    float hueShift = 0.0f; // delta h, [-1, 1]
    float saturation = 1.0f; // Sat, [0, 4]
    Vec3 filter{1.0f};     // F, >= 0
    BloomParams bloom;
};

} // namespace sandref
