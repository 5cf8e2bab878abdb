// Post-processing (spec §11): the Compose steps, HSV, Copy, bloom and the image driver.
#include <vector>

#include <tbb/global_control.h>

#include "sandref/core/srgb.h"
#include "sandref/passes/post.h"
#include "sandref/shading/compose.h"
#include "support/shading.h"

using namespace sandref;
using namespace sandref::test;

namespace {

// Spec §11: "with dh = 0 the HSV round trip is identity only to ~1e-6".
constexpr double kHsvRoundTrip = 1e-6;

// Sums of normalised float Gaussian weights (up to ~50 taps) deviate from 1 by float rounding.
constexpr double kKernelSum = 1e-6;

// k[a] * (k[b] * v) vs k[b] * (k[a] * v): two float roundings each.
constexpr double kTransposeRel = 4.0 * double(std::numeric_limits<float>::epsilon());

template <typename T>
void checkVec(const Vec3T<T>& v, const Vec3T<T>& e, double tol) {
    CHECK_THAT(double(v.x), Catch::Matchers::WithinAbs(double(e.x), tol));
    CHECK_THAT(double(v.y), Catch::Matchers::WithinAbs(double(e.y), tol));
    CHECK_THAT(double(v.z), Catch::Matchers::WithinAbs(double(e.z), tol));
}

std::vector<float> testImage(int w, int h) {
    std::vector<float> img(std::size_t(w) * std::size_t(h) * 3);
    for (std::size_t i = 0; i < img.size(); ++i) {
        img[i] = float((i * 7919) % 4001) / 1000.0f; // 0 .. 4, HDR
    }
    return img;
}

} // namespace

TEMPLATE_TEST_CASE("composePixel: spec 11 test values", "[post][compose][spec]", float, double) {
    using T = TestType;
    const ComposeParams p;
    ComposeTrace<T> tr;
    const Vec3T<T> out = composePixel(Vec3T<T>(T(1)), p, &tr);
    CHECK_THAT(double(tr.c1.x), specValue<T>(0.6321206));
    CHECK_THAT(double(srgbOetf(out.x)), specValue<T>(0.8164700));
    CHECK_THAT(double(srgbOetf(out.z)), specValue<T>(0.8164700));
    ComposeTrace<T> t4;
    (void)composePixel(Vec3T<T>(T(4), T(0), T(0)), p, &t4);
    CHECK_THAT(double(t4.c1.x), specValue<T>(0.9816844));
    CHECK(t4.c1.y == T(0));
    CHECK(composePixel(Vec3T<T>(T(0)), p) == Vec3T<T>(T(0)));
}

TEMPLATE_TEST_CASE("composePixel: with defaults equals the tone map", "[post][compose]", float,
                   double) {
    using T = TestType;
    RandomDirs<T> rd(101);
    for (int i = 0; i < 5000; ++i) {
        const Vec3T<T> c(rd.uniform(0, 8), rd.uniform(0, 8), rd.uniform(0, 8));
        checkVec(composePixel(c, ComposeParams{}), toneMap(c, T(1)), kHsvRoundTrip);
    }
}

TEMPLATE_TEST_CASE("toneMap and applyContrast: exposure scales, K = 1 is identity",
                   "[post][compose]", float, double) {
    using T = TestType;
    const Vec3T<T> c(T(0.3), T(1.7), T(5));
    CHECK(toneMap(c, T(2)) == toneMap(T(2) * c, T(1)));
    CHECK_THAT(double(toneMap(c, T(1)).x), specValue<T>(1.0 - std::exp(-0.3), 15));
    const Vec3T<T> g(T(0.1), T(0.3), T(0.75));
    checkVec(applyContrast(g, T(1)), g, double(std::numeric_limits<T>::epsilon()));
    CHECK(applyContrast(g, T(0)) == Vec3T<T>(T(0.5)));
    checkVec(applyContrast(g, T(2)), Vec3T<T>(T(0), T(0.1), T(1)), 4 * kRelTol<T>);
}

TEMPLATE_TEST_CASE("rgbToHsv and hsvToRgb: primaries, grey, round trip below 1e-6",
                   "[post][compose][hsv]", float, double) {
    using T = TestType;
    checkVec(rgbToHsv(Vec3T<T>(T(1), T(0), T(0))), Vec3T<T>(T(0), T(1), T(1)), kHsvRoundTrip);
    checkVec(rgbToHsv(Vec3T<T>(T(0), T(1), T(0))), Vec3T<T>(T(1) / T(3), T(1), T(1)),
             kHsvRoundTrip);
    checkVec(rgbToHsv(Vec3T<T>(T(0), T(0), T(1))), Vec3T<T>(T(2) / T(3), T(1), T(1)),
             kHsvRoundTrip);
    checkVec(rgbToHsv(Vec3T<T>(T(1), T(0), T(1))), Vec3T<T>(T(5) / T(6), T(1), T(1)),
             kHsvRoundTrip);
    const Vec3T<T> grey = rgbToHsv(Vec3T<T>(T(0.4)));
    CHECK(grey.x == T(0));
    CHECK(grey.y == T(0));
    CHECK(grey.z == T(0.4));
    CHECK(rgbToHsv(Vec3T<T>(T(0))) == Vec3T<T>(T(0)));
    RandomDirs<T> rd(103);
    double worst = 0.0;
    for (int i = 0; i < 20000; ++i) {
        const Vec3T<T> c(rd.uniform(0, 1), rd.uniform(0, 1), rd.uniform(0, 1));
        const Vec3T<T> hsv = rgbToHsv(c);
        REQUIRE(hsv.x >= T(0));
        REQUIRE(hsv.x < T(1));
        const Vec3T<T> back = hsvToRgb(hsv);
        for (int k = 0; k < 3; ++k) {
            worst = std::max(worst, std::abs(double(back[k]) - double(c[k])));
        }
    }
    CHECK(worst < kHsvRoundTrip);
}

TEMPLATE_TEST_CASE("hueShift: a third of a turn maps red to green, a full turn is identity",
                   "[post][compose][hsv]", float, double) {
    using T = TestType;
    const Vec3T<T> red(T(1), T(0), T(0));
    checkVec(hueShift(red, T(1) / T(3)), Vec3T<T>(T(0), T(1), T(0)), kHsvRoundTrip);
    checkVec(hueShift(red, T(-1) / T(3)), Vec3T<T>(T(0), T(0), T(1)), kHsvRoundTrip);
    const Vec3T<T> c(T(0.2), T(0.5), T(0.9));
    checkVec(hueShift(c, T(1)), c, kHsvRoundTrip);
    checkVec(hueShift(c, T(-1)), c, kHsvRoundTrip);
    checkVec(hueShift(c, T(0.5)), Vec3T<T>(T(0.9), T(0.6), T(0.2)), kHsvRoundTrip); // complement
}

TEMPLATE_TEST_CASE("applySaturation: 0 gives Rec. 709 grey, 1 is identity, clamped",
                   "[post][compose]", float, double) {
    using T = TestType;
    const Vec3T<T> c(T(0.2), T(0.5), T(0.9));
    const double y = 0.2126 * 0.2 + 0.7152 * 0.5 + 0.0722 * 0.9;
    CHECK_THAT(double(luminance709(c)), specValue<T>(y, 15));
    checkVec(applySaturation(c, T(0)), Vec3T<T>(T(y)), 4 * kRelTol<T>);
    checkVec(applySaturation(c, T(1)), c, 4 * kRelTol<T>);
    const Vec3T<T> s = applySaturation(c, T(4));
    CHECK(s.x == T(0));
    CHECK(s.z == T(1));
    CHECK_THAT(double(luminance709(Vec3T<T>(T(1)))), nearlyExact<T>(1.0));
}

TEMPLATE_TEST_CASE("composePixel: the filter multiplies the final colour", "[post][compose]", float,
                   double) {
    using T = TestType;
    ComposeParams p;
    const Vec3T<T> c(T(0.7), T(1.2), T(0.1));
    const Vec3T<T> base = composePixel(c, p);
    p.filter = Vec3(0.5f, 1.0f, 0.0f);
    const Vec3T<T> f = composePixel(c, p);
    CHECK(f.x == base.x * T(0.5));
    CHECK(f.y == base.y);
    CHECK(f.z == T(0));
}

TEMPLATE_TEST_CASE("copyPixel: clamps to [0, 1]", "[post][compose]", float, double) {
    using T = TestType;
    CHECK(copyPixel(Vec3T<T>(T(-1), T(0.25), T(3))) == Vec3T<T>(T(0), T(0.25), T(1)));
}

TEST_CASE("bloomKernel: normalised, 3 sigma wide, {1} without blur", "[post][bloom]") {
    CHECK(bloomKernel(0.0f) == std::vector<float>{1.0f});
    CHECK(bloomKernel(-2.0f) == std::vector<float>{1.0f});
    for (float s : {0.5f, 1.0f, 2.5f, 8.0f}) {
        const std::vector<float> k = bloomKernel(s);
        CHECK(k.size() == std::size_t(std::ceil(3.0 * double(s))) + 1);
        double sum = double(k[0]);
        for (std::size_t i = 1; i < k.size(); ++i) {
            sum += 2.0 * double(k[i]);
            CHECK(k[i] < k[i - 1]);
        }
        CHECK_THAT(sum, Catch::Matchers::WithinAbs(1.0, kKernelSum));
        // Ratio of neighbouring weights is exp(-(2k+1)/(2 s^2)).
        CHECK_THAT(double(k[1] / k[0]), Catch::Matchers::WithinRel(
                                            std::exp(-1.0 / (2.0 * double(s) * double(s))), 1e-6));
    }
}

TEST_CASE("postProcess: without bloom each pixel is composePixel or copyPixel", "[post][compose]") {
    const int w = 37, h = 23;
    const std::vector<float> in = testImage(w, h);
    std::vector<float> out(in.size());
    ComposeParams p;
    p.exposure = 1.5f;
    p.contrast = 1.2f;
    p.hueShift = 0.1f;
    p.saturation = 0.8f;
    p.filter = Vec3(1.0f, 0.9f, 0.8f);
    postProcess(p, w, h, in.data(), out.data());
    for (std::size_t i = 0; i < in.size(); i += 3) {
        const Vec3 e = composePixel(Vec3(in[i], in[i + 1], in[i + 2]), p);
        CHECK(Vec3(out[i], out[i + 1], out[i + 2]) == e);
    }
    p.enabled = false;
    postProcess(p, w, h, in.data(), out.data());
    for (std::size_t i = 0; i < in.size(); ++i) {
        CHECK(out[i] == std::clamp(in[i], 0.0f, 1.0f));
    }
    // In place gives the same as out of place.
    p.enabled = true;
    std::vector<float> inPlace = in, separate(in.size());
    postProcess(p, w, h, in.data(), separate.data());
    postProcess(p, w, h, inPlace.data(), inPlace.data());
    CHECK(inPlace == separate);
}

TEST_CASE("postProcess: bloom of a constant image adds strength * (c - threshold)",
          "[post][bloom]") {
    const int w = 40, h = 30;
    std::vector<float> in(std::size_t(w) * std::size_t(h) * 3, 3.0f);
    std::vector<float> bloom(in.size());
    BloomParams b;
    b.enabled = true;
    b.threshold = 1.0f;
    b.strength = 0.5f;
    b.radius = 4.0f;
    bloomImage(b, w, h, in.data(), bloom.data());
    for (float v : bloom) {
        REQUIRE_THAT(double(v), Catch::Matchers::WithinAbs(1.0, 2 * kKernelSum));
    }
    ComposeParams p;
    p.enabled = false;
    p.bloom = b;
    std::vector<float> out(in.size());
    postProcess(p, w, h, in.data(), out.data());
    CHECK(out[0] == 1.0f); // Copy of 3 + 1, clamped
}

TEST_CASE("postProcess: bloom spreads an impulse symmetrically and keeps its energy",
          "[post][bloom]") {
    const int w = 41, h = 41;
    std::vector<float> in(std::size_t(w) * std::size_t(h) * 3, 0.0f);
    const std::size_t centre = (std::size_t(20) * std::size_t(w) + 20) * 3;
    in[centre] = 11.0f; // red channel only: bright part 10 above threshold 1
    BloomParams b;
    b.enabled = true;
    b.threshold = 1.0f;
    b.strength = 1.0f;
    b.radius = 2.0f; // 3 sigma = 6 px: the impulse never reaches the border
    std::vector<float> bloom(in.size());
    bloomImage(b, w, h, in.data(), bloom.data());
    double sum = 0.0;
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const std::size_t i = (std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3;
            sum += double(bloom[i]);
            CHECK(bloom[i + 1] == 0.0f);
            const std::size_t mirror =
                (std::size_t(40 - y) * std::size_t(w) + std::size_t(40 - x)) * 3;
            CHECK(bloom[i] == bloom[mirror]);
            const std::size_t transposed = (std::size_t(x) * std::size_t(w) + std::size_t(y)) * 3;
            // Transposing swaps the order of the two weight products: equal up to rounding.
            CHECK_THAT(double(bloom[i]),
                       Catch::Matchers::WithinRel(double(bloom[transposed]), kTransposeRel));
        }
    }
    CHECK_THAT(sum, Catch::Matchers::WithinAbs(10.0, 10.0 * 4 * kKernelSum));
    const std::vector<float> k = bloomKernel(2.0f);
    CHECK(bloom[centre] == (10.0f * k[0]) * k[0]); // one non-zero tap in each pass
}

TEST_CASE("postProcess: identical output for one thread and many", "[post][bloom][threads]") {
    const int w = 120, h = 80;
    const std::vector<float> in = testImage(w, h);
    ComposeParams p;
    p.bloom.enabled = true;
    p.bloom.radius = 3.0f;
    p.hueShift = 0.2f;
    std::vector<float> many(in.size()), one(in.size());
    postProcess(p, w, h, in.data(), many.data());
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        postProcess(p, w, h, in.data(), one.data());
    }
    CHECK(many == one);
}

TEST_CASE("postProcess: the probe traces the pixel it wrote", "[post][compose][trace]") {
    const int w = 16, h = 9;
    const std::vector<float> in = testImage(w, h);
    ComposeParams p;
    p.bloom.enabled = true;
    p.bloom.radius = 1.5f;
    p.saturation = 1.3f;
    std::vector<float> out(in.size());
    ComposeProbe probe;
    probe.x = 5;
    probe.y = 7;
    postProcess(p, w, h, in.data(), out.data(), &probe);
    REQUIRE(probe.filled);
    const std::size_t i = (std::size_t(7) * std::size_t(w) + 5) * 3;
    const ComposeTrace<float>& t = probe.trace;
    CHECK(t.cIn == Vec3(in[i], in[i + 1], in[i + 2]));
    CHECK(t.c == t.cIn + t.bloom);
    CHECK(t.c1 == toneMap(t.c, p.exposure));
    CHECK(t.c5 == Vec3(out[i], out[i + 1], out[i + 2]));
    ComposeProbe outside;
    outside.x = w;
    postProcess(p, w, h, in.data(), out.data(), &outside);
    CHECK_FALSE(outside.filled);
}
