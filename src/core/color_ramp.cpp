// The colour ramps of sandref's pictures (the comparison's heat maps and signed maps, the debug
// views): one definition for every module above core (docs/compare.md, "Reports and heat maps").
#include "sandref/core/color_ramp.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "sandref/core/srgb.h"

namespace sandref {

namespace {

using Ramp = std::array<std::array<std::uint8_t, 3>, 256>;

// CIELAB (D65 white) -> linear sRGB.
void labToRgb(double L, double a, double b, double rgb[3]) {
    const double fy = (L + 16.0) / 116.0, fx = fy + a / 500.0, fz = fy - b / 200.0;
    auto inv = [](double f) {
        constexpr double d = 6.0 / 29.0;
        return f > d ? f * f * f : 3.0 * d * d * (f - 4.0 / 29.0);
    };
    const double X = 0.95047 * inv(fx), Y = inv(fy), Z = 1.08883 * inv(fz);
    rgb[0] = 3.2404542 * X - 1.5371385 * Y - 0.4985314 * Z;
    rgb[1] = -0.9692660 * X + 1.8760108 * Y + 0.0415560 * Z;
    rgb[2] = 0.0556434 * X - 0.2040259 * Y + 1.0572252 * Z;
}

// The 8-bit sRGB colour of lightness L, chroma C and hue `hueDeg` (degrees) in CIELAB. A colour
// outside the sRGB gamut keeps its lightness and hue and loses chroma until it fits.
std::array<std::uint8_t, 3> lchColorImpl(double L, double C, double hueDeg) {
    auto inGamut = [](const double rgb[3]) {
        return std::all_of(rgb, rgb + 3, [](double v) { return v >= -1e-9 && v <= 1.0 + 1e-9; });
    };
    const double h = hueDeg * std::numbers::pi / 180.0;
    double rgb[3];
    labToRgb(L, C * std::cos(h), C * std::sin(h), rgb);
    if (!inGamut(rgb)) {
        double lo = 0.0, hi = C;
        for (int it = 0; it < 40; ++it) { // bisection on the chroma
            const double c = 0.5 * (lo + hi);
            labToRgb(L, c * std::cos(h), c * std::sin(h), rgb);
            (inGamut(rgb) ? lo : hi) = c;
        }
        labToRgb(L, lo * std::cos(h), lo * std::sin(h), rgb);
    }
    return {encodeSrgb8Value(rgb[0]), encodeSrgb8Value(rgb[1]), encodeSrgb8Value(rgb[2])};
}

// The heat-map ramp, defined in CIELAB so that it is perceptually ordered: lightness rises
// linearly from 6 to 96 (so the ramp reads correctly in greyscale too), the hue turns from
// violet through red and orange to yellow, and the chroma swells in the middle.
Ramp buildRamp() {
    Ramp ramp{};
    for (int i = 0; i < 256; ++i) {
        const double t = i / 255.0;
        ramp[static_cast<std::size_t>(i)] =
            lchColor(6.0 + 90.0 * t, 12.0 + 240.0 * t * (1.0 - t), 300.0 + 150.0 * t);
    }
    return ramp;
}

// The diverging map (heatmap.h) at 511 points: entry 255 + k is t = k / 255.
std::array<std::array<std::uint8_t, 3>, 511> buildDiverging() {
    std::array<std::array<std::uint8_t, 3>, 511> map{};
    for (int k = -255; k <= 255; ++k) {
        const double a = std::abs(k) / 255.0;
        map[static_cast<std::size_t>(k + 255)] =
            lchColor(100.0 - 60.0 * a, 70.0 * a, k < 0 ? 300.0 : 40.0);
    }
    return map;
}

} // namespace

std::array<std::uint8_t, 3> lchColor(double L, double C, double hueDeg) {
    return lchColorImpl(L, C, hueDeg);
}

void heatColor(double t, unsigned char rgb[3]) {
    static const Ramp ramp = buildRamp();
    const double c = std::isnan(t) ? 1.0 : std::clamp(t, 0.0, 1.0);
    const auto& e = ramp[static_cast<std::size_t>(std::lround(c * 255.0))];
    std::copy(e.begin(), e.end(), rgb);
}

void divergingColor(double t, std::uint8_t rgb[3]) {
    static const auto map = buildDiverging();
    if (std::isnan(t)) {
        std::fill(rgb, rgb + 3, std::uint8_t(0));
        return;
    }
    const auto& e =
        map[static_cast<std::size_t>(std::lround(std::clamp(t, -1.0, 1.0) * 255.0) + 255)];
    std::copy(e.begin(), e.end(), rgb);
}

} // namespace sandref
