// Normal operations of spec §8: tangent frame (8.1), slerp (8.2), RNM and the detail
// composition (8.3), texel decode (9.1), and whole-pipeline case 4 of spec §12.1.
#include "sandref/surface/normals.h"
#include "support/shading.h"

using namespace sandref;
using namespace sandref::test;

namespace {

template <typename T>
void checkVec(const Vec3T<T>& v, double x, double y, double z) {
    CHECK_THAT(double(v.x), specValue<T>(x));
    CHECK_THAT(double(v.y), specValue<T>(y));
    CHECK_THAT(double(v.z), specValue<T>(z));
}

template <typename T>
double angleBetween(const Vec3T<T>& a, const Vec3T<T>& b) {
    const DVec3 da(a), db(b);
    return std::atan2(glm::length(glm::cross(da, db)), glm::dot(da, db));
}

// Slerp written from Shoemake's definition with acos, in double.
DVec3 slerpRef(const DVec3& a, const DVec3& b, double t) {
    const double om = std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0));
    return (std::sin((1.0 - t) * om) * a + std::sin(t * om) * b) / std::sin(om);
}

// Float slerp vs the double definition: a few ULPs of sin/atan2 and of the unit inputs.
template <typename T>
inline constexpr double kSlerpAbs = 1e-6;
template <>
inline constexpr double kSlerpAbs<double> = 1e-12;

// Spec §8.2: at the nlerp threshold nlerp and slerp differ by < 6e-7 rad.
constexpr double kNlerpMaxAngle = 6e-7;

} // namespace

TEMPLATE_TEST_CASE("tangentFrameFromSlopes: flat ground gives T = x, B = z, N = y",
                   "[lighting][normals][spec]", float, double) {
    using T = TestType;
    const TangentFrame<T> f = tangentFrameFromSlopes(T(0), T(0));
    CHECK(f.tangent == Vec3T<T>(T(1), T(0), T(0)));
    CHECK(f.bitangent == Vec3T<T>(T(0), T(0), T(1)));
    CHECK(f.normal == Vec3T<T>(T(0), T(1), T(0)));
}

TEMPLATE_TEST_CASE("applyTangentFrame: spec 8.1 table on flat ground", "[lighting][normals][spec]",
                   float, double) {
    using T = TestType;
    const TangentFrame<T> f = tangentFrameFromSlopes(T(0), T(0));
    checkVec(applyTangentFrame(Vec3T<T>(T(0), T(0), T(1)), f), 0, 1, 0);
    checkVec(applyTangentFrame(Vec3T<T>(T(0.6), T(0), T(0.8)), f), 0.6, 0.8, 0);
    checkVec(applyTangentFrame(Vec3T<T>(T(0), T(0.6), T(0.8)), f), 0, 0.8, 0.6);
}

TEMPLATE_TEST_CASE("tangentFrameFromSlopes: 45 degree slope along x", "[lighting][normals]", float,
                   double) {
    using T = TestType;
    const TangentFrame<T> f = tangentFrameFromSlopes(T(1), T(0));
    const double r = std::sqrt(0.5);
    checkVec(f.normal, -r, r, 0);
    checkVec(f.tangent, r, r, 0);
    checkVec(f.bitangent, 0, 0, 1); // cross(N, T) = -z, flipped to follow +v
}

TEMPLATE_TEST_CASE("tangentFrameFromSlopes: orthonormal, oriented with u, v and up",
                   "[lighting][normals][property]", float, double) {
    using T = TestType;
    RandomDirs<T> rd(31);
    for (int i = 0; i < 2000; ++i) {
        const T hx = rd.uniform(-3, 3), hz = rd.uniform(-3, 3);
        const TangentFrame<T> f = tangentFrameFromSlopes(hx, hz);
        CHECK_THAT(len(f.tangent), Catch::Matchers::WithinAbs(1.0, kUnitTol<T>));
        CHECK_THAT(len(f.bitangent), Catch::Matchers::WithinAbs(1.0, kUnitTol<T>));
        CHECK_THAT(len(f.normal), Catch::Matchers::WithinAbs(1.0, kUnitTol<T>));
        CHECK_THAT(double(dot3(f.tangent, f.normal)), Catch::Matchers::WithinAbs(0.0, kUnitTol<T>));
        CHECK_THAT(double(dot3(f.bitangent, f.normal)),
                   Catch::Matchers::WithinAbs(0.0, kUnitTol<T>));
        CHECK_THAT(double(dot3(f.tangent, f.bitangent)),
                   Catch::Matchers::WithinAbs(0.0, kUnitTol<T>));
        CHECK(f.normal.y > T(0));
        CHECK(dot3(f.tangent, Vec3T<T>(T(1), hx, T(0))) > T(0));
        CHECK(dot3(f.bitangent, Vec3T<T>(T(0), hz, T(1))) >= T(0));
        const Vec3T<T> n = applyTangentFrame(rd.next(), f);
        CHECK_THAT(len(n), Catch::Matchers::WithinAbs(1.0, kUnitTol<T>));
    }
}

TEMPLATE_TEST_CASE("worldPlanarFrame: the spec 8.1 examples (flat ground, 45 degree slope)",
                   "[lighting][normals][spec]", float, double) {
    using T = TestType;
    const TangentFrame<T> flat = worldPlanarFrame(Vec3T<T>(T(0), T(1), T(0)));
    CHECK(flat.tangent == Vec3T<T>(T(1), T(0), T(0)));
    CHECK(flat.bitangent == Vec3T<T>(T(0), T(0), T(1))); // cross = -z, flipped to follow +v
    CHECK(flat.normal == Vec3T<T>(T(0), T(1), T(0)));
    checkVec(applyTangentFrame(Vec3T<T>(T(0.6), T(0), T(0.8)), flat), 0.6, 0.8, 0);
    checkVec(applyTangentFrame(Vec3T<T>(T(0), T(0.6), T(0.8)), flat), 0, 0.8, 0.6);
    const double r = std::sqrt(0.5);
    const TangentFrame<T> slope = worldPlanarFrame(Vec3T<T>(T(-r), T(r), T(0)));
    checkVec(slope.tangent, r, r, 0);
    checkVec(slope.bitangent, 0, 0, 1);
}

TEMPLATE_TEST_CASE("worldPlanarFrame: tilted planes with N.x N.z != 0 against the analytic frame",
                   "[lighting][normals][spec]", float, double) {
    // Plane y = a x + b z: dP/du = (1, a, 0), dP/dv = (0, b, 1), N = normalize(-a, 1, -b).
    // T = normalize(dP/du) exactly (it is orthogonal to N); B = cross(N, T) on the +v side.
    using T = TestType;
    for (const auto& [a, b] : {std::pair{0.3, -0.45}, {-1.2, 0.8}, {2.5, 1.5}, {-0.05, -3.0}}) {
        INFO("a " << a << " b " << b);
        const DVec3 n = glm::normalize(DVec3(-a, 1.0, -b));
        const DVec3 t = glm::normalize(DVec3(1.0, a, 0.0));
        DVec3 bt = glm::cross(n, t);
        if (glm::dot(bt, DVec3(0.0, b, 1.0)) < 0.0) {
            bt = -bt;
        }
        const TangentFrame<T> f = worldPlanarFrame(Vec3T<T>(n));
        for (int k = 0; k < 3; ++k) {
            CHECK_THAT(double(f.tangent[k]), Catch::Matchers::WithinAbs(t[k], kUnitTol<T>));
            CHECK_THAT(double(f.bitangent[k]), Catch::Matchers::WithinAbs(bt[k], kUnitTol<T>));
        }
        CHECK(f.tangent.z == T(0)); // t_u = (N.y, -N.x, 0): no Gram-Schmidt residue
        // It is the slope form of spec 8.1 at hx = -N.x/N.y, hz = -N.z/N.y.
        const TangentFrame<T> s = tangentFrameFromSlopes(T(a), T(b));
        CHECK_THAT(double(f.tangent.x),
                   Catch::Matchers::WithinAbs(double(s.tangent.x), kUnitTol<T>));
        CHECK_THAT(double(f.tangent.y),
                   Catch::Matchers::WithinAbs(double(s.tangent.y), kUnitTol<T>));
        CHECK_THAT(double(f.bitangent.x),
                   Catch::Matchers::WithinAbs(double(s.bitangent.x), kUnitTol<T>));
        CHECK_THAT(double(f.bitangent.z),
                   Catch::Matchers::WithinAbs(double(s.bitangent.z), kUnitTol<T>));
    }
    // N = +-z (no x/y extent): t_u = 0 falls back to +x.
    CHECK(worldPlanarFrame(Vec3T<T>(T(0), T(0), T(1))).tangent == Vec3T<T>(T(1), T(0), T(0)));
}

TEMPLATE_TEST_CASE("slerp: spec 8.2 table", "[lighting][normals][spec]", float, double) {
    using T = TestType;
    const Vec3T<T> z(T(0), T(0), T(1)), x(T(1), T(0), T(0));
    checkVec(slerp(z, x, T(0.5)), 0.7071068, 0, 0.7071068);
    checkVec(slerp(z, x, T(1) / T(3)), 0.5, 0, 0.8660254);
    checkVec(slerp(z, x, T(0)), 0, 0, 1);
    checkVec(slerp(z, x, T(1)), 1, 0, 0);
    CHECK(slerp(z, z, T(0.3)) == z);
}

TEMPLATE_TEST_CASE("slerp: endpoints, midpoint, clamped t and antipodal rule",
                   "[lighting][normals][edge]", float, double) {
    using T = TestType;
    RandomDirs<T> rd(37);
    for (int i = 0; i < 1000; ++i) {
        const Vec3T<T> a = rd.next(), b = rd.next();
        if (dot3(a, b) < T(-0.99)) {
            continue;
        }
        const Vec3T<T> s0 = slerp(a, b, T(0)), s1 = slerp(a, b, T(1));
        CHECK(angleBetween(s0, a) < kSlerpAbs<T>);
        CHECK(angleBetween(s1, b) < kSlerpAbs<T>);
        const Vec3T<T> m = slerp(a, b, T(0.5));
        CHECK_THAT(angleBetween(m, a),
                   Catch::Matchers::WithinAbs(angleBetween(m, b), 2 * kSlerpAbs<T>));
        CHECK(slerp(a, b, T(-2)) == s0);
        CHECK(slerp(a, b, T(5)) == s1);
    }
    const Vec3T<T> a(T(0), T(0), T(1));
    CHECK(slerp(a, -a, T(0.49)) == a);
    CHECK(slerp(a, -a, T(0.5)) == -a);
    CHECK(slerp(a, -a, T(0.9)) == -a);
}

TEMPLATE_TEST_CASE("slerp: unit length and agreement with the acos definition",
                   "[lighting][normals][reference]", float, double) {
    using T = TestType;
    RandomDirs<T> rd(43);
    for (int i = 0; i < 5000; ++i) {
        const Vec3T<T> a = rd.next(), b = rd.next();
        const T t = rd.uniform(0, 1);
        const Vec3T<T> s = slerp(a, b, t);
        const double d = double(dot3(a, b));
        if (d < -0.99 || d > 0.9995) {
            continue; // antipodal rule and nlerp branch are checked separately
        }
        // The formula divides by sin(Omega): rounding errors of Omega (an ULP of up to pi) grow
        // by 1/sin(Omega) towards the antipodal end, so the tolerance does too.
        const double cond = 1.0 + 1.0 / std::sqrt(1.0 - d * d);
        CHECK_THAT(len(s), Catch::Matchers::WithinAbs(1.0, cond * kSlerpAbs<T>));
        const DVec3 ref = slerpRef(DVec3(a), DVec3(b), double(t));
        CHECK_THAT(double(s.x), Catch::Matchers::WithinAbs(ref.x, cond * kSlerpAbs<T>));
        CHECK_THAT(double(s.y), Catch::Matchers::WithinAbs(ref.y, cond * kSlerpAbs<T>));
        CHECK_THAT(double(s.z), Catch::Matchers::WithinAbs(ref.z, cond * kSlerpAbs<T>));
    }
}

TEMPLATE_TEST_CASE("slerp: nlerp branch stays within 6e-7 rad of true slerp", "[lighting][normals]",
                   float, double) {
    using T = TestType;
    const DVec3 a(0.0, 0.0, 1.0);
    for (double om : {1e-4, 1e-3, 0.01, 0.0316}) { // a.b = cos(0.0316) = 0.99950, the threshold
        const DVec3 b(std::sin(om), 0.0, std::cos(om));
        for (double t : {0.1, 0.25, 0.5, 0.8}) {
            const Vec3T<T> s = slerp(Vec3T<T>(a), Vec3T<T>(b), T(t));
            const DVec3 exact(std::sin(t * om), 0.0, std::cos(t * om));
            CHECK(angleBetween(s, Vec3T<T>(exact)) < kNlerpMaxAngle + kSlerpAbs<T>);
        }
    }
}

TEMPLATE_TEST_CASE("rnm: spec 8.3 identities and table", "[lighting][normals][spec]", float,
                   double) {
    using T = TestType;
    const Vec3T<T> z(T(0), T(0), T(1));
    checkVec(rnm(Vec3T<T>(T(0.6), T(0), T(0.8)), Vec3T<T>(T(0), T(0.6), T(0.8))), 0.48, 0.6, 0.64);
    RandomDirs<T> rd(47);
    for (int i = 0; i < 1000; ++i) {
        Vec3T<T> b = rd.next(), d = rd.next();
        b.z = std::abs(b.z); // tangent-space normals point up
        d.z = std::abs(d.z);
        const Vec3T<T> r1 = rnm(z, d);
        const Vec3T<T> r2 = rnm(b, z);
        CHECK(angleBetween(r1, d) < 4 * kSlerpAbs<T>);
        CHECK(angleBetween(r2, b) < 4 * kSlerpAbs<T>);
        if (b.z > T(0.05)) { // away from the singular base -z
            const Vec3T<T> r = rnm(b, d);
            CHECK_THAT(len(r), Catch::Matchers::WithinAbs(1.0, kUnitTol<T>));
            // A rotation taking z to b keeps the angle of d to z as the angle of r to b.
            CHECK_THAT(double(dot3(r, b)),
                       Catch::Matchers::WithinAbs(double(d.z), 100 * kUnitTol<T>));
        }
    }
    const Vec3T<T> down(T(0), T(0), T(-1));
    CHECK(rnm(down, Vec3T<T>(T(0.6), T(0), T(0.8))) == down); // undefined rotation: keep base
}

TEMPLATE_TEST_CASE("composeShadingNormal: strengths and steepness select the maps",
                   "[lighting][normals]", float, double) {
    using T = TestType;
    const Vec3T<T> z(T(0), T(0), T(1));
    const Vec3T<T> small = Vec3T<T>(dirElevAz<double>(80, 30).x, dirElevAz<double>(80, 30).z,
                                    dirElevAz<double>(80, 30).y);
    const Vec3T<T> wavy(T(0.6), T(0), T(0.8));
    const Vec3T<T> glit(T(0), T(0.6), T(0.8));
    CHECK(composeShadingNormal(small, wavy, glit, T(0.7), T(1), T(0), T(0)) == z);
    // Flat ground (s = 1) picks the wavy map, vertical (s = 0) the small one.
    CHECK(angleBetween(composeShadingNormal(small, wavy, glit, T(1), T(1), T(1), T(0)), wavy) <
          4 * kSlerpAbs<T>);
    CHECK(angleBetween(composeShadingNormal(small, wavy, glit, T(0), T(1), T(1), T(0)), small) <
          4 * kSlerpAbs<T>);
    // Glitter alone: RNM(z, g) = g; on top of wavy it is the spec §8.3 table value.
    CHECK(angleBetween(composeShadingNormal(small, wavy, glit, T(1), T(1), T(0), T(1)), glit) <
          4 * kSlerpAbs<T>);
    checkVec(composeShadingNormal(small, wavy, glit, T(1), T(1), T(1), T(1)), 0.48, 0.6, 0.64);
    // k scales the tilt angle exactly: slerp(z, n, k) is k * angle(n) from z.
    const Vec3T<T> half = composeShadingNormal(small, wavy, glit, T(1), T(1), T(0.5), T(0));
    CHECK_THAT(angleBetween(half, z),
               Catch::Matchers::WithinAbs(0.5 * std::acos(0.8), 4 * kSlerpAbs<T>));
    RandomDirs<T> rd(53);
    for (int i = 0; i < 1000; ++i) {
        Vec3T<T> a = rd.next(), b = rd.next(), c = rd.next();
        a.z = std::abs(a.z);
        b.z = std::abs(b.z);
        c.z = std::abs(c.z);
        const Vec3T<T> n = composeShadingNormal(a, b, c, rd.uniform(0, 1), rd.uniform(0.1, 16),
                                                rd.uniform(0, 1), rd.uniform(0, 1));
        CHECK_THAT(len(n), Catch::Matchers::WithinAbs(1.0, 4 * kUnitTol<T>));
    }
}

TEMPLATE_TEST_CASE("pipeline case 4: k_g = k_d = 0 gives N_geo to 1 ULP",
                   "[lighting][normals][spec]", float, double) {
    using T = TestType;
    RandomDirs<T> rd(59);
    for (int i = 0; i < 500; ++i) {
        const TangentFrame<T> f = tangentFrameFromSlopes(rd.uniform(-2, 2), rd.uniform(-2, 2));
        const Vec3T<T> nt =
            composeShadingNormal(rd.next(), rd.next(), rd.next(), f.normal.y, T(1), T(0), T(0));
        const Vec3T<T> n = applyTangentFrame(nt, f);
        // The tangent normal is exactly +z; the world normal is N_geo times 1/sqrt(|N_geo|^2),
        // a factor within one ULP of 1, so each component moves by at most one ULP of 1.
        CHECK(nt == Vec3T<T>(T(0), T(0), T(1)));
        for (int k = 0; k < 3; ++k) {
            CHECK(std::abs(n[k] - f.normal[k]) <= std::numeric_limits<T>::epsilon());
        }
    }
}

TEMPLATE_TEST_CASE("decodeNormal: 2c - 1 then safeNormalize with +z fallback",
                   "[lighting][normals][edge]", float, double) {
    using T = TestType;
    const Vec3T<T> z(T(0), T(0), T(1));
    CHECK(decodeNormal(Vec3T<T>(T(0.5))) == z); // filtered to zero length
    const Vec3T<T> up = decodeNormal8<T>(128, 128, 255);
    const double c = 2.0 * 128.0 / 255.0 - 1.0; // 0.0039: "straight up" is not representable
    const double l = std::sqrt(2 * c * c + 1);
    // 2c - 1 cancels: the rounding of c/255 (an ULP of 0.5) is an absolute, not relative, error.
    CHECK_THAT(double(up.x), Catch::Matchers::WithinAbs(c / l, kUnitTol<T>));
    CHECK_THAT(double(up.z), specValue<T>(1 / l));
    const Vec3T<T> xn = decodeNormal8<T>(255, 128, 128);
    CHECK(xn.x > T(0.9999));
    CHECK_THAT(len(decodeNormal8<T>(3, 250, 17)), Catch::Matchers::WithinAbs(1.0, kUnitTol<T>));
    CHECK(decodeNormal(Vec3T<T>(std::numeric_limits<T>::quiet_NaN())) == z);
}

TEMPLATE_TEST_CASE("slerp: endpoints are returned exactly", "[lighting][normals]", float, double) {
    using T = TestType;
    const Vec3T<T> a(T(0.6), T(0), T(0.8));
    const Vec3T<T> b(T(0), T(0.28), T(0.96));
    CHECK(slerp(a, b, T(0)) == a);
    CHECK(slerp(a, b, T(1)) == b);
    CHECK(slerp(a, b, T(-2)) == a); // clamped
    CHECK(slerp(a, b, T(7)) == b);
}

TEMPLATE_TEST_CASE("composeShadingNormal: k_d = 0 ignores the detail maps", "[lighting][normals]",
                   float, double) {
    using T = TestType;
    const Vec3T<T> small(T(0.6), T(0), T(0.8)), wavy(T(0), T(0.6), T(0.8));
    const Vec3T<T> glitter(T(0), T(0.28), T(0.96));
    const Vec3T<T> z(T(0), T(0), T(1));
    // Detail off: the result is RNM(z, glitter) whatever the detail inputs are.
    CHECK(composeShadingNormal(small, wavy, glitter, T(0.7), T(1), T(0), T(1)) == rnm(z, glitter));
    CHECK(composeShadingNormal(z, z, glitter, T(0.2), T(3), T(0), T(1)) == rnm(z, glitter));
}
