#include "sandref/core/srgb.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/core/srgb.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep

#include <hwy/highway.h>

#include "sandref/core/srgb-inl.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {

void EncodeSrgb8Buffer(const float* rgb, std::size_t n, std::uint8_t* out) {
    EncodeSrgb8Row(rgb, n, out, srgb8EncodeBuckets());
}

} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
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

const Srgb8EncodeBuckets& srgb8EncodeBuckets() noexcept {
    static const Srgb8EncodeBuckets kBuckets = [] {
        const std::array<float, 256>& t = srgb8EncodeThresholds();
        // The code of x by counting the thresholds t[1..255] at or below it (x in [0, 1]).
        const auto codeOf = [&t](float x) {
            return static_cast<std::int32_t>(std::upper_bound(t.begin() + 1, t.end(), x) -
                                             (t.begin() + 1));
        };
        Srgb8EncodeBuckets b;
        const int shift = Srgb8EncodeBuckets::kShift;
        // The bucket below t[1]'s holds only code 0; every smaller key is clamped to it.
        b.firstKey = static_cast<std::int32_t>(std::bit_cast<std::uint32_t>(t[1]) >> shift) - 1;
        b.lastKey = static_cast<std::int32_t>(std::bit_cast<std::uint32_t>(1.0f) >> shift);
        for (std::int32_t k = b.firstKey; k <= b.lastKey; ++k) {
            const float first = std::bit_cast<float>(static_cast<std::uint32_t>(k) << shift);
            const std::int32_t c = codeOf(std::min(first, 1.0f));
            std::int32_t next = 0x10000; // code c + 1 starts in a later bucket (or never)
            if (c < 255) {
                const auto tb = std::bit_cast<std::uint32_t>(t[static_cast<std::size_t>(c) + 1]);
                if (static_cast<std::int32_t>(tb >> shift) == k) {
                    next = static_cast<std::int32_t>(tb & 0xffffu);
                }
            }
            b.entry.push_back(c << Srgb8EncodeBuckets::kCodeShift | next);
        }
        return b;
    }();
    return kBuckets;
}

HWY_EXPORT(EncodeSrgb8Buffer);

std::uint8_t encodeSrgb8Table(float x) noexcept {
    const hwy::HWY_NAMESPACE::CappedTag<float, 1> d;
    return static_cast<std::uint8_t>(hwy::HWY_NAMESPACE::GetLane(
        HWY_NAMESPACE::EncodeSrgb8(d, hwy::HWY_NAMESPACE::Set(d, x), srgb8EncodeBuckets())));
}

void encodeSrgb8(const float* rgb, std::size_t pixels, std::uint8_t* out) {
    (void)srgb8EncodeBuckets(); // built once, before the loop
    const std::size_t n = pixels * 3;
    parallelFor(tbb::blocked_range<std::size_t>(0, n, 4096),
                [&](const tbb::blocked_range<std::size_t>& r) {
                    HWY_DYNAMIC_DISPATCH(EncodeSrgb8Buffer)
                    (rgb + r.begin(), r.size(), out + r.begin());
                });
}

} // namespace sandref
#endif
