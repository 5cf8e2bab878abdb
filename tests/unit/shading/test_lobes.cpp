// Layers 2-5 lobes: glint (spec §5), rim (spec §6), ocean (spec §7), sparkle (spec §10), with the
// L + V ~ 0, exponent and clamping rules of spec §3. Glint and ocean are blinnPhongLobe with their
// own exponents, the sparkle is specularLobe of V.R (shading/lobes.h).
#include "sandref/shading/lobes.h"
#include "sandref/shading/rim.h"
#include "support/shading.h"

using namespace sandref;
using namespace sandref::test;

namespace {

template <typename T>
T noh(const Vec3T<T>& N, const Vec3T<T>& L, const Vec3T<T>& V, bool* valid) {
    const HalfVector<T> h = halfVector(L, V);
    *valid = h.valid;
    return h.valid ? dot3(N, h.H) : T(0);
}

// Allowed spread around the spec's "3.0 degrees -> about 0.5" (the half-width is rounded).
constexpr double kHalfWidthSlack = 0.01;

} // namespace

TEMPLATE_TEST_CASE("blinnPhongLobe: glint, spec 5 table", "[lighting][glint][spec]", float,
                   double) {
    using T = TestType;
    bool valid = false;
    const T n1 = noh(up<T>(), up<T>(), up<T>(), &valid);
    CHECK(blinnPhongLobe(n1, valid, T(512)) == T(1)); // N = H
    // N 3.0 degrees from H: cos(3 deg)^512 = 0.4955..., the spec's "about 0.5".
    const Vec3T<T> N = dirElevAz<T>(87.0);
    const T n3 = noh(N, up<T>(), up<T>(), &valid);
    const T s = blinnPhongLobe(n3, valid, T(512));
    CHECK_THAT(double(s), lobeValue<T>(std::pow(std::cos(deg(3.0)), 512.0), 512.0, 15));
    CHECK_THAT(double(s), Catch::Matchers::WithinAbs(0.5, kHalfWidthSlack));
    CHECK(blinnPhongLobe(n3, valid, T(0)) == T(1)); // e = 0
}

TEMPLATE_TEST_CASE("blinnPhongLobe: zero when L + V ~ 0, for every exponent",
                   "[lighting][glint][ocean][edge]", float, double) {
    using T = TestType;
    bool valid = true;
    const T n = noh(up<T>(), up<T>(), -up<T>(), &valid);
    CHECK_FALSE(valid);
    for (T e : {T(0), T(1), T(32), T(512), T(16384)}) {
        CHECK(blinnPhongLobe(n, valid, e) == T(0));
        CHECK(blinnPhongLobe(lobeBase(n), valid, e) == T(0)); // the shared-base form
    }
}

TEMPLATE_TEST_CASE("blinnPhongLobe: exponent clamped to 16384", "[lighting][glint][ocean][edge]",
                   float, double) {
    using T = TestType;
    const T x = T(0.99999);
    CHECK(blinnPhongLobe(x, true, T(1e7)) == blinnPhongLobe(x, true, T(16384)));
    CHECK(blinnPhongLobe(lobeBase(x), true, T(1e7)) == blinnPhongLobe(x, true, T(16384)));
    CHECK(blinnPhongLobe(x, true, T(1e7)) > T(0));         // 0.99999^16384 ~ 0.85, not underflowed
    CHECK(blinnPhongLobe(T(0.5), true, T(-3)) == T(1));    // negative -> 0 -> constant 1
    CHECK(blinnPhongLobe(T(0.5), true, T(16384)) == T(0)); // huge e, x < 1: exactly 0
}

TEMPLATE_TEST_CASE("blinnPhongLobe: zero when H is invalid even for e = 0",
                   "[lighting][glint][ocean][edge]", float, double) {
    using T = TestType;
    CHECK(blinnPhongLobe(T(1), false, T(0)) == T(0));
    CHECK(blinnPhongLobe(T(1), true, T(0)) == T(1));
    CHECK(blinnPhongLobe(T(-0.5), true, T(0)) == T(1)); // e = 0: constant 1 (spec §3)
    CHECK(blinnPhongLobe(T(-0.5), true, T(8)) == T(0)); // clamped dot
}

TEMPLATE_TEST_CASE("specularLobe and blinnPhongLobe: one lobe, from a cosine or a shared base",
                   "[lighting][glint][ocean][sparkle]", float, double) {
    using T = TestType;
    RandomDirs<T> rd(29);
    for (int i = 0; i < 2000; ++i) {
        const T c = rd.uniform(-0.5, 1.0);
        const T e = rd.uniform(-1.0, 2048.0);
        const T s = specularLobe(c, e);
        CHECK(specularLobe(lobeBase(c), e) == s);
        CHECK(blinnPhongLobe(c, true, e) == s); // a valid H: the same lobe, bit for bit
        CHECK(blinnPhongLobe(lobeBase(c), true, e) == s);
        CHECK(blinnPhongLobe(lobeBase(c), false, e) == T(0));
        CHECK(s == powSafe(c > T(0) ? c : T(0), clampLobeExponent(e)));
    }
}

TEMPLATE_TEST_CASE("rimFresnel: spec 6 table", "[lighting][rim][spec]", float, double) {
    using T = TestType;
    CHECK(rimFresnel(T(1), T(5)) == T(0));
    CHECK(rimFresnel(T(0), T(5)) == T(1));
    CHECK(rimFresnel(T(-0.4), T(5)) == T(1)); // facing away: full rim (spec §3)
    CHECK(rimFresnel(T(0.5), T(1)) == T(0.5));
    CHECK(rimFresnel(T(0.5), T(2)) == T(0.25));
    CHECK(rimFresnel(T(0.5), T(5)) == T(0.03125));
    CHECK(rimFresnel(T(1), T(0)) == T(1)); // 0^0 = 1
}

TEMPLATE_TEST_CASE("rimFresnel: non-increasing in N.V, 1 at grazing", "[lighting][rim][property]",
                   float, double) {
    using T = TestType;
    for (T p : {T(0.5), T(1), T(5), T(25), T(64)}) {
        T prev = rimFresnel(T(-0.2), p);
        CHECK(prev == T(1));
        for (int i = -199; i <= 1000; ++i) {
            const T r = rimFresnel(T(i) / T(1000), p);
            REQUIRE(r <= prev);
            REQUIRE(r >= T(0));
            prev = r;
        }
        CHECK(prev == T(0)); // N.V = 1
    }
}

TEMPLATE_TEST_CASE("blinnPhongLobe: ocean, spec 7 table", "[lighting][ocean][spec]", float,
                   double) {
    using T = TestType;
    bool valid = false;
    const T n1 = noh(up<T>(), up<T>(), up<T>(), &valid);
    CHECK(blinnPhongLobe(n1, valid, T(32)) == T(1));
    // N = L = (0,1,0), V 60 degrees from N: N.H = cos 30.
    const T n30 = noh(up<T>(), up<T>(), dirElevAz<T>(30.0), &valid);
    CHECK_THAT(double(n30), specValue<T>(0.8660254));
    CHECK_THAT(double(blinnPhongLobe(n30, valid, T(16))), lobeValue<T>(0.1001129, 16));
    CHECK_THAT(double(blinnPhongLobe(n30, valid, T(28))), lobeValue<T>(0.0178179, 28, 6));
    CHECK_THAT(double(blinnPhongLobe(n30, valid, T(64))), lobeValue<T>(1.0045e-4, 64, 5));
    // Mirror geometry: L and V symmetric about N.
    const T nm = noh(up<T>(), dirElevAz<T>(30.0), dirElevAz<T>(30.0, 180.0), &valid);
    CHECK_THAT(double(blinnPhongLobe(nm, valid, T(32))), lobeValue<T>(1.0, 32));
}

TEMPLATE_TEST_CASE("reflectLight and specularLobe: sparkle, spec 10 table",
                   "[lighting][sparkle][spec]", float, double) {
    using T = TestType;
    const Vec3T<T> N = up<T>();
    const Vec3T<T> L = dirElevAz<T>(30.0);
    const Vec3T<T> R = reflectLight(L, N, dot3(N, L));
    CHECK_THAT(double(R.x), specValue<T>(-0.8660254));
    CHECK_THAT(double(R.y), specValue<T>(0.5));
    CHECK(R.z == T(0));
    CHECK_THAT(double(specularLobe(dot3(R, R), T(32))), lobeValue<T>(1.0, 32)); // V = R
    CHECK(specularLobe(T(-0.3), T(32)) == T(0));
    CHECK(specularLobe(T(-0.3), T(0)) == T(1));
    CHECK(specularLobe(T(0.9), T(1e9)) == specularLobe(T(0.9), T(16384)));
}

TEMPLATE_TEST_CASE("lobes: finite, non-negative and equal to a pow-based double evaluation",
                   "[lighting][glint][ocean][rim][sparkle][reference]", float, double) {
    using T = TestType;
    RandomDirs<T> rd(23);
    const double kTiny = 1e-30; // results this small are below every comparison (spec §3)
    for (int i = 0; i < 20000; ++i) {
        const Vec3T<T> N = rd.next(), L = rd.next(), V = rd.next();
        const double e = double(rd.uniform(0.0, 600.0));
        bool valid = false;
        const T nh = noh(N, L, V, &valid);
        const T gl = blinnPhongLobe(nh, valid, T(e));
        const T rim = rimFresnel(dot3(N, V), T(e / 10.0));
        const T NoL = dot3(N, L);
        const T sp = specularLobe(dot3(V, reflectLight(L, N, NoL)), T(e));
        REQUIRE(std::isfinite(gl));
        REQUIRE(std::isfinite(rim));
        REQUIRE(std::isfinite(sp));
        REQUIRE(gl >= T(0));
        REQUIRE(rim >= T(0));
        REQUIRE(sp >= T(0));
        // The same quantities from the equations, in double, with std::pow.
        const DVec3 n(N), l(L), v(V);
        const DVec3 s = l + v;
        const double sl = std::sqrt(s.x * s.x + s.y * s.y + s.z * s.z);
        const double nhD = (n.x * s.x + n.y * s.y + n.z * s.z) / sl;
        const double glRef = std::pow(std::max(nhD, 0.0), double(T(e)));
        const double nvD = n.x * v.x + n.y * v.y + n.z * v.z;
        const double rimRef = std::pow(1.0 - std::clamp(nvD, 0.0, 1.0), double(T(e / 10.0)));
        const double nlD = n.x * l.x + n.y * l.y + n.z * l.z;
        const DVec3 r = -l + 2.0 * nlD * n;
        const double spRef =
            std::pow(std::max(v.x * r.x + v.y * r.y + v.z * r.z, 0.0), double(T(e)));
        // The bases carry absolute rounding errors of a few ULPs of 1, so the relative error of
        // x^e is e * that / x (spec §12.3): the tolerance divides by the base.
        const double vrD = v.x * r.x + v.y * r.y + v.z * r.z;
        const double glTol = lobeRelTol<T>(e / std::max(nhD, 1e-3));
        const double spTol = lobeRelTol<T>(e / std::max(vrD, 1e-3));
        CHECK_THAT(double(gl), Catch::Matchers::WithinRel(glRef, glTol) ||
                                   Catch::Matchers::WithinAbs(glRef, kTiny));
        CHECK_THAT(double(sp), Catch::Matchers::WithinRel(spRef, spTol) ||
                                   Catch::Matchers::WithinAbs(spRef, kTiny));
        // The rim base 1 - N.V loses absolute, not relative, precision near N.V = 1.
        CHECK_THAT(double(rim), Catch::Matchers::WithinRel(rimRef, lobeRelTol<T>(e / 10.0)) ||
                                    Catch::Matchers::WithinAbs(rimRef, lobeRelTol<T>(e)));
    }
}
