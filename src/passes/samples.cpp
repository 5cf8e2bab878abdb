#include "sandref/passes/samples.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace sandref {

namespace {

// Bit i of the index flips bit (31 - i): the base-2 radical inverse as a 32-bit fraction.
std::uint32_t radicalInverse2(std::uint32_t i) noexcept {
    std::uint32_t r = 0;
    for (int b = 0; b < 32; ++b) {
        r = (r << 1) | ((i >> b) & 1u);
    }
    return r;
}

// The second dimension of the Sobol' sequence: its direction numbers are the columns of
// Pascal's triangle mod 2 (v_0 = 1 << 31, v_{k+1} = v_k ^ (v_k >> 1)).
std::uint32_t sobolSecond(std::uint32_t i) noexcept {
    std::uint32_t r = 0;
    for (std::uint32_t v = 1u << 31; i != 0; i >>= 1, v ^= v >> 1) {
        if ((i & 1u) != 0) {
            r ^= v;
        }
    }
    return r;
}

} // namespace

std::vector<DVec2> unitSamplePositions(int n) {
    if (n <= 1) {
        return {DVec2{0.5, 0.5}};
    }
    if (n == 4) { // the rotated grid of 4x multisampling, in sixteenths of a pixel
        return {DVec2{0.375, 0.125}, DVec2{0.875, 0.375}, DVec2{0.125, 0.625}, DVec2{0.625, 0.875}};
    }
    std::vector<DVec2> p(static_cast<std::size_t>(n));
    const double scale = std::ldexp(1.0, -32), half = 0.5 / n;
    for (int i = 0; i < n; ++i) {
        const auto u = static_cast<std::uint32_t>(i);
        p[static_cast<std::size_t>(i)] =
            DVec2{radicalInverse2(u) * scale + half, sobolSecond(u) * scale + half};
    }
    return p;
}

std::vector<PixelSample> pixelSamples(int n, const PixelFilter& filter) {
    const std::vector<DVec2> unit = unitSamplePositions(n);
    std::vector<PixelSample> s;
    s.reserve(unit.size());
    if (filter.type == PixelFilterType::Box || n <= 1) {
        for (const DVec2& p : unit) {
            s.push_back({p.x - 0.5, p.y - 0.5, 1.0});
        }
        return s;
    }
    const double r = filter.radius, sigma = 0.5 * r;
    const double k = 1.0 / (2.0 * sigma * sigma), floor = std::exp(-r * r * k);
    const auto g = [&](double t) { return std::max(0.0, std::exp(-t * t * k) - floor); };
    for (const DVec2& p : unit) {
        const double dx = (2.0 * p.x - 1.0) * r, dy = (2.0 * p.y - 1.0) * r;
        s.push_back({dx, dy, g(dx) * g(dy)});
    }
    return s;
}

float sampleDerivativeScale(int n, const PixelFilter& filter) {
    if (n <= 1) {
        return 1.0f;
    }
    const double extent = filter.type == PixelFilterType::Box ? 1.0 : 2.0 * filter.radius;
    return static_cast<float>(std::min(1.0, extent / std::sqrt(static_cast<double>(n))));
}

} // namespace sandref
