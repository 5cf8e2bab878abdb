// Layer 1, diffuse (spec §4): the contrast model, Lambert, the division-free qualitative
// Oren-Nayar, its contrast variant and the full model.
#include "sandref/shading/diffuse.h"

#include <type_traits>

#include "support/shading.h"

using namespace sandref;
using namespace sandref::test;

namespace {

// Oren-Nayar bound: f <= 1 for sigma in [0, pi/2] (A cos + B sin^2 <= 1), plus rounding.
constexpr double kBoundSlack = 1e-6;

// Float-vs-double grid: input directions rounded to float move the angles by ~1e-7 rad; with
// theta <= 85 deg, d(tan beta) = sec^2(beta) * 1e-7 <= 1.4e-5, scaled by ci * B * sin(alpha) < 0.1.
template <typename T>
inline constexpr double kGridAbs = 2e-6;
template <>
inline constexpr double kGridAbs<double> = 1e-12;

} // namespace

TEMPLATE_TEST_CASE("diffuseContrast: spec 4.1 table", "[lighting][diffuse][spec]", float, double) {
    using T = TestType;
    const T ys = T(0.3), g = T(4);
    CHECK_THAT(double(diffuseContrast(up<T>(), up<T>(), ys, g)), nearlyExact<T>(1.0)); // raw 1.2
    CHECK_THAT(double(diffuseContrast(up<T>(), dirElevAz<T>(30), ys, g)), specValue<T>(0.6));
    CHECK_THAT(double(diffuseContrast(up<T>(), dirElevAz<T>(10), ys, g)), specValue<T>(0.2083778));
    CHECK_THAT(double(diffuseContrast(dirElevAz<T>(45), up<T>(), ys, g)), specValue<T>(0.8485281));
    CHECK(diffuseContrast(Vec3T<T>(T(1), T(0), T(0)), dirElevAz<T>(30), ys, g) == T(1));
    // Raw value -2.0252 saturates to exactly 0.
    CHECK(diffuseContrast(dirElevAz<T>(45, 180), dirElevAz<T>(30), ys, g) == T(0));
}

// The contrast dot is summed in the written order (N.x L.x + (ys N.y) L.y) + N.z L.z, with no
// re-normalisation of the scaled normal; small integers make every product and sum exact, and
// beyond 2^24 the order shows in float: (2^24 + 1) + (-2^24) is 0 there, not 1.
TEMPLATE_TEST_CASE("contrastDot: the scaled normal dotted with L, in the written order",
                   "[lighting][diffuse]", float, double) {
    using T = TestType;
    CHECK(contrastDot(Vec3T<T>(T(1), T(2), T(3)), Vec3T<T>(T(4), T(5), T(6)), T(0.5)) == T(27));
    CHECK(contrastDot(Vec3T<T>(T(0), T(1), T(0)), Vec3T<T>(T(0), T(1), T(0)), T(0.3)) == T(0.3));
    const T big = T(16777216); // 2^24
    const T r = contrastDot(Vec3T<T>(big, T(1), T(-1)), Vec3T<T>(T(1), T(1), big), T(1));
    CHECK(r == (std::is_same_v<T, float> ? T(0) : T(1)));
    // diffuseContrast is sat(g * contrastDot) bit for bit.
    RandomDirs<T> rd(43);
    for (int i = 0; i < 1000; ++i) {
        const Vec3T<T> N = rd.next(), L = rd.next();
        CHECK(diffuseContrast(N, L, T(0.3), T(4)) == sat(T(4) * contrastDot(N, L, T(0.3))));
    }
}

TEMPLATE_TEST_CASE("diffuseContrast: equals Lambert at ys = 1, g = 1", "[lighting][diffuse]", float,
                   double) {
    using T = TestType;
    RandomDirs<T> rd(41);
    for (int i = 0; i < 2000; ++i) {
        const Vec3T<T> N = rd.next(), L = rd.next();
        CHECK(diffuseContrast(N, L, T(1), T(1)) == lambert(dot3(N, L)));
    }
}

TEMPLATE_TEST_CASE("diffuseContrast: scaled normal is not renormalised", "[lighting][diffuse]",
                   float, double) {
    using T = TestType;
    // N = (0,1,0), L = (0,1,0), ys = 0.3, g = 1: 0.3 (a renormalised normal would give 1).
    CHECK_THAT(double(diffuseContrast(up<T>(), up<T>(), T(0.3), T(1))), nearlyExact<T>(0.3));
}

TEMPLATE_TEST_CASE("orenNayarCoeffs: A and B of spec 4.2", "[lighting][diffuse][spec]", float,
                   double) {
    using T = TestType;
    const OrenNayarCoeffs<T> c1 = orenNayarCoeffs(T(1));
    CHECK_THAT(double(c1.A), specValue<T>(0.6240602));
    CHECK_THAT(double(c1.B), specValue<T>(0.4128440));
    const OrenNayarCoeffs<T> c5 = orenNayarCoeffs(T(0.5));
    CHECK_THAT(double(c5.A), specValue<T>(0.7844828));
    CHECK_THAT(double(c5.B), specValue<T>(0.3308824));
    const OrenNayarCoeffs<T> c0 = orenNayarCoeffs(T(0));
    CHECK(c0.A == T(1));
    CHECK(c0.B == T(0));
}

TEMPLATE_TEST_CASE("orenNayar: spec 4.2 table", "[lighting][diffuse][spec]", float, double) {
    using T = TestType;
    const Vec3T<T> N = up<T>();
    CHECK_THAT(double(orenNayar(N, N, N, T(1))), specValue<T>(0.6240602));
    const Vec3T<T> l60 = dirElevAz<T>(30, 0);
    CHECK_THAT(double(orenNayar(N, l60, l60, T(1))), specValue<T>(0.6216631));
    CHECK_THAT(double(orenNayar(N, l60, dirElevAz<T>(30, 180), T(1))), specValue<T>(0.3120301));
    CHECK_THAT(double(orenNayar(N, l60, N, T(1))), specValue<T>(0.3120301));
    CHECK_THAT(double(orenNayar(N, l60, dirElevAz<T>(60, 0), T(0.5))), specValue<T>(0.4749620));
}

TEMPLATE_TEST_CASE("orenNayar: equals Lambert exactly at sigma = 0", "[lighting][diffuse]", float,
                   double) {
    using T = TestType;
    RandomDirs<T> rd(5);
    for (int i = 0; i < 2000; ++i) {
        const Vec3T<T> N = rd.next(), L = rd.next(), V = rd.next();
        CHECK(orenNayar(N, L, V, T(0)) == lambert(dot3(N, L)));
    }
}

TEMPLATE_TEST_CASE("orenNayar: finite, non-negative and <= 1 for sigma in [0, pi/2]",
                   "[lighting][diffuse][property]", float, double) {
    using T = TestType;
    RandomDirs<T> rd(7);
    double maxF = 0.0;
    for (int i = 0; i < 20000; ++i) {
        const Vec3T<T> N = rd.next(), L = rd.next(), V = rd.next();
        const T sigma = rd.uniform(0.0, std::numbers::pi / 2.0);
        const double f = double(orenNayar(N, L, V, sigma));
        REQUIRE(std::isfinite(f));
        REQUIRE(f >= 0.0);
        maxF = std::max(maxF, f);
    }
    CHECK(maxF <= 1.0 + kBoundSlack);
    CHECK(maxF > 0.5); // the sampling did reach bright configurations
}

TEMPLATE_TEST_CASE("orenNayar: light below the horizon gives 0, grazing V stays finite",
                   "[lighting][diffuse][edge]", float, double) {
    using T = TestType;
    const Vec3T<T> N = up<T>();
    CHECK(orenNayar(N, dirElevAz<T>(-10), N, T(1)) == T(0));
    // V exactly in the tangent plane: cos(theta_r) = 0, the 1e-4 guard keeps tan finite.
    const T f = orenNayar(N, dirElevAz<T>(30), Vec3T<T>(T(1), T(0), T(0)), T(1));
    CHECK(std::isfinite(f));
    CHECK(f >= T(0));
    // V facing away (N.V < 0): clamped like grazing, no NaN.
    CHECK(std::isfinite(orenNayar(N, dirElevAz<T>(30), dirElevAz<T>(-20), T(1))));
}

TEMPLATE_TEST_CASE("orenNayar: agrees with an angle-based double evaluation over a grid",
                   "[lighting][diffuse][reference]", float, double) {
    using T = TestType;
    const Vec3T<T> N = up<T>();
    int n = 0;
    for (double sigma : {0.25, 0.5, 1.0, 1.5}) {
        const double s2 = sigma * sigma;
        const double A = 1.0 - 0.5 * s2 / (s2 + 0.33);
        const double B = 0.45 * s2 / (s2 + 0.09);
        for (int ti = 0; ti <= 85; ti += 5) {
            for (int tr = 0; tr <= 85; tr += 5) {
                for (int dphi = 0; dphi <= 180; dphi += 30) {
                    // The qualitative model written from its angles (Oren & Nayar 1994).
                    const double thI = deg(ti), thR = deg(tr);
                    const double alpha = std::max(thI, thR), beta = std::min(thI, thR);
                    const double ref = std::cos(thI) * (A + B * std::max(0.0, std::cos(deg(dphi))) *
                                                                std::sin(alpha) * std::tan(beta));
                    const Vec3T<T> L = dirElevAz<T>(90.0 - ti, 0.0);
                    const Vec3T<T> V = dirElevAz<T>(90.0 - tr, double(dphi));
                    CHECK_THAT(double(orenNayar(N, L, V, T(sigma))),
                               Catch::Matchers::WithinAbs(ref, kGridAbs<T>));
                    ++n;
                }
            }
        }
    }
    CHECK(n == 4 * 18 * 18 * 7);
}

TEMPLATE_TEST_CASE("orenNayarFull: spec 4.2 reference value and its two terms",
                   "[lighting][diffuse][spec]", float, double) {
    using T = TestType;
    const Vec3T<T> N = up<T>();
    CHECK_THAT(double(orenNayarFull(N, N, N, T(1), T(1))), specValue<T>(0.7745026));
    const T l1 = orenNayarFull(N, N, N, T(1), T(0)); // rho = 0 removes the interreflection
    CHECK_THAT(double(l1), specValue<T>(0.6240602));
    CHECK_THAT(double(orenNayarFull(N, N, N, T(1), T(1)) - l1), specValue<T>(0.1504425));
    CHECK(orenNayarFull(N, dirElevAz<T>(-5), N, T(1), T(1)) == T(0));
}

TEMPLATE_TEST_CASE("orenNayarFull: finite everywhere, non-negative away from grazing",
                   "[lighting][diffuse][property]", float, double) {
    using T = TestType;
    // The full model is implemented literally: with cos(phi) < 0 its C2 tan(beta) term grows
    // without bound as beta -> 90 deg and the sum can turn negative at grazing angles, so
    // non-negativity is asserted only for theta_i, theta_r <= 60 deg.
    RandomDirs<T> rd(9);
    int checkedSign = 0;
    for (int i = 0; i < 5000; ++i) {
        const Vec3T<T> N = rd.next(), L = rd.next(), V = rd.next();
        const double f = double(orenNayarFull(N, L, V, rd.uniform(0.0, 1.5), rd.uniform(0, 1)));
        REQUIRE(std::isfinite(f));
        if (dot3(N, L) >= T(0.5) && dot3(N, V) >= T(0.5)) {
            REQUIRE(f >= 0.0);
            ++checkedSign;
        }
    }
    CHECK(checkedSign > 100);
}

TEMPLATE_TEST_CASE("orenNayarContrast: cos(theta_i) replaced by the contrast value",
                   "[lighting][diffuse]", float, double) {
    using T = TestType;
    const Vec3T<T> N = up<T>();
    const Vec3T<T> l = dirElevAz<T>(30, 0);
    const OrenNayarCoeffs<T> c = orenNayarCoeffs(T(1));
    // By hand: ci = D = 0.6 > cr = 0.5, so sin(alpha) = sin(theta_r) = sqrt(0.75),
    // tan(beta) = sqrt(1 - 0.36)/0.6 = 4/3, cos(phi) = 1.
    const double A = 1.0 - 0.5 / 1.33, B = 0.45 / 1.09;
    const double expected = 0.6 * (A + B * std::sqrt(0.75) * (4.0 / 3.0));
    CHECK_THAT(double(orenNayarContrast(N, l, l, T(0.3), T(4), c)),
               Catch::Matchers::WithinAbs(expected, kGridAbs<T>));
    // ys = 1, g = 1 makes D = N.L, so the variant equals the plain model bit for bit.
    RandomDirs<T> rd(13);
    for (int i = 0; i < 2000; ++i) {
        const Vec3T<T> n = rd.next(), L = rd.next(), V = rd.next();
        CHECK(orenNayarContrast(n, L, V, T(1), T(1), c) == orenNayar(n, L, V, c));
    }
    CHECK(orenNayarContrast(N, dirElevAz<T>(-30), l, T(0.3), T(4), c) == T(0));
}

TEMPLATE_TEST_CASE("evalDiffuse: dispatches to each model", "[lighting][diffuse]", float, double) {
    using T = TestType;
    RandomDirs<T> rd(17);
    const OrenNayarCoeffs<T> c = orenNayarCoeffs(T(0.7));
    for (int i = 0; i < 200; ++i) {
        const Vec3T<T> N = rd.next(), L = rd.next(), V = rd.next();
        const T NoL = dot3(N, L);
        const T ys = T(0.3), g = T(4);
        CHECK(evalDiffuse(DiffuseModel::Contrast, N, L, V, NoL, ys, g, c) ==
              diffuseContrast(N, L, ys, g));
        CHECK(evalDiffuse(DiffuseModel::Lambert, N, L, V, NoL, ys, g, c) == lambert(NoL));
        CHECK(evalDiffuse(DiffuseModel::OrenNayar, N, L, V, NoL, ys, g, c) ==
              orenNayar(N, L, V, c));
        CHECK(evalDiffuse(DiffuseModel::OrenNayarContrast, N, L, V, NoL, ys, g, c) ==
              orenNayarContrast(N, L, V, ys, g, c));
    }
}
