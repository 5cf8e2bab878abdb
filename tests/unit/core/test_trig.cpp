// sandref's sin/atan2 (core/trig.h): every SIMD target returns the scalar function's bits,
// special values, and the error against the correctly rounded result within the bounds
// docs/performance.md states ("sin and atan2").
#include <catch2/catch.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "sandref/core/trig.h"
#include "support/bits.h"
#include "support/simd.h"

using namespace sandref;
using sandref::test::sameBitsOrNaN;
using sandref::test::ulpDistance;

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// Every float of [0, pi] with a stride, both signs, plus the fold points.
std::vector<float> sinInputs(std::uint32_t stride) {
    std::vector<float> v;
    for (std::uint32_t u = 0; u <= std::bit_cast<std::uint32_t>(kPi); u += stride) {
        const float f = std::bit_cast<float>(u);
        v.push_back(f);
        v.push_back(-f);
    }
    for (const float f : {0.0f, -0.0f, kPi, -kPi, 1.57079625f, 1.57079637f, 1.5707965f,
                          std::numeric_limits<float>::denorm_min()}) {
        v.push_back(f);
    }
    return v;
}

} // namespace

TEST_CASE("sinFloat/atan2Float: every SIMD target returns the scalar function's bits", "[simd]") {
    const std::vector<float> s = sinInputs(997);
    std::vector<float> ys, xs;
    for (int i = -400; i <= 400; ++i) {
        for (int j = -400; j <= 400; j += 7) {
            ys.push_back(static_cast<float>(i) * 0.0137f);
            xs.push_back(static_cast<float>(j) * 0.0213f);
        }
    }
    ys.push_back(std::numeric_limits<float>::quiet_NaN());
    xs.push_back(1.0f);
    std::vector<float> sWant(s.size()), aWant(ys.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
        sWant[i] = sinFloat(s[i]);
    }
    for (std::size_t i = 0; i < ys.size(); ++i) {
        aWant[i] = atan2Float(ys[i], xs[i]);
    }
    test::forEachSimdTarget([&](const SimdTarget&) {
        std::vector<float> out(s.size());
        sinFloatBatch(s.data(), out.data(), s.size());
        std::size_t diff = 0;
        for (std::size_t i = 0; i < s.size(); ++i) {
            diff += sameBitsOrNaN(out[i], sWant[i]) ? 0 : 1;
        }
        out.resize(ys.size());
        atan2FloatBatch(ys.data(), xs.data(), out.data(), ys.size());
        for (std::size_t i = 0; i < ys.size(); ++i) {
            diff += sameBitsOrNaN(out[i], aWant[i]) ? 0 : 1;
        }
        CHECK(diff == 0);
    });
}

TEST_CASE("sinFloat/atan2Float: special values", "[simd]") {
    CHECK(std::bit_cast<std::uint32_t>(sinFloat(0.0f)) == 0u);
    CHECK(std::bit_cast<std::uint32_t>(sinFloat(-0.0f)) == 0x80000000u);
    CHECK(sinFloat(1.5707964f) == 1.0f);
    CHECK(std::isnan(sinFloat(std::numeric_limits<float>::quiet_NaN())));
    CHECK(atan2Float(0.0f, 1.0f) == 0.0f);
    CHECK(atan2Float(1.0f, 0.0f) == 1.57079637f);   // pi/2 rounded
    CHECK(atan2Float(1.0f, 1.0f) == 0.785398185f);  // pi/4 rounded
    CHECK(atan2Float(0.0f, -1.0f) == 3.14159274f);  // pi rounded
    CHECK(atan2Float(-1.0f, -1.0f) == -2.3561945f); // -3 pi/4 rounded
    CHECK(atan2Float(0.0f, 0.0f) == 0.0f);
    CHECK(std::isnan(atan2Float(std::numeric_limits<float>::quiet_NaN(), 1.0f)));
    CHECK(std::isnan(atan2Float(1.0f, std::numeric_limits<float>::quiet_NaN())));
}

TEST_CASE("sinFloat/atan2Float: error against the correctly rounded result", "[simd]") {
    // sin: every 7th float of [0, pi] (~154 M / 7 values, every exponent); the reference is the
    // C library's double result rounded once to float. Near pi the result is small and the
    // ulp measure strict, so the absolute error is bounded as well.
    double sinUlp = 0.0, sinAbs = 0.0;
    for (std::uint32_t u = 0; u <= std::bit_cast<std::uint32_t>(kPi); u += 7) {
        const float x = std::bit_cast<float>(u);
        const double exact = std::sin(static_cast<double>(x));
        const float got = sinFloat(x);
        sinUlp = std::max(sinUlp, ulpDistance(got, static_cast<float>(exact)));
        sinAbs = std::max(sinAbs, std::fabs(static_cast<double>(got) - exact));
    }
    // atan2 on a polar grid: 4 096 angles x radii 1e-3 .. 1e3, every quadrant.
    double atanUlp = 0.0;
    for (int k = 0; k < 4096; ++k) {
        const double a = -std::numbers::pi + (2.0 * std::numbers::pi) * (k + 0.5) / 4096.0;
        for (const double r : {1e-3, 0.37, 1.0, 2.9, 1e3}) {
            const float y = static_cast<float>(r * std::sin(a));
            const float x = static_cast<float>(r * std::cos(a));
            const double exact = std::atan2(static_cast<double>(y), static_cast<double>(x));
            atanUlp = std::max(atanUlp, ulpDistance(atan2Float(y, x), static_cast<float>(exact)));
        }
    }
    INFO("sin max " << sinUlp << " ulp, " << sinAbs << " absolute; atan2 max " << atanUlp
                    << " ulp");
    CHECK(sinUlp <= 1.0);
    CHECK(sinAbs <= 0x1p-23); // 1 ulp of a result in [0.5, 1), rounding included
    CHECK(atanUlp <= 2.0);
}
