// The exact sRGB decode table and the parallel 8-bit encoder (see post/color.h).
#include "sandref/post/color.h"

#include <algorithm>
#include <bit>
#include "sandref/core/parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace sandref {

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

std::uint8_t encodeSrgb8Table(float x) noexcept {
    if (!(x > 0.0f)) {
        return 0; // negative, zero and NaN, as encodeSrgb8Value
    }
    const std::array<float, 256>& t = srgb8EncodeThresholds();
    // The code is the number of thresholds t[1..255] at or below x.
    const auto it = std::upper_bound(t.begin() + 1, t.end(), x);
    return static_cast<std::uint8_t>(it - (t.begin() + 1));
}

void encodeSrgb8(const float* rgb, std::size_t pixels, std::uint8_t* out) {
    (void)srgb8EncodeThresholds(); // built once, before the parallel loop
    const std::size_t n = pixels * 3;
    parallelFor(tbb::blocked_range<std::size_t>(0, n, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              out[i] = encodeSrgb8Table(rgb[i]);
                          }
                      });
}

} // namespace sandref
