// Spec §1 helpers and the edge-case rules of section 3 that live in them.
#include <limits>

#include "sandref/shading/common.h"
#include "support/shading.h"

using namespace sandref;
using namespace sandref::test;

TEMPLATE_TEST_CASE("sat: clamps to [0, 1] and maps NaN to 0", "[lighting][common]", float, double) {
    using T = TestType;
    CHECK(sat(T(-2)) == T(0));
    CHECK(sat(T(0)) == T(0));
    CHECK(sat(T(0.25)) == T(0.25));
    CHECK(sat(T(1)) == T(1));
    CHECK(sat(T(7)) == T(1));
    CHECK(sat(std::numeric_limits<T>::quiet_NaN()) == T(0));
    CHECK(sat(std::numeric_limits<T>::infinity()) == T(1));
    CHECK(sat(-std::numeric_limits<T>::infinity()) == T(0));
    // Per channel, the same values.
    const Vec3T<T> v = sat(Vec3T<T>(T(-2), T(0.25), std::numeric_limits<T>::quiet_NaN()));
    CHECK(v == Vec3T<T>(T(0), T(0.25), T(0)));
}

TEMPLATE_TEST_CASE("safeNormalize: zero, tiny and NaN vectors give the fallback",
                   "[lighting][common][edge]", float, double) {
    using T = TestType;
    const Vec3T<T> fb(T(0), T(1), T(0));
    const T nan = std::numeric_limits<T>::quiet_NaN();
    CHECK(safeNormalize(Vec3T<T>(T(0)), fb) == fb);
    CHECK(safeNormalize(Vec3T<T>(nan, T(0), T(0)), fb) == fb);
    CHECK(safeNormalize(Vec3T<T>(T(1), nan, T(1)), fb) == fb);
    // |v|^2 = 1e-12 exactly at the threshold in double: not > 1e-12, so the fallback.
    CHECK(safeNormalize(Vec3T<T>(T(1e-7), T(0), T(0)), fb) == fb);
    // Just above the threshold the vector is normalised, not replaced.
    const Vec3T<T> n = safeNormalize(Vec3T<T>(T(2e-6), T(0), T(0)), fb);
    CHECK_THAT(double(n.x), nearlyExact<T>(1.0));
    CHECK(n.y == T(0));
}

TEMPLATE_TEST_CASE("safeNormalize: result is v * (1/sqrt(dot)) and has unit length",
                   "[lighting][common]", float, double) {
    using T = TestType;
    const Vec3T<T> v(T(3), T(4), T(12)); // length 13
    const Vec3T<T> n = safeNormalize(v, Vec3T<T>(T(0), T(1), T(0)));
    const T inv = T(1) / std::sqrt(T(169));
    CHECK(n.x == T(3) * inv); // the literal formula of spec §1, bit for bit
    CHECK(n.y == T(4) * inv);
    CHECK(n.z == T(12) * inv);
    RandomDirs<T> rd(11);
    for (int i = 0; i < 1000; ++i) {
        const Vec3T<T> d = rd.next() * rd.uniform(1e-3, 1e3);
        CHECK_THAT(len(safeNormalize(d, Vec3T<T>(T(0), T(1), T(0)))),
                   Catch::Matchers::WithinAbs(1.0, kUnitTol<T>));
    }
}

TEMPLATE_TEST_CASE("powSafe: 0^0 = 1, 0^e = 0, negative bases and e = 0",
                   "[lighting][common][edge]", float, double) {
    using T = TestType;
    CHECK(powSafe(T(0), T(0)) == T(1));
    CHECK(powSafe(T(0), T(5)) == T(0));
    CHECK(powSafe(T(-0.5), T(3)) == T(0));  // x <= 0 -> 0 for e != 0
    CHECK(powSafe(T(-0.5), T(0)) == T(1));  // and 1 for e == 0
    CHECK(powSafe(T(0.3), T(0)) == T(1));   // exp2(0) = 1 for every positive x
    CHECK(powSafe(T(1), T(16384)) == T(1)); // log2(1) = 0 exactly
    CHECK(powSafe(std::numeric_limits<T>::quiet_NaN(), T(2)) == T(0));
}

TEMPLATE_TEST_CASE("powSafe: equals exp2(e*log2(x)) and matches pow", "[lighting][common]", float,
                   double) {
    using T = TestType;
    CHECK(powSafe(T(0.5), T(5)) == T(0.03125)); // exp2(-5) is exact
    CHECK(powSafe(T(0.75), T(2)) == std::exp2(T(2) * std::log2(T(0.75))));
    // Against std::pow in double: the exp2/log2 form loses about e*|log2 x| ULPs of x^e.
    // Results below the smallest normal number are denormal or 0 and only absolutely close
    // (spec §3: differences below 1e-37 are below every tolerance).
    const double kPowRel = std::is_same_v<T, float> ? 2e-5 : 1e-13;
    const double kDenormAbs = double(std::numeric_limits<T>::min());
    for (double x = 0.05; x < 1.0; x += 0.05) {
        for (double e : {0.5, 2.0, 5.0, 32.0, 100.0}) {
            const double ref = std::pow(double(T(x)), e);
            CHECK_THAT(double(powSafe(T(x), T(e))),
                       Catch::Matchers::WithinRel(ref, kPowRel) ||
                           Catch::Matchers::WithinAbs(ref, kDenormAbs));
        }
    }
}

TEMPLATE_TEST_CASE("powSafe: a huge exponent underflows to exactly 0 below 1, never NaN",
                   "[lighting][common][edge]", float, double) {
    using T = TestType;
    const T e = kMaxLobeExponent<T>;
    CHECK(powSafe(T(0.5), e) == T(0));
    CHECK(powSafe(T(0.9), e * T(1000)) == T(0));
    CHECK(powSafe(T(1), e) == T(1));
    const T r = powSafe(T(0.9999), e); // 0.9999^16384 ~ 0.194
    CHECK(std::isfinite(r));
    CHECK_THAT(double(r), Catch::Matchers::WithinRel(std::pow(double(T(0.9999)), 16384.0),
                                                     std::is_same_v<T, float> ? 2e-3 : 1e-10));
}

TEMPLATE_TEST_CASE("powSafe: the pre-logged base gives bit-identical results", "[lighting][common]",
                   float, double) {
    using T = TestType;
    RandomDirs<T> rd(3);
    for (int i = 0; i < 500; ++i) {
        const T x = rd.uniform(-0.2, 1.0);
        const T e = rd.uniform(0.0, 2048.0);
        const PowBase<T> b = makePowBase(x);
        CHECK(powSafe(b, e) == powSafe(x, e));
    }
    CHECK(powSafe(makePowBase(T(0)), T(0)) == T(1));
}

TEMPLATE_TEST_CASE("clampLobeExponent: limits e to [0, 16384]", "[lighting][common][edge]", float,
                   double) {
    using T = TestType;
    CHECK(clampLobeExponent(T(-3)) == T(0));
    CHECK(clampLobeExponent(T(512)) == T(512));
    CHECK(clampLobeExponent(T(1e9)) == T(16384));
    CHECK(clampLobeExponent(std::numeric_limits<T>::quiet_NaN()) == T(0));
}

TEMPLATE_TEST_CASE("acosSafe: clamps rounding overshoot", "[lighting][common]", float, double) {
    using T = TestType;
    CHECK(acosSafe(T(1.0000001)) == T(0));
    CHECK_THAT(double(acosSafe(T(-1.5))), nearlyExact<T>(std::numbers::pi));
    CHECK_THAT(double(acosSafe(T(0.5))), nearlyExact<T>(std::numbers::pi / 3.0));
}

TEMPLATE_TEST_CASE("halfVector: valid unit H, invalid when L + V ~ 0", "[lighting][common][edge]",
                   float, double) {
    using T = TestType;
    const Vec3T<T> L(T(0), T(1), T(0));
    const HalfVector<T> h = halfVector(L, dirElevAz<T>(30.0, 180.0));
    CHECK(h.valid);
    CHECK_THAT(len(h.H), Catch::Matchers::WithinAbs(1.0, kUnitTol<T>));
    CHECK_THAT(double(h.H.y), specValue<T>(std::cos(deg(30.0)))); // H bisects: 30 deg from y
    const HalfVector<T> opp = halfVector(L, -L);
    CHECK_FALSE(opp.valid);
    CHECK(opp.H == Vec3T<T>(T(0)));
    // |L+V|^2 = 1e-14 < 1e-12: still treated as opposite.
    const HalfVector<T> near = halfVector(L, Vec3T<T>(T(1e-7), T(-1), T(0)));
    CHECK_FALSE(near.valid);
}

TEMPLATE_TEST_CASE("dot3 and cross3: fixed order, right-handed", "[lighting][common]", float,
                   double) {
    using T = TestType;
    const Vec3T<T> x(T(1), T(0), T(0)), y(T(0), T(1), T(0)), z(T(0), T(0), T(1));
    CHECK(cross3(x, y) == z);
    CHECK(cross3(y, z) == x);
    CHECK(dot3(Vec3T<T>(T(1), T(2), T(3)), Vec3T<T>(T(4), T(5), T(6))) == T(32));
    CHECK(mix3(x, y, T(0.25)) == Vec3T<T>(T(0.75), T(0.25), T(0)));
}

TEMPLATE_TEST_CASE("powSafe: the underflow shortcut is bit-identical to exp2 and keeps denormals",
                   "[lighting][common][edge]", float, double) {
    using T = TestType;
    const T bound = kExp2ZeroBelow<T>;
    CHECK(std::exp2(bound) == T(0)); // the shortcut only covers results that are exactly 0
    CHECK(std::exp2(bound + T(1)) > T(0));
    // Sweep e * log2(x) across the bound and the denormal range, x = 0.5 so log2 x = -1.
    for (int i = 0; i <= 400; ++i) {
        const T e = -bound - T(40) + T(i) * T(0.25);
        CHECK(powSafe(T(0.5), e) == std::exp2(e * std::log2(T(0.5))));
    }
    const T denorm = powSafe(T(0.5), -bound - T(5)); // 2^(bound + 5): a denormal, not flushed
    CHECK(denorm > T(0));
    CHECK(denorm < std::numeric_limits<T>::min());
}
