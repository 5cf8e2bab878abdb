// Shared helpers of the shading, surface and frame tests: tolerances tied to the digits the
// spec (docs/spec/shading.md) prints, the per-pixel comparison tolerance of docs/shading.md,
// direction builders from angles, and a seeded random unit-vector source.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <catch2/catch.hpp>

#include "sandref/compare/compare.h"
#include "sandref/core/types.h"

namespace sandref::test {

// Relative error allowed on top of the spec's printed rounding: a few float ULPs (2^-23 ~ 1.2e-7
// each) for float; for double only the printed digits limit the comparison.
template <typename T>
inline constexpr double kRelTol = 1e-6;
template <>
inline constexpr double kRelTol<double> = 1e-12;

// Half a unit in the last printed digit of `expected` (printed with `digits` significant
// digits): the spec's own rounding.
inline double halfUnitInLastDigit(double expected, int digits) {
    if (expected == 0.0) {
        return 0.0;
    }
    const double e = std::floor(std::log10(std::abs(expected)));
    return 0.5 * std::pow(10.0, e - digits + 1);
}

// Matcher for a value the spec prints with `digits` significant digits (7 unless stated).
template <typename T>
Catch::Matchers::Floating::WithinAbsMatcher specValue(double expected, int digits = 7) {
    return Catch::Matchers::WithinAbs(expected, halfUnitInLastDigit(expected, digits) +
                                                    kRelTol<T> * std::abs(expected));
}

// Exact values (0, 1, exactly representable results), up to the precision's rounding.
template <typename T>
Catch::Matchers::Floating::WithinAbsMatcher nearlyExact(double expected) {
    return Catch::Matchers::WithinAbs(expected, kRelTol<T> * std::max(1.0, std::abs(expected)));
}

// A lobe x^e turns a relative input error d into e*d (spec §12.3): the tolerance of a lobe value
// is kLobeUlps rounding errors of the base (dot products and the normalisation of H), times e.
inline constexpr double kLobeUlps = 4.0;

template <typename T>
double lobeRelTol(double e) {
    return kRelTol<T> + kLobeUlps * e * double(std::numeric_limits<T>::epsilon());
}

// Matcher for a lobe value printed with `digits` significant digits, exponent e.
template <typename T>
Catch::Matchers::Floating::WithinAbsMatcher lobeValue(double expected, double e, int digits = 7) {
    return Catch::Matchers::WithinAbs(expected, halfUnitInLastDigit(expected, digits) +
                                                    lobeRelTol<T>(e) * std::abs(expected));
}

// The per-value comparison of whole pixels between two implementations or machines (float
// against the double oracle, a golden image against a fresh render; docs/compare.md,
// "Tolerances in the library"): a value fails when it differs by more than kPixelAbsTol AND by more
// than kPixelRelTol * |reference|. Defined once, by the compare library (docs/compare.md).
inline constexpr double kPixelAbsTol = compare::kPixelAbsTol;
inline constexpr double kPixelRelTol = compare::kPixelRelTol;

// +Y, the up direction of every test scene.
template <typename T>
constexpr Vec3T<T> up() {
    return Vec3T<T>(T(0), T(1), T(0));
}

inline double deg(double d) {
    return d * std::numbers::pi / 180.0;
}

// Unit vector at elevation `elevDeg` above the x-z plane, azimuth `azDeg` from +x towards +z,
// evaluated in double and rounded to T once.
template <typename T>
Vec3T<T> dirElevAz(double elevDeg, double azDeg = 0.0) {
    const double e = deg(elevDeg);
    const double a = deg(azDeg);
    return Vec3T<T>(T(std::cos(e) * std::cos(a)), T(std::sin(e)), T(std::cos(e) * std::sin(a)));
}

// Deterministic uniform unit vectors (fixed seed per test).
template <typename T>
class RandomDirs {
public:
    explicit RandomDirs(unsigned seed) : mRng(seed) {}
    Vec3T<T> next() {
        std::normal_distribution<double> n(0.0, 1.0);
        for (;;) {
            const double x = n(mRng), y = n(mRng), z = n(mRng);
            const double l = std::sqrt(x * x + y * y + z * z);
            if (l > 1e-6) {
                return Vec3T<T>(T(x / l), T(y / l), T(z / l));
            }
        }
    }
    // Uniform in [lo, hi).
    T uniform(double lo, double hi) {
        std::uniform_real_distribution<double> u(lo, hi);
        return T(u(mRng));
    }

private:
    std::mt19937 mRng;
};

template <typename T>
double len(const Vec3T<T>& v) {
    const double x = double(v.x), y = double(v.y), z = double(v.z);
    return std::sqrt(x * x + y * y + z * z);
}

// Unit length within a few ULPs of the precision.
template <typename T>
inline constexpr double kUnitTol = 4e-7;
template <>
inline constexpr double kUnitTol<double> = 1e-14;

} // namespace sandref::test
