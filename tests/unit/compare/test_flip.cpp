// FLIP: constant-colour pairs against a hand computation of the published algorithm (written
// here independently, in double), and agreement with NVIDIA's own tool on small images.
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "sandref/compare/compare.h"
#include "sandref/compare/flip.h"

using namespace sandref;
using namespace sandref::compare;
using Catch::Matchers::WithinAbs;

namespace {

using V3 = std::array<double, 3>;

// Rec.709 primaries and the white (0.31271, 0.32902) behind the white point constants
// (0.950428545, 1, 1.088900371): M = P diag(P^-1 W), P's columns the primaries' XYZ at Y = 1.
std::array<V3, 3> rgbToXyz() {
    const double px[3] = {0.64, 0.30, 0.15}, py[3] = {0.33, 0.60, 0.06};
    std::array<V3, 3> P{};
    for (int c = 0; c < 3; ++c) {
        P[0][c] = px[c] / py[c];
        P[1][c] = 1.0;
        P[2][c] = (1.0 - px[c] - py[c]) / py[c];
    }
    const V3 W = {0.31271 / 0.32902, 1.0, (1.0 - 0.31271 - 0.32902) / 0.32902};
    // P^-1 by the adjugate.
    const double det = P[0][0] * (P[1][1] * P[2][2] - P[1][2] * P[2][1]) -
                       P[0][1] * (P[1][0] * P[2][2] - P[1][2] * P[2][0]) +
                       P[0][2] * (P[1][0] * P[2][1] - P[1][1] * P[2][0]);
    std::array<V3, 3> inv{};
    inv[0] = {P[1][1] * P[2][2] - P[1][2] * P[2][1], P[0][2] * P[2][1] - P[0][1] * P[2][2],
              P[0][1] * P[1][2] - P[0][2] * P[1][1]};
    inv[1] = {P[1][2] * P[2][0] - P[1][0] * P[2][2], P[0][0] * P[2][2] - P[0][2] * P[2][0],
              P[0][2] * P[1][0] - P[0][0] * P[1][2]};
    inv[2] = {P[1][0] * P[2][1] - P[1][1] * P[2][0], P[0][1] * P[2][0] - P[0][0] * P[2][1],
              P[0][0] * P[1][1] - P[0][1] * P[1][0]};
    V3 s{};
    for (int r = 0; r < 3; ++r) {
        s[r] = (inv[r][0] * W[0] + inv[r][1] * W[1] + inv[r][2] * W[2]) / det;
    }
    std::array<V3, 3> M{};
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            M[r][c] = P[r][c] * s[c];
        }
    }
    return M;
}

// CIELAB of linear RGB, with a* and b* scaled by 0.01 L* (the Hunt adjustment).
V3 labHunt(const V3& rgb) {
    static const auto M = rgbToXyz();
    const V3 white = {0.950428545, 1.0, 1.088900371};
    double f[3];
    for (int r = 0; r < 3; ++r) {
        const double t = (M[r][0] * rgb[0] + M[r][1] * rgb[1] + M[r][2] * rgb[2]) / white[r];
        const double d = 6.0 / 29.0;
        f[r] = t > d * d * d ? std::cbrt(t) : t / (3.0 * d * d) + 4.0 / 29.0;
    }
    const double L = 116.0 * f[1] - 16.0;
    return {L, 0.01 * L * 500.0 * (f[0] - f[1]), 0.01 * L * 200.0 * (f[1] - f[2])};
}

double hyab07(const V3& a, const V3& b) {
    return std::pow(std::fabs(a[0] - b[0]) + std::hypot(a[1] - b[1], a[2] - b[2]), 0.7);
}

// FLIP of two constant images: no edges or points, so the feature term is 0 and FLIP is the
// remapped colour distance; the CSF filters (unit sum, clamped borders) leave a constant as is.
double expectedFlip(const V3& ref, const V3& test) {
    const double cmax = hyab07(labHunt({0, 1, 0}), labHunt({0, 0, 1}));
    const double knee = 0.4 * cmax, d = hyab07(labHunt(ref), labHunt(test));
    return d < knee ? d * 0.95 / knee : 0.95 + (d - knee) / (cmax - knee) * 0.05;
}

Image constant(const V3& rgb, const char* file) {
    Image img;
    img.file = file;
    img.width = 20;
    img.height = 12;
    img.channels = {"R", "G", "B"};
    for (std::size_t p = 0; p < img.pixels(); ++p) {
        for (double v : rgb) {
            img.values.push_back(static_cast<float>(v));
        }
    }
    return img;
}

// LDR-FLIP of two constant images (linear values), every pixel checked.
void checkConstantPair(const V3& ref, const V3& test, double expected) {
    const Image a = constant(ref, "ref"), b = constant(test, "test");
    const std::vector<float> map =
        ldrFlip(a.values.data(), b.values.data(), a.width, a.height, kDefaultPpd);
    // float arithmetic through the filters and colour transforms: a few float ULPs of values ~100
    for (float v : map) {
        REQUIRE_THAT(static_cast<double>(v), WithinAbs(expected, 2e-6));
    }
    CompareOptions o;
    o.flip.mode = FlipMode::Ldr;
    const Report r = compareImages(a, b, o);
    REQUIRE(r.layers[0].flip);
    CHECK(!r.layers[0].flip->hdr);
    CHECK_THAT(r.layers[0].flip->pooled.mean, WithinAbs(expected, 2e-6));
    CHECK_THAT(static_cast<double>(r.layers[0].flip->pooled.weightedMedian),
               WithinAbs(expected, 2e-6));
}

} // namespace

TEST_CASE("flip: white against black", "[compare][flip]") {
    const double e = expectedFlip({1, 1, 1}, {0, 0, 0});
    // HyAB = |100 - 0| + 0 = 100; 100^0.7 = 25.12 lies above the knee 0.4 * cmax, cmax ~ 41.3.
    CHECK(e > 0.95);
    CHECK(e < 1.0);
    checkConstantPair({1, 1, 1}, {0, 0, 0}, e);
}

TEST_CASE("flip: green against blue is the largest error, 1", "[compare][flip]") {
    CHECK(expectedFlip({0, 1, 0}, {0, 0, 1}) == 1.0);
    checkConstantPair({0, 1, 0}, {0, 0, 1}, 1.0);
    const float g[3] = {0, 1, 0}, b[3] = {0, 0, 1};
    CHECK_THAT(static_cast<double>(flipColorError(g, b)), WithinAbs(1.0, 1e-6));
}

TEST_CASE("flip: close colours fall on the linear part of the remap", "[compare][flip]") {
    const V3 a = {0.2, 0.5, 0.1}, b = {0.25, 0.45, 0.12};
    const double e = expectedFlip(a, b);
    CHECK(e < 0.95);
    checkConstantPair(a, b, e);
    // Out-of-range values are clamped to [0, 1] first.
    checkConstantPair({1.5, -0.2, 0.3}, {1, 0, 0.3}, 0.0);
}

// Facts: NVIDIA's FLIP C++ tool, version 1.6 (github.com/NVlabs/flip, commit 1eb247c), built
// with CMake from src/cpp in Release, run as
//   flip -r tests/data/compare/<ref> -t tests/data/compare/<test> [-cstart S -cstop E]
// at its default 67 PPD; it prints means with six decimals. Our float implementation follows a
// different loop order (and cbrt for the cube root), so means agree to float rounding of the
// per-pixel errors: |ours - theirs| <= 2e-5 (the largest difference seen was 9e-6, on the edge
// pair, where a pixel's error is steep in its inputs).
namespace {

constexpr double kAgreement = 2e-5;

FlipStats flipOf(const std::string& ref, const std::string& test, const CompareOptions& o = {}) {
    const std::string d = std::string(SANDREF_SOURCE_DIR) + "/tests/data/compare/";
    const Report r = compareImages(readImage(d + ref), readImage(d + test), o);
    REQUIRE(r.layers.size() == 1);
    REQUIRE(r.layers[0].flip);
    return *r.layers[0].flip;
}

} // namespace

TEST_CASE("flip: agrees with NVIDIA's tool on a crop of its reference image (LDR)",
          "[compare][flip]") {
    // crop_ref.png: 128x96 crop of images/reference.png; crop_test.png: blurred 3x3 plus
    // Gaussian noise (oiiotool --blur 3x3 --noise:type=gaussian:stddev=0.04:seed=7).
    const FlipStats f = flipOf("crop_ref.png", "crop_test.png");
    CHECK(!f.hdr);
    CHECK_THAT(f.pooled.mean, WithinAbs(0.078094, kAgreement));
    CHECK_THAT(static_cast<double>(f.pooled.weightedMedian), WithinAbs(0.087337, kAgreement));
    CHECK_THAT(static_cast<double>(f.pooled.weightedQ1), WithinAbs(0.066027, kAgreement));
    CHECK_THAT(static_cast<double>(f.pooled.weightedQ3), WithinAbs(0.112251, kAgreement));
    CHECK_THAT(static_cast<double>(f.pooled.max), WithinAbs(0.465318, kAgreement));
}

TEST_CASE("flip: agrees with NVIDIA's tool on a one-pixel edge shift (LDR)", "[compare][flip]") {
    // 64x48, black left half and white right half; the test's edge one pixel to the right.
    const FlipStats f = flipOf("edge_ref.png", "edge_test.png");
    CHECK_THAT(f.pooled.mean, WithinAbs(0.051732, kAgreement));
    CHECK_THAT(static_cast<double>(f.pooled.max), WithinAbs(0.772917, kAgreement));
}

TEST_CASE("flip: agrees with NVIDIA's tool in HDR with its automatic exposures",
          "[compare][flip]") {
    // 64x48 crops of the pair above, linearised and scaled by 4 (float EXR).
    const FlipStats f = flipOf("hdr_ref.exr", "hdr_test.exr");
    CHECK(f.hdr);
    CHECK_THAT(static_cast<double>(f.range.start), WithinAbs(1.7533, 5e-5));
    CHECK_THAT(static_cast<double>(f.range.stop), WithinAbs(3.8792, 5e-5));
    CHECK(f.range.count == 3);
    CHECK_THAT(f.pooled.mean, WithinAbs(0.238027, kAgreement));
    CHECK_THAT(static_cast<double>(f.pooled.max), WithinAbs(0.692677, kAgreement));
}

TEST_CASE("flip: a black background needs and accepts an explicit exposure range",
          "[compare][flip]") {
    // 48x32 black with a 6x6 square of (6, 5, 3), moved by one pixel in the test; NVIDIA's
    // tool run with -cstart -3 -cstop 1.
    CompareOptions o;
    o.thresholds.flipMean = 0.5;
    const std::string d = std::string(SANDREF_SOURCE_DIR) + "/tests/data/compare/";
    CHECK_THROWS_WITH(
        compareImages(readImage(d + "dark_ref.exr"), readImage(d + "dark_test.exr"), o),
        Catch::Matchers::Contains("give --flip-exposure START:STOP"));
    o.flip.exposureStart = -3.0f;
    o.flip.exposureStop = 1.0f;
    const FlipStats f = flipOf("dark_ref.exr", "dark_test.exr", o);
    CHECK(f.range.count == 4);
    CHECK_THAT(f.pooled.mean, WithinAbs(0.038381, kAgreement));
    CHECK_THAT(static_cast<double>(f.pooled.max), WithinAbs(0.707928, kAgreement));
}

TEST_CASE("flip: weighted quartiles of a known map", "[compare][flip]") {
    // Sorted 0.1, 0.2, 0.3, 0.4: total 1.0; running sums 0.1, 0.3, 0.6, 1.0.
    const FlipPooled p = poolFlip({0.4f, 0.1f, 0.3f, 0.2f});
    CHECK(p.weightedQ1 == 0.2f);     // first running sum above 0.25
    CHECK(p.weightedMedian == 0.3f); // above 0.5
    CHECK(p.weightedQ3 == 0.4f);     // above 0.75
    CHECK(p.min == 0.1f);
    CHECK(p.max == 0.4f);
    CHECK_THAT(p.mean, WithinAbs(0.25, 1e-8));
}

TEST_CASE("flip: HDR-FLIP of equal images is exactly 0, skipped or computed", "[compare][flip]") {
    // 24x16 of varied colours, finite, then with one NaN and one infinite value (which spread
    // over the whole frame through the filters). The first pair of each is equal bit for bit (the
    // filters are skipped); the second differs only in the sign of one zero, so its bits differ
    // and every exposure is filtered, and must give the same zeros.
    const int w = 24, h = 16;
    const std::size_t n = static_cast<std::size_t>(w) * h;
    std::vector<float> finite(3 * n);
    for (std::size_t i = 0; i < finite.size(); ++i) {
        finite[i] = static_cast<float>((i * 37) % 101) / 25.0f; // 0 at i = 0, up to 4
    }
    std::vector<float> special = finite;
    special[3 * 50 + 1] = std::numeric_limits<float>::quiet_NaN();
    special[3 * 200 + 2] = std::numeric_limits<float>::infinity();
    const ExposureRange range{-1.0f, 2.0f, 4};
    for (const std::vector<float>* a : {&finite, &special}) {
        std::vector<float> signedZero = *a;
        REQUIRE(signedZero[0] == 0.0f);
        signedZero[0] = -0.0f;
        const std::vector<float>* tests[] = {a, &signedZero};
        for (const std::vector<float>* test : tests) {
            std::vector<float> index;
            const std::vector<float> m =
                hdrFlip(a->data(), test->data(), w, h, 67.02f, range, ToneMapper::Aces, &index);
            REQUIRE(m.size() == n);
            REQUIRE(index.size() == n);
            for (std::size_t p = 0; p < n; ++p) {
                CHECK(m[p] == 0.0f);
                CHECK(index[p] == 0.0f);
            }
        }
    }
    // Not vacuous: one value changed gives an error at that pixel.
    std::vector<float> changed = finite;
    changed[3 * 100] += 1.0f;
    const std::vector<float> m =
        hdrFlip(finite.data(), changed.data(), w, h, 67.02f, range, ToneMapper::Aces);
    CHECK(m[100] > 0.0f);
}

TEST_CASE("flip: only rows within the filters' reach of a difference have an error",
          "[compare][flip]") {
    // A grey 40x64 frame whose test differs in one pixel at (20, 30). FLIP's widest filter (the
    // colour one, Cz's wide Gaussian) reaches 10 rows at the default 67.02 pixels per degree, so
    // row 30 + 10 still has an error and row 30 + 11 has exactly none: the rows farther than
    // that are not filtered at all, and the ones that are must see every row they reach.
    const int w = 40, h = 64;
    const std::size_t n = static_cast<std::size_t>(w) * h;
    const std::vector<float> ref(3 * n, 0.25f);
    std::vector<float> test = ref;
    const std::size_t at = 30 * static_cast<std::size_t>(w) + 20;
    test[3 * at] = 0.75f;
    const std::vector<float> ldr = ldrFlip(ref.data(), test.data(), w, h, 67.02f);
    const std::vector<float> hdr =
        hdrFlip(ref.data(), test.data(), w, h, 67.02f, {-2.0f, 1.0f, 3}, ToneMapper::Aces);
    for (const std::vector<float>* m : {&ldr, &hdr}) {
        CHECK((*m)[at] > 0.1f);
        CHECK((*m)[at + 10 * static_cast<std::size_t>(w)] > 0.0f);
        CHECK((*m)[at - 10 * static_cast<std::size_t>(w)] > 0.0f);
        CHECK((*m)[at + 11 * static_cast<std::size_t>(w)] == 0.0f);
        CHECK((*m)[at - 11 * static_cast<std::size_t>(w)] == 0.0f);
        std::size_t nonzero = 0;
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                const float e = (*m)[static_cast<std::size_t>(y * w + x)];
                nonzero += e != 0.0f ? 1u : 0u;
                if (std::abs(y - 30) > 10) {
                    CHECK(e == 0.0f);
                }
            }
        }
        CHECK(nonzero > 100);
    }
}

#if defined(__GLIBC__)
TEST_CASE("flip: its cube root has the bits of the C library's cbrtf", "[compare][flip]") {
    // Every 61st float from the smallest normal one to 4 (FLIP takes roots of values up to about
    // 1.1), and the powers of two, where the exponent's remainder mod 3 changes.
    std::size_t tested = 0, differ = 0;
    const auto check = [&](float x) {
        ++tested;
        differ += std::bit_cast<std::uint32_t>(flipCubeRoot(x)) !=
                          std::bit_cast<std::uint32_t>(std::cbrt(x))
                      ? 1u
                      : 0u;
    };
    for (std::uint32_t b = 0x00800000u; b <= std::bit_cast<std::uint32_t>(4.0f); b += 61u) {
        check(std::bit_cast<float>(b));
    }
    for (int e = -126; e < 128; ++e) {
        check(std::ldexp(1.0f, e));
    }
    CHECK(tested > 17000000u);
    CHECK(differ == 0u);
}
#endif
