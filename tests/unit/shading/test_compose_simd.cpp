// The vector Compose/Copy pass and the vector sRGB encode (shading/compose-inl.h,
// core/srgb-inl.h) on every SIMD target this CPU runs: bit for bit equal to the scalar path and
// to the branching scalar formulas of spec §11 (kept here as the reference), on random and edge
// inputs (grey, black, negative, huge, NaN, infinities, hues next to the wrap at 1).
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "sandref/core/simd.h"
#include "sandref/core/srgb.h"
#include "sandref/passes/post.h"
#include "sandref/shading/common.h"
#include "sandref/shading/compose.h"
#include "support/simd.h"

using namespace sandref;

namespace {

// The spec's formulas with branches, in float (the form the pass had before it was vectorised).
namespace ref {

Vec3 toneMap(const Vec3& c, float e) {
    return Vec3(1.0f - expT(-(e * c.x)), 1.0f - expT(-(e * c.y)), 1.0f - expT(-(e * c.z)));
}

Vec3 contrast(const Vec3& c, float k) {
    return Vec3(sat((c.x - 0.5f) * k + 0.5f), sat((c.y - 0.5f) * k + 0.5f),
                sat((c.z - 0.5f) * k + 0.5f));
}

Vec3 rgbToHsv(const Vec3& c) {
    const float mx = std::max(c.x, std::max(c.y, c.z));
    const float mn = std::min(c.x, std::min(c.y, c.z));
    const float d = mx - mn;
    const float s = d / (mx + static_cast<float>(1e-10));
    float h = 0.0f;
    if (d > 0.0f) {
        if (mx == c.x) {
            h = (c.y - c.z) / d;
        } else if (mx == c.y) {
            h = (c.z - c.x) / d + 2.0f;
        } else {
            h = (c.x - c.y) / d + 4.0f;
        }
        h = h / 6.0f;
        if (h < 0.0f) {
            h += 1.0f;
        }
        if (h >= 1.0f) {
            h = 0.0f;
        }
    }
    return Vec3(h, s, mx);
}

Vec3 hsvToRgb(const Vec3& hsv) {
    const float h6 = hsv.x * 6.0f;
    const float i = std::floor(h6);
    const float f = h6 - i;
    const float s = hsv.y, v = hsv.z;
    const float p = v * (1.0f - s);
    const float q = v * (1.0f - s * f);
    const float t = v * (1.0f - s * (1.0f - f));
    int sector = static_cast<int>(i) % 6;
    if (sector < 0) {
        sector += 6;
    }
    switch (sector) {
    case 0: return Vec3(v, t, p);
    case 1: return Vec3(q, v, p);
    case 2: return Vec3(p, v, t);
    case 3: return Vec3(p, q, v);
    case 4: return Vec3(t, p, v);
    default: return Vec3(v, p, q);
    }
}

Vec3 hueShift(const Vec3& c, float dh) {
    Vec3 hsv = rgbToHsv(c);
    const float x = hsv.x + dh + 1.0f;
    hsv.x = x - std::floor(x);
    return hsvToRgb(hsv);
}

float luminance(const Vec3& c) {
    return static_cast<float>(0.2126) * c.x + static_cast<float>(0.7152) * c.y +
           static_cast<float>(0.0722) * c.z;
}

Vec3 saturation(const Vec3& c, float s) {
    const float y = luminance(c);
    return Vec3(sat((c.x - y) * s + y), sat((c.y - y) * s + y), sat((c.z - y) * s + y));
}

Vec3 compose(const Vec3& c, const ComposeParams& p) {
    const Vec3 c4 = saturation(hueShift(contrast(toneMap(c, p.exposure), p.contrast), p.hueShift),
                               p.saturation);
    return c4 * p.filter;
}

} // namespace ref

bool same(float a, float b) {
    return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b) ||
           (std::isnan(a) && std::isnan(b));
}

bool same(const Vec3& a, const Vec3& b) {
    return same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z);
}

// Edge colours, then random ones of several ranges.
std::vector<Vec3> testColours() {
    const float inf = std::numeric_limits<float>::infinity();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float den = std::numeric_limits<float>::denorm_min();
    std::vector<Vec3> c = {
        Vec3(0.0f),
        Vec3(-0.0f),
        Vec3(0.4f),
        Vec3(1.0f),
        Vec3(7.5f),
        Vec3(1.0f, 0.0f, 0.0f),
        Vec3(0.0f, 1.0f, 0.0f),
        Vec3(0.0f, 0.0f, 1.0f),
        Vec3(1.0f, 0.0f, 1.0f),
        Vec3(1.0f, 1.0f, 0.0f),
        Vec3(-1.0f, 0.5f, 2.0f),
        Vec3(-3.0f, -2.0f, -1.0f),
        Vec3(1e30f, 0.2f, 0.1f),
        Vec3(3e38f, 3e38f, 0.0f),
        Vec3(inf, 0.5f, 0.0f),
        Vec3(-inf, 0.5f, 1.0f),
        Vec3(nan, 0.5f, 0.25f),
        Vec3(0.5f, nan, 0.25f),
        Vec3(nan),
        Vec3(den, 0.0f, den),
        Vec3(1e-20f, 2e-20f, 0.0f),
        // Red largest, blue a hair above green: hue just below 1 (the wrap).
        Vec3(0.9f, 0.3f, std::nextafter(0.3f, 1.0f)),
        Vec3(0.9f, 0.3f, 0.30001f),
        Vec3(0.5f, 0.1f, 0.1000001f),
        Vec3(1.0f, 1.0f, std::nextafter(1.0f, 0.0f)),
    };
    std::mt19937 rng(20261215);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f), hdr(-0.5f, 6.0f);
    std::uniform_real_distribution<float> expo(-40.0f, 40.0f);
    for (int i = 0; i < 3000; ++i) {
        c.emplace_back(u01(rng), u01(rng), u01(rng));
        c.emplace_back(hdr(rng), hdr(rng), hdr(rng));
        c.emplace_back(std::exp2(expo(rng)), std::exp2(expo(rng)), std::exp2(expo(rng)));
        const float g = u01(rng);
        c.emplace_back(g, g, g); // grey
        c.emplace_back(g, std::nextafter(g, 2.0f), g);
    }
    return c;
}

std::vector<ComposeParams> testParams() {
    std::vector<ComposeParams> ps(1); // the defaults
    ComposeParams p;
    p.exposure = 1.1f;
    p.contrast = 1.05f;
    p.saturation = 1.1f;
    ps.push_back(p); // the default scene's
    p.exposure = 2.5f;
    p.contrast = 1.7f;
    p.hueShift = 0.37f;
    p.saturation = 0.6f;
    p.filter = Vec3(1.0f, 0.8f, 0.55f);
    ps.push_back(p);
    p.exposure = 0.3f;
    p.contrast = 0.0f;
    p.hueShift = -1.0f;
    p.saturation = 3.0f;
    ps.push_back(p);
    p.contrast = 4.0f;
    p.hueShift = 1.0f;
    p.saturation = 0.0f;
    ps.push_back(p);
    p.exposure = 8.0f;
    p.contrast = 1.0f;
    p.hueShift = -0.5f;
    p.saturation = 1.5f;
    ps.push_back(p);
    return ps;
}

// An RGBA image (alpha is ignored by the pass) holding `colours` in order, `w` pixels wide.
// testParams, then the Copy pass.
std::vector<ComposeParams> composeAndCopyParams() {
    std::vector<ComposeParams> ps = testParams();
    ComposeParams copy;
    copy.enabled = false;
    ps.push_back(copy);
    return ps;
}

std::vector<float> rgbaImage(const std::vector<Vec3>& colours, int w, int h) {
    std::vector<float> img(4 * std::size_t(w) * std::size_t(h), 0.0f);
    for (std::size_t i = 0; i < std::size_t(w) * std::size_t(h); ++i) {
        const Vec3& c = colours[i % colours.size()];
        img[4 * i] = c.x;
        img[4 * i + 1] = c.y;
        img[4 * i + 2] = c.z;
        img[4 * i + 3] = float(i % 3) - 0.5f;
    }
    return img;
}

} // namespace

TEST_CASE("Compose terms (float): the scalar path equals the branching formulas bit for bit",
          "[post][compose][simd]") {
    std::size_t bad = 0;
    for (const Vec3& c : testColours()) {
        for (float e : {1.0f, 0.5f, 4.0f}) {
            bad += same(toneMap(c, e), ref::toneMap(c, e)) ? 0 : 1;
        }
        for (float k : {0.0f, 1.0f, 1.3f}) {
            bad += same(applyContrast(c, k), ref::contrast(c, k)) ? 0 : 1;
        }
        bad += same(rgbToHsv(c), ref::rgbToHsv(c)) ? 0 : 1;
        bad += same(luminance709(c), ref::luminance(c)) ? 0 : 1;
        for (float s : {0.0f, 1.0f, 2.0f}) {
            bad += same(applySaturation(c, s), ref::saturation(c, s)) ? 0 : 1;
        }
        bad += same(copyPixel(c), sat(c)) ? 0 : 1;
        // The HSV round trip on the domain Compose gives it (contrast's output is in [0, 1]).
        const Vec3 c01 = sat(c);
        for (float dh : {0.0f, 0.25f, -0.7f, 1.0f, -1.0f}) {
            bad += same(hueShift(c01, dh), ref::hueShift(c01, dh)) ? 0 : 1;
        }
        bad += same(hsvToRgb(ref::rgbToHsv(c01)), ref::hsvToRgb(ref::rgbToHsv(c01))) ? 0 : 1;
    }
    // Hues at and next to the sector boundaries, the wrap at 1 included.
    for (float h :
         {0.0f, 1.0f / 6.0f, 0.5f, 5.0f / 6.0f, std::nextafter(1.0f, 0.0f), 1.0f, 1.5f, -0.25f}) {
        const Vec3 hsv(h, 0.7f, 0.9f);
        bad += same(hsvToRgb(hsv), ref::hsvToRgb(hsv)) ? 0 : 1;
    }
    CHECK(bad == 0u);
    // 6h rounding to 6 is sector 0: hue 1 is red again.
    CHECK(hsvToRgb(Vec3(1.0f, 1.0f, 1.0f)) == Vec3(1.0f, 0.0f, 0.0f));
    CHECK(rgbToHsv(Vec3(0.9f, 0.3f, std::nextafter(0.3f, 1.0f))).x < 1.0f);
}

TEST_CASE("postProcess: every SIMD target equals the scalar path bit for bit, with the fused "
          "8-bit encode",
          "[post][compose][simd]") {
    const std::vector<Vec3> colours = testColours();
    const int w = 37, h = int((colours.size() + 36) / 37); // 37: every lane count leaves a tail
    const std::size_t n = std::size_t(w) * std::size_t(h);
    const std::vector<float> rgba = rgbaImage(colours, w, h);
    std::vector<float> rgb(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t k = 0; k < 3; ++k) {
            rgb[3 * i + k] = rgba[4 * i + k];
        }
    }
    const std::vector<ComposeParams> params = composeAndCopyParams();

    for (const ComposeParams& p : params) {
        // The expectation: the branching formulas per pixel, then the pow-based encode.
        std::vector<float> want(3 * n);
        std::vector<std::uint8_t> want8(3 * n);
        for (std::size_t i = 0; i < n; ++i) {
            const Vec3 c(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]);
            const Vec3 o = p.enabled ? ref::compose(c, p) : sat(c);
            REQUIRE(same(composePixel(c, p), ref::compose(c, p)));
            for (int k = 0; k < 3; ++k) {
                want[3 * i + std::size_t(k)] = o[k];
                want8[3 * i + std::size_t(k)] = encodeSrgb8Value(o[k]);
            }
        }
        test::forEachSimdTarget([&](const SimdTarget&) {
            INFO("compose " << p.enabled << ", exposure " << p.exposure << ", hue shift "
                            << p.hueShift);
            std::vector<float> out(3 * n, -1.0f), out3(3 * n, -1.0f);
            std::vector<std::uint8_t> out8(3 * n, 7);
            postProcess(p, w, h, PostInput{rgba.data(), 4}, out.data(), out8.data());
            postProcess(p, w, h, rgb.data(), out3.data());
            std::size_t bad = 0, bad3 = 0, bad8 = 0;
            for (std::size_t i = 0; i < 3 * n; ++i) {
                bad += same(out[i], want[i]) ? 0 : 1;
                bad3 += same(out3[i], want[i]) ? 0 : 1;
                bad8 += out8[i] == want8[i] ? 0 : 1;
            }
            CHECK(bad == 0u);
            CHECK(bad3 == 0u);
            CHECK(bad8 == 0u);
        });
    }
}

// The pass composes a vector whose lanes all hold one colour once and copies the result to the
// next vectors of the same bits (src/passes/post.cpp, SameColour). Runs of one colour, and runs
// that differ from it in one channel, in one lane, or only in the sign of a zero, or hold NaN,
// must each come out as composing every pixel by itself.
TEST_CASE("postProcess: runs of one colour equal composing each pixel", "[post][compose][simd]") {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    struct Run {
        Vec3 c;
        int n;
    };
    const Vec3 bg(0.55f, 0.42f, 0.36f);
    const std::vector<Run> runs = {
        {bg, 70},
        {Vec3(0.55f, 0.43f, 0.36f), 40}, // g alone differs
        {Vec3(0.55f, 0.42f, 0.37f), 40}, // b alone differs
        {Vec3(0.56f, 0.42f, 0.36f), 40}, // r alone differs
        {bg, 37},
        {Vec3(0.1f, 0.9f, 0.2f), 1}, // one lane inside a run
        {bg, 60},
        {Vec3(0.0f, 0.0f, 0.0f), 40}, // +0 then -0 in each channel
        {Vec3(-0.0f, 0.0f, 0.0f), 40},
        {Vec3(-0.0f, -0.0f, 0.0f), 40},
        {Vec3(-0.0f, -0.0f, -0.0f), 40},
        {Vec3(1.5f, 0.5f, 0.25f), 40}, // Copy saturates this one
        {Vec3(nan, 0.5f, 0.25f), 40},
        {Vec3(1.5f, 0.5f, 0.25f), 40},
        {Vec3(inf, -inf, 2.0f), 40},
        {bg, 90},
    };
    std::vector<Vec3> colours;
    for (const Run& r : runs) {
        colours.insert(colours.end(), static_cast<std::size_t>(r.n), r.c);
    }
    const int w = 67, h = int((colours.size() + 66) / 67); // rows end inside vectors and runs
    colours.resize(std::size_t(w) * std::size_t(h), bg);
    const std::size_t n = colours.size();
    const std::vector<float> rgba = rgbaImage(colours, w, h);
    const std::vector<ComposeParams> params = composeAndCopyParams();
    for (const ComposeParams& p : params) {
        std::vector<float> want(3 * n);
        for (std::size_t i = 0; i < n; ++i) {
            const Vec3 o = p.enabled ? ref::compose(colours[i], p) : sat(colours[i]);
            for (int k = 0; k < 3; ++k) {
                want[3 * i + std::size_t(k)] = o[k];
            }
        }
        test::forEachSimdTarget([&](const SimdTarget&) {
            INFO("compose " << p.enabled << ", exposure " << p.exposure);
            std::vector<float> out(3 * n, -1.0f);
            postProcess(p, w, h, PostInput{rgba.data(), 4}, out.data(), nullptr);
            // The double pipeline's pass against each pixel alone (a 1x1 image: one lane).
            const std::vector<double> rgbaD(rgba.begin(), rgba.end());
            std::vector<float> outD(3 * n, -1.0f);
            postProcess(p, w, h, PostInputT<double>{rgbaD.data(), 4}, outD.data(), nullptr);
            std::size_t bad = 0, badD = 0;
            for (std::size_t i = 0; i < n; ++i) {
                float one[3] = {-1.0f, -1.0f, -1.0f};
                postProcess(p, 1, 1, PostInputT<double>{rgbaD.data() + 4 * i, 4}, one, nullptr);
                for (std::size_t k = 0; k < 3; ++k) {
                    bad += same(out[3 * i + k], want[3 * i + k]) ? 0 : 1;
                    badD += same(outD[3 * i + k], one[k]) ? 0 : 1;
                }
            }
            CHECK(bad == 0u);
            CHECK(badD == 0u);
        });
    }
}

TEST_CASE("encodeSrgb8: every SIMD target equals the pow-based encode", "[post][srgb][simd]") {
    std::vector<float> v = {0.0f,
                            -0.0f,
                            -1.0f,
                            1.0f,
                            std::nextafter(1.0f, 0.0f),
                            1.0000001f,
                            1e30f,
                            std::numeric_limits<float>::infinity(),
                            -std::numeric_limits<float>::infinity(),
                            std::numeric_limits<float>::quiet_NaN(),
                            std::numeric_limits<float>::denorm_min()};
    for (int k = 1; k < 256; ++k) {
        const float t = srgb8EncodeThresholds()[std::size_t(k)];
        v.push_back(t);
        v.push_back(std::nextafter(t, 0.0f));
    }
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-0.1f, 1.1f);
    while (v.size() % 3 != 0 || v.size() < 30000) {
        v.push_back(u(rng));
    }
    std::vector<std::uint8_t> want(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
        want[i] = encodeSrgb8Value(v[i]);
        REQUIRE(encodeSrgb8Table(v[i]) == want[i]);
    }
    test::forEachSimdTarget([&](const SimdTarget&) {
        std::vector<std::uint8_t> out(v.size(), 7);
        encodeSrgb8(v.data(), v.size() / 3, out.data());
        CHECK(out == want);
    });
}

TEST_CASE("srgb8EncodeBuckets: no bucket spans more than two codes", "[post][srgb]") {
    const Srgb8EncodeBuckets& b = srgb8EncodeBuckets();
    REQUIRE(b.entry.size() == std::size_t(b.lastKey - b.firstKey + 1));
    const auto code = [&](std::int32_t k) {
        return b.entry[std::size_t(k - b.firstKey)] >> Srgb8EncodeBuckets::kCodeShift;
    };
    CHECK(code(b.firstKey) == 0);
    CHECK(code(b.lastKey) == 255);
    for (std::int32_t k = b.firstKey; k < b.lastKey; ++k) {
        // The last float of bucket k encodes at most one code above its first.
        const float last = std::bit_cast<float>((std::uint32_t(k + 1) << b.kShift) - 1u);
        CHECK(int(encodeSrgb8Value(last)) - code(k) <= 1);
    }
}
