// Bit-level float comparisons of the SIMD and accuracy tests: identical bits, identical bits or
// both NaN, and the distance in units in the last place.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <span>

namespace sandref::test {

inline bool sameBits(float a, float b) {
    return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b);
}

// Two float sequences of the same length with the same bits at every position.
inline bool sameBits(std::span<const float> a, std::span<const float> b) {
    if (a.size() != b.size()) {
        return false;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (!sameBits(a[i], b[i])) {
            return false;
        }
    }
    return true;
}

inline bool sameBitsOrNaN(float a, float b) {
    return sameBits(a, b) || (std::isnan(a) && std::isnan(b));
}

// Distance in units in the last place between two finite floats (across zero too: the bit
// patterns are mapped to a monotonic integer line).
inline double ulpDistance(float a, float b) {
    const auto key = [](float f) {
        const auto u = static_cast<std::int64_t>(std::bit_cast<std::uint32_t>(f));
        return u >= 0x80000000LL ? 0x80000000LL - u : u;
    };
    return static_cast<double>(std::llabs(key(a) - key(b)));
}

} // namespace sandref::test
