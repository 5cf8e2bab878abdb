// sRGB transfer functions, the 256-entry decode table and the 8-bit encoder (spec §11,
// raster spec §4.11).
#include <bit>
#include <cstdint>
#include <limits>
#include <thread>
#include <vector>

#include <tbb/global_control.h>

#include "sandref/core/srgb.h"
#include "support/shading.h"

using namespace sandref;
using namespace sandref::test;

namespace {

// The sRGB decode written out from the Khronos Data Format definition, in double.
double eotfRef(double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// The two branches of each curve meet to within this (the standard's rounded constants leave
// a gap of a few 1e-9 at the joins).
constexpr double kJoinGap = 1e-7;

} // namespace

TEST_CASE("srgb8ToLinearTable: every code equals the double formula rounded once",
          "[post][color]") {
    const std::array<float, 256>& t = srgb8ToLinearTable();
    for (int i = 0; i < 256; ++i) {
        CHECK(t[std::size_t(i)] == float(eotfRef(double(i) / 255.0)));
        CHECK(srgb8ToLinear(std::uint8_t(i)) == t[std::size_t(i)]);
    }
    CHECK(t[0] == 0.0f);
    CHECK(t[255] == 1.0f);
    for (int i = 1; i < 256; ++i) {
        CHECK(t[std::size_t(i)] > t[std::size_t(i - 1)]);
    }
}

TEMPLATE_TEST_CASE("srgbEotf and srgbOetf: known values, continuity, inverse pair", "[post][color]",
                   float, double) {
    using T = TestType;
    CHECK(srgbEotf(T(0)) == T(0));
    CHECK_THAT(double(srgbEotf(T(1))), nearlyExact<T>(1.0));
    CHECK_THAT(double(srgbOetf(T(1))), nearlyExact<T>(1.0));
    CHECK(srgbOetf(T(0)) == T(0));
    CHECK_THAT(double(srgbOetf(T(0.5))), specValue<T>(1.055 * std::pow(0.5, 1 / 2.4) - 0.055, 15));
    // The linear and power segments join continuously.
    CHECK_THAT(0.04045 / 12.92,
               Catch::Matchers::WithinAbs(std::pow((0.04045 + 0.055) / 1.055, 2.4), kJoinGap));
    CHECK_THAT(12.92 * 0.0031308,
               Catch::Matchers::WithinAbs(1.055 * std::pow(0.0031308, 1 / 2.4) - 0.055, kJoinGap));
    for (int i = 0; i <= 1000; ++i) {
        const T x = T(i) / T(1000);
        CHECK_THAT(double(srgbEotf(srgbOetf(x))),
                   Catch::Matchers::WithinAbs(double(x), 4 * kRelTol<T>));
    }
}

TEST_CASE("encodeSrgb8Value: all 256 codes survive decode then encode", "[post][color]") {
    for (int i = 0; i < 256; ++i) {
        const float lin = srgb8ToLinear(std::uint8_t(i));
        CHECK(int(encodeSrgb8Value(lin)) == i);
        CHECK(int(encodeSrgb8Value(double(lin))) == i);
    }
}

TEMPLATE_TEST_CASE("encodeSrgb8Value: clamps, rounds half up, maps NaN to 0", "[post][color]",
                   float, double) {
    using T = TestType;
    CHECK(encodeSrgb8Value(T(-1)) == 0);
    CHECK(encodeSrgb8Value(T(7)) == 255);
    CHECK(encodeSrgb8Value(std::numeric_limits<T>::quiet_NaN()) == 0);
    CHECK(encodeSrgb8Value(T(0.5)) == 188); // 255 * 0.735357 = 187.516
    // Linear segment: x = 0.5 / (255 * 12.92) encodes to exactly 0.5 -> rounds up to 1.
    CHECK(encodeSrgb8Value(T(0.5) / (T(255) * T(12.92)) * T(1.000001)) == 1);
    CHECK(encodeSrgb8Value(T(0.49) / (T(255) * T(12.92))) == 0);
}

TEST_CASE("encodeSrgb8: buffer encode equals the per-value encode for any thread count",
          "[post][color]") {
    std::vector<float> rgb(3 * 50000);
    for (std::size_t i = 0; i < rgb.size(); ++i) {
        rgb[i] = float(i % 1201) / 1000.0f - 0.1f; // covers < 0, [0, 1] and > 1
    }
    std::vector<std::uint8_t> many(rgb.size()), one(rgb.size());
    encodeSrgb8(rgb.data(), rgb.size() / 3, many.data());
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        encodeSrgb8(rgb.data(), rgb.size() / 3, one.data());
    }
    CHECK(many == one);
    for (std::size_t i = 0; i < rgb.size(); i += 97) {
        CHECK(many[i] == encodeSrgb8Value(rgb[i]));
    }
}

TEST_CASE("encodeSrgb8Table: equals the pow-based encoder for every float in [0, 1]",
          "[post][srgb]") {
    // Exhaustive over the ~1.07e9 floats of [0, 1] (the table's correctness rests on the
    // encoder being monotone there), plus values outside the range and NaN.
    const std::uint32_t one = std::bit_cast<std::uint32_t>(1.0f);
    // Two plain threads (their join is visible to ThreadSanitizer, unlike TBB's work stealing).
    const auto count = [](std::uint64_t begin, std::uint64_t end, std::uint64_t* bad) {
        std::uint64_t n = 0;
        for (std::uint64_t u = begin; u < end; ++u) {
            const float x = std::bit_cast<float>(static_cast<std::uint32_t>(u));
            n += encodeSrgb8Table(x) != encodeSrgb8Value(x) ? 1u : 0u;
        }
        *bad = n;
    };
    const std::uint64_t total = std::uint64_t{one} + 1, half = total / 2;
    std::uint64_t bad0 = 0, bad1 = 0;
    std::thread worker(count, half, total, &bad1);
    count(0, half, &bad0);
    worker.join();
    const std::uint64_t mismatches = bad0 + bad1;
    CHECK(mismatches == 0u);
    for (float x :
         {-1.0f, -0.0f, 1.0000001f, 4.0f, std::numeric_limits<float>::infinity(),
          -std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN()}) {
        CHECK(encodeSrgb8Table(x) == encodeSrgb8Value(x));
    }
    CHECK(encodeSrgb8Table(1.0f) == 255);
}
