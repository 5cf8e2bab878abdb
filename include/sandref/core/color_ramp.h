// The heat-map colour ramp: perceptually ordered (CIELAB lightness rising from 6 to 96, hue
// from violet through red and orange to yellow), so it also reads in greyscale. Used by the
// comparison's heat maps (compare/) and the debug views (passes/debug_views.h).
#pragma once

namespace sandref {

// The ramp at t in [0, 1] (clamped; NaN gives the top), 8-bit sRGB.
void heatColor(double t, unsigned char rgb[3]);

} // namespace sandref
