// The colour ramp of sandref's heat maps (the comparison's error maps, the debug views): one
// definition for every module above core.
#include "sandref/core/color_ramp.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "sandref/core/srgb.h"

namespace sandref {

namespace {

// The heat-map ramp, defined in CIELAB so that it is perceptually ordered: lightness rises
// linearly from 6 to 96 (so the ramp reads correctly in greyscale too), the hue turns from
// violet through red and orange to yellow, and the chroma swells in the middle. Colours outside
// the sRGB gamut keep their lightness and hue and lose chroma until they fit.
std::array<std::array<unsigned char, 3>, 256> buildRamp() {
    // CIELAB (D65 white) -> linear sRGB.
    auto labToRgb = [](double L, double a, double b, double rgb[3]) {
        const double fy = (L + 16.0) / 116.0, fx = fy + a / 500.0, fz = fy - b / 200.0;
        auto inv = [](double f) {
            constexpr double d = 6.0 / 29.0;
            return f > d ? f * f * f : 3.0 * d * d * (f - 4.0 / 29.0);
        };
        const double X = 0.95047 * inv(fx), Y = inv(fy), Z = 1.08883 * inv(fz);
        rgb[0] = 3.2404542 * X - 1.5371385 * Y - 0.4985314 * Z;
        rgb[1] = -0.9692660 * X + 1.8760108 * Y + 0.0415560 * Z;
        rgb[2] = 0.0556434 * X - 0.2040259 * Y + 1.0572252 * Z;
    };
    auto inGamut = [](const double rgb[3]) {
        return std::all_of(rgb, rgb + 3, [](double v) { return v >= -1e-9 && v <= 1.0 + 1e-9; });
    };
    std::array<std::array<unsigned char, 3>, 256> ramp{};
    for (int i = 0; i < 256; ++i) {
        const double t = i / 255.0;
        const double L = 6.0 + 90.0 * t;
        const double hue = (300.0 + 150.0 * t) * std::numbers::pi / 180.0;
        double lo = 0.0, hi = 12.0 + 240.0 * t * (1.0 - t);
        double rgb[3];
        labToRgb(L, hi * std::cos(hue), hi * std::sin(hue), rgb);
        if (!inGamut(rgb)) {
            for (int it = 0; it < 40; ++it) { // bisection on the chroma
                const double c = 0.5 * (lo + hi);
                labToRgb(L, c * std::cos(hue), c * std::sin(hue), rgb);
                (inGamut(rgb) ? lo : hi) = c;
            }
            labToRgb(L, lo * std::cos(hue), lo * std::sin(hue), rgb);
        }
        for (int k = 0; k < 3; ++k) {
            ramp[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] =
                encodeSrgb8Value(rgb[k]);
        }
    }
    return ramp;
}

} // namespace

void heatColor(double t, unsigned char rgb[3]) {
    static const auto ramp = buildRamp();
    const double c = std::isnan(t) ? 1.0 : std::clamp(t, 0.0, 1.0);
    const auto& e = ramp[static_cast<std::size_t>(std::lround(c * 255.0))];
    rgb[0] = e[0];
    rgb[1] = e[1];
    rgb[2] = e[2];
}

} // namespace sandref
