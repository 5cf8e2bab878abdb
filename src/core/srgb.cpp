#include "sandref/core/srgb.h"

#include <algorithm>
#include <bit>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "sandref/core/parallel.h"

namespace sandref {

const std::array<float, 256>& srgb8ToLinearTable() noexcept {
    static const std::array<float, 256> kTable = [] {
        std::array<float, 256> t{};
        for (int i = 0; i < 256; ++i) {
            // Evaluated in double and rounded to float once (spec: "exact" table).
            t[static_cast<std::size_t>(i)] =
                static_cast<float>(srgbEotf(static_cast<double>(i) / 255.0));
        }
        return t;
    }();
    return kTable;
}

const std::array<float, 256>& srgb8EncodeThresholds() noexcept {
    static const std::array<float, 256> kThresholds = [] {
        std::array<float, 256> t{};
        t[0] = 0.0f;
        std::uint32_t lo = 0; // bit pattern of +0.0f; every float in [0, 1] is ordered by its bits
        const std::uint32_t one = std::bit_cast<std::uint32_t>(1.0f);
        for (int k = 1; k < 256; ++k) {
            // Smallest x in (t[k-1], 1] with encodeSrgb8Value(x) >= k, by bisection on the bits.
            std::uint32_t a = lo, b = one;
            while (a < b) {
                const std::uint32_t m = a + (b - a) / 2;
                if (encodeSrgb8Value(std::bit_cast<float>(m)) >= k) {
                    b = m;
                } else {
                    a = m + 1;
                }
            }
            t[static_cast<std::size_t>(k)] = std::bit_cast<float>(a);
            lo = a;
        }
        return t;
    }();
    return kThresholds;
}

namespace {

// t points at thresholds[1]; see encodeSrgb8Table.
inline std::uint8_t encodeWithThresholds(const float* t, float x) noexcept {
    if (!(x > 0.0f)) {
        return 0; // negative, zero and NaN, as encodeSrgb8Value
    }
    // The code is the number of thresholds t[1..255] at or below x: a branch-free binary search
    // (HDR noise makes the codes of neighbouring values unpredictable for a branching one).
    unsigned idx = 0;
    for (unsigned step = 128; step > 0; step >>= 1) {
        idx += t[idx + step - 1] <= x ? step : 0u;
    }
    return static_cast<std::uint8_t>(idx);
}

} // namespace

std::uint8_t encodeSrgb8Table(float x) noexcept {
    return encodeWithThresholds(srgb8EncodeThresholds().data() + 1, x);
}

void encodeSrgb8(const float* rgb, std::size_t pixels, std::uint8_t* out) {
    const float* t = srgb8EncodeThresholds().data() + 1; // built once, before the loop
    const std::size_t n = pixels * 3;
    parallelFor(tbb::blocked_range<std::size_t>(0, n, 4096),
                [&](const tbb::blocked_range<std::size_t>& r) {
                    for (std::size_t i = r.begin(); i != r.end(); ++i) {
                        out[i] = encodeWithThresholds(t, rgb[i]);
                    }
                });
}

} // namespace sandref
