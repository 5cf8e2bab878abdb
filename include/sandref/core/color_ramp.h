// The colour ramps of sandref's pictures, one definition for the comparison's heat maps
// (compare/heatmap.h) and the debug views (passes/debug_views.h).
#pragma once

#include <array>
#include <cstdint>

namespace sandref {

// The 8-bit sRGB colour of CIELAB lightness L, chroma C and hue `hueDeg` (degrees, D65 white).
// A colour outside the sRGB gamut keeps its lightness and hue and loses chroma until it fits.
[[nodiscard]] std::array<std::uint8_t, 3> lchColor(double L, double C, double hueDeg);

// The heat ramp at t in [0, 1] (clamped; NaN gives the top), 8-bit sRGB: perceptually ordered
// (lightness rising linearly from 6 to 96, hue from violet through red and orange to yellow,
// chroma swelling in the middle), so it also reads in greyscale.
void heatColor(double t, unsigned char rgb[3]);

// The diverging map at t in [-1, 1] (clamped; NaN gives black): white at 0, blue below and red
// above, with equal lightness and chroma at -t and t and even steps in CIELAB.
void divergingColor(double t, std::uint8_t rgb[3]);

} // namespace sandref
