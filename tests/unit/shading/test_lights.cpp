// The light inputs on lanes (shading/lights-inl.h), the one definition the lighting pass uses,
// at one lane of the static target: a point light's attenuation and the view vector, in float
// and double.
#include <catch2/catch.hpp>

#include <hwy/highway.h>

#include "sandref/shading/lights-inl.h"

using namespace sandref;

namespace {

namespace hn = hwy::HWY_NAMESPACE;
namespace ln = sandref::HWY_NAMESPACE::lanes;

template <typename T>
T attenuation(const Light& light, T dist) {
    const hn::CappedTag<T, 1> d;
    return hn::GetLane(ln::Attenuation(d, light, hn::Set(d, dist)));
}

template <typename T>
Vec3T<T> viewVector(const Vec3& eye, const Vec3& forward, const Vec3T<T>& P) {
    const hn::CappedTag<T, 1> d;
    return ln::Lane0<decltype(d)>(ln::ViewVector(d, eye, forward, ln::Set3(d, P)));
}

} // namespace

TEMPLATE_TEST_CASE("Attenuation: inverse square inside a smooth range window", "[lighting][lights]",
                   float, double) {
    using T = TestType;
    constexpr double kTol = 1e-6; // float evaluation of closed forms
    Light l;
    l.type = LightType::Point;
    CHECK(attenuation(l, T(2)) == T(0.25)); // 1/4, exact
    CHECK(static_cast<double>(attenuation(l, T(0))) ==
          Approx(1e4).epsilon(kTol)); // floored at 1 cm
    l.range = 4.0f;
    // d/range = 0.5: window (1 - 1/16)^2 = 225/256
    CHECK(static_cast<double>(attenuation(l, T(2))) == Approx(0.25 * 225.0 / 256.0).epsilon(kTol));
    CHECK(attenuation(l, T(4)) == T(0));
    CHECK(attenuation(l, T(5)) == T(0));
    l.falloff = Falloff::None;
    CHECK(attenuation(l, T(3.9)) == T(1));
    CHECK(attenuation(l, T(4.1)) == T(0));
    l.range = 0.0f;
    CHECK(attenuation(l, T(1000)) == T(1));
}

TEMPLATE_TEST_CASE("ViewVector: towards the camera, -camForward when the camera is on the point",
                   "[lighting][lights][edge]", float, double) {
    using T = TestType;
    const Vec3 fwd(0.0f, 0.0f, -1.0f);
    CHECK(viewVector(Vec3(0.0f, 0.0f, 5.0f), fwd, Vec3T<T>(T(0))) == Vec3T<T>(T(0), T(0), T(1)));
    CHECK(viewVector(Vec3(1.0f), fwd, Vec3T<T>(T(1))) == -Vec3T<T>(fwd));
    // Not unit before the normalisation: (3, 0, 4) / 5, to the last bits of the division.
    const Vec3T<T> v = viewVector(Vec3(3.0f, 0.0f, 4.0f), fwd, Vec3T<T>(T(0)));
    CHECK(static_cast<double>(v.x) == Approx(0.6).epsilon(1e-7));
    CHECK(v.y == T(0));
    CHECK(static_cast<double>(v.z) == Approx(0.8).epsilon(1e-7));
}
