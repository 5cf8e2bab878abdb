// FLIP's colour pipeline (docs/compare.md, "How FLIP is computed"): linear RGB to YyCxCz and
// back, CIELAB with the Hunt adjustment, HyAB and the remap onto [0, 1]. Inline, so that the
// row loops of flip_filter.cpp and flip.cpp vectorise over pixels.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace sandref::compare::detail {

// Exponent of the colour distance, the remap's knee (fraction of cmax) and its value there.
constexpr float kQc = 0.7f, kPc = 0.4f, kPt = 0.95f;

struct Color {
    float m[3][3];  // RGB -> XYZ
    float mi[3][3]; // XYZ -> RGB
    float white[3]; // XYZ of RGB white (Yn = 1)
};

// The colour matrices of Rec.709 primaries and the D65 white, derived once (flip_color.cpp).
const Color& color();

inline void mul(const float m[3][3], const float v[3], float out[3]) {
    for (int r = 0; r < 3; ++r) {
        out[r] = m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2];
    }
}

inline float clamp01(float v) {
    return v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v);
}

// Linear RGB -> YyCxCz, the linearised CIELAB (no cube root).
inline void rgbToYcc(const Color& k, const float rgb[3], float out[3]) {
    float xyz[3];
    mul(k.m, rgb, xyz);
    const float x = xyz[0] / k.white[0], y = xyz[1] / k.white[1], z = xyz[2] / k.white[2];
    out[0] = 116.0f * y - 16.0f;
    out[1] = 500.0f * (x - y);
    out[2] = 200.0f * (y - z);
}

inline void yccToRgb(const Color& k, const float ycc[3], float out[3]) {
    const float y = (ycc[0] + 16.0f) / 116.0f;
    const float xyz[3] = {(y + ycc[1] / 500.0f) * k.white[0], y * k.white[1],
                          (y - ycc[2] / 200.0f) * k.white[2]};
    mul(k.mi, xyz, out);
}

// The cube root of a positive, normal, finite float, computed exactly as glibc's cbrtf
// computes it (FLIP's recorded values come from that function), so with the same bits (checked
// for every such float): x = xm 2^xe with xm in [0.5, 1); a quadratic first guess u of
// cbrt(xm), in double and rounded to float; one Halley step u (u^3 + 2 xm) / (2 u^3 + xm) in
// double times 2^((xe mod 3) / 3), rounded to float; and 2^(xe / 3), both divisions truncated.
// Written without calls or branches, so that a loop over pixels vectorises; other inputs give
// a meaningless value (labF discards it).
inline float cbrtPositive(float x) {
    constexpr double kCbrt2 = 1.2599210498948731648, kSqrCbrt2 = 1.5874010519681994748;
    const auto bits = std::bit_cast<std::uint32_t>(x);
    const int xe = static_cast<int>(bits >> 23) - 126;
    const auto xm = static_cast<double>(std::bit_cast<float>((bits & 0x007fffffu) | (126u << 23)));
    const auto u = static_cast<float>(0.492659620528969547 +
                                      (0.697570460207922770 - 0.191502161678719066 * xm) * xm);
    const float u3 = u * u * u;
    const int rest = xe % 3;
    constexpr double kScale[5] = {1.0 / kSqrCbrt2, 1.0 / kCbrt2, 1.0, kCbrt2, kSqrCbrt2};
    const double f = kScale[rest + 2];
    const auto ym =
        static_cast<float>(static_cast<double>(u) * (static_cast<double>(u3) + 2.0 * xm) /
                           (2.0 * static_cast<double>(u3) + xm) * f);
    // ym * 2^(xe / 3), exact: the result is a normal float.
    return std::bit_cast<float>(std::bit_cast<std::uint32_t>(ym) +
                                static_cast<std::uint32_t>(xe / 3) * (1u << 23));
}

// CIELAB's f(t): both sides are computed and one is chosen, so that it vectorises (the cube root
// is taken only above (6/29)^3 > 0).
inline float labF(float t) {
    constexpr float d = 6.0f / 29.0f;
    const float root = cbrtPositive(t), line = t / (3.0f * d * d) + 4.0f / 29.0f;
    return t > d * d * d ? root : line;
}

// Linear RGB -> CIELAB with the Hunt adjustment (a*, b* scaled by 0.01 L*).
inline void rgbToLabHunt(const Color& k, const float rgb[3], float out[3]) {
    float xyz[3];
    mul(k.m, rgb, xyz);
    const float fx = labF(xyz[0] / k.white[0]), fy = labF(xyz[1] / k.white[1]),
                fz = labF(xyz[2] / k.white[2]);
    const float L = 116.0f * fy - 16.0f;
    out[0] = L;
    out[1] = 0.01f * L * (500.0f * (fx - fy));
    out[2] = 0.01f * L * (200.0f * (fy - fz));
}

inline float hyab(const float a[3], const float b[3]) {
    const float da = a[1] - b[1], db = a[2] - b[2];
    return std::fabs(a[0] - b[0]) + std::sqrt(da * da + db * db);
}

// The largest colour distance: Hunt-adjusted pure green against pure blue (computed once).
float maxColorDistance();

// HyAB^qc remapped onto [0, 1]: linear to pt at pc * cmax, then linear to 1 at cmax.
inline float remapColor(float d) {
    const float cmax = maxColorDistance(), knee = kPc * cmax;
    if (d < knee) {
        return d * (kPt / knee);
    }
    return kPt + ((d - knee) / (cmax - knee)) * (1.0f - kPt);
}

// HyAB of two filtered YyCxCz colours, back in RGB, clamped and Hunt-adjusted.
inline float hyabOfFiltered(const Color& k, const float yccRef[3], const float yccTest[3]) {
    float r[3], t[3], lr[3], lt[3];
    yccToRgb(k, yccRef, r);
    yccToRgb(k, yccTest, t);
    for (int c = 0; c < 3; ++c) {
        r[c] = clamp01(r[c]);
        t[c] = clamp01(t[c]);
    }
    rgbToLabHunt(k, r, lr);
    rgbToLabHunt(k, t, lt);
    return hyab(lr, lt);
}

} // namespace sandref::compare::detail
