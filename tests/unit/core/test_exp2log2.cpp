// sandref's exp2/log2 (core/exp2log2.h): every SIMD target returns the scalar function's bits,
// special values are IEEE's, and the error against the correctly rounded result stays within
// the bounds docs/performance.md states ("exp2 and log2").
#include <catch2/catch.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "sandref/core/exp2log2.h"
#include "sandref/core/simd.h"
#include "support/bits.h"
#include "support/simd.h"

using namespace sandref;
using sandref::test::sameBitsOrNaN;
using sandref::test::ulpDistance;

namespace {

// Every 4099th bit pattern: ~1 M floats of every exponent, sign, denormals, infinities, NaNs.
std::vector<float> bitSweep() {
    std::vector<float> v;
    for (std::uint64_t u = 0; u <= 0xffffffffULL; u += 4099) {
        v.push_back(std::bit_cast<float>(static_cast<std::uint32_t>(u)));
    }
    for (const float f : {0.0f,
                          -0.0f,
                          1.0f,
                          2.0f,
                          0.5f,
                          -150.0f,
                          -149.0f,
                          -149.5f,
                          -126.0f,
                          127.0f,
                          127.99999f,
                          128.0f,
                          129.0f,
                          -151.0f,
                          1.41421356f,
                          0.70710677f,
                          std::numeric_limits<float>::denorm_min(),
                          std::numeric_limits<float>::min(),
                          std::numeric_limits<float>::max(),
                          std::numeric_limits<float>::infinity(),
                          -std::numeric_limits<float>::infinity(),
                          std::numeric_limits<float>::quiet_NaN()}) {
        v.push_back(f);
    }
    return v;
}

} // namespace

TEST_CASE("exp2Float/log2Float: every SIMD target returns the scalar function's bits", "[simd]") {
    const std::vector<float> in = bitSweep();
    std::vector<float> e2(in.size()), l2(in.size()), out(in.size());
    for (std::size_t i = 0; i < in.size(); ++i) {
        e2[i] = exp2Float(in[i]);
        l2[i] = log2Float(in[i]);
    }
    test::forEachSimdTarget([&](const SimdTarget&) {
        std::size_t diff = 0;
        exp2FloatBatch(in.data(), out.data(), in.size());
        for (std::size_t i = 0; i < in.size(); ++i) {
            diff += sameBitsOrNaN(out[i], e2[i]) ? 0 : 1;
        }
        log2FloatBatch(in.data(), out.data(), in.size());
        for (std::size_t i = 0; i < in.size(); ++i) {
            diff += sameBitsOrNaN(out[i], l2[i]) ? 0 : 1;
        }
        CHECK(diff == 0);
    });
}

TEST_CASE("exp2Float: special values and exact powers of two", "[simd]") {
    CHECK(exp2Float(0.0f) == 1.0f);
    CHECK(exp2Float(-0.0f) == 1.0f);
    for (int n = -149; n <= 127; ++n) {
        INFO("n = " << n);
        CHECK(exp2Float(static_cast<float>(n)) == std::ldexp(1.0f, n));
    }
    CHECK(exp2Float(128.0f) == std::numeric_limits<float>::infinity());
    CHECK(exp2Float(1e30f) == std::numeric_limits<float>::infinity());
    CHECK(exp2Float(std::numeric_limits<float>::infinity()) ==
          std::numeric_limits<float>::infinity());
    CHECK(exp2Float(-150.0f) == 0.0f); // 2^-150 is half the smallest denormal: rounds to even, 0
    CHECK(exp2Float(-1e30f) == 0.0f);
    CHECK(exp2Float(-std::numeric_limits<float>::infinity()) == 0.0f);
    CHECK(std::isnan(exp2Float(std::numeric_limits<float>::quiet_NaN())));
}

TEST_CASE("log2Float: special values and exact powers of two", "[simd]") {
    for (int n = -149; n <= 127; ++n) {
        INFO("n = " << n);
        CHECK(log2Float(std::ldexp(1.0f, n)) == static_cast<float>(n));
    }
    CHECK(log2Float(0.0f) == -std::numeric_limits<float>::infinity());
    CHECK(log2Float(-0.0f) == -std::numeric_limits<float>::infinity());
    CHECK(log2Float(std::numeric_limits<float>::infinity()) ==
          std::numeric_limits<float>::infinity());
    CHECK(std::isnan(log2Float(-1.0f)));
    CHECK(std::isnan(log2Float(-std::numeric_limits<float>::denorm_min())));
    CHECK(std::isnan(log2Float(-std::numeric_limits<float>::infinity())));
    CHECK(std::isnan(log2Float(std::numeric_limits<float>::quiet_NaN())));
}

TEST_CASE("exp2Float/log2Float: error against the correctly rounded result", "[simd]") {
    // Every 61st float in the ranges below (about 18 M values in all, every exponent); the
    // reference is the double result of the C library rounded once to float.
    double exp2Max = 0.0, log2MaxOut = 0.0, log2AbsIn = 0.0;
    const auto sweep = [](float lo, float hi, auto&& f) {
        for (std::uint32_t u = std::bit_cast<std::uint32_t>(lo);
             u <= std::bit_cast<std::uint32_t>(hi); u += 61) {
            f(std::bit_cast<float>(u));
        }
    };
    const auto exp2Err = [&](float x) {
        const float want = static_cast<float>(std::exp2(static_cast<double>(x)));
        exp2Max = std::max(exp2Max, ulpDistance(exp2Float(x), want));
    };
    // Results in the normal range: x in [-126, 128), both signs of x.
    sweep(0.0f, 127.99999f, exp2Err);
    sweep(0.0f, 126.0f, [&](float x) { exp2Err(-x); });
    const auto log2Err = [&](float x) {
        const double exact = std::log2(static_cast<double>(x));
        const float got = log2Float(x);
        if (x >= 0.5f && x <= 2.0f) {
            log2AbsIn = std::max(log2AbsIn, std::fabs(static_cast<double>(got) - exact));
        } else {
            log2MaxOut = std::max(log2MaxOut, ulpDistance(got, static_cast<float>(exact)));
        }
    };
    sweep(std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::max(), log2Err);
    INFO("exp2 max " << exp2Max << " ulp; log2 max " << log2MaxOut << " ulp outside [0.5, 2], "
                     << log2AbsIn << " absolute inside");
    // The bounds docs/performance.md states; GLSL allows 3 + 2|x| ulp for exp2 and 3 ulp (or
    // 2^-21 absolute inside [0.5, 2]) for log2.
    CHECK(exp2Max <= 1.0);
    CHECK(log2MaxOut <= 1.0);
    CHECK(log2AbsIn <= 0x1p-23);
}
