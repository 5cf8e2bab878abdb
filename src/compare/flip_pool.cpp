// FLIP's pooling (flip.h, poolFlip): the mean, the extremes and the error-weighted quartiles of
// an error map.
#include "sandref/compare/flip.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <vector>

namespace sandref::compare {

namespace {

// Sorts positive floats, whose bit patterns as unsigned integers are in the order of their
// values: a radix sort of three passes over 11, 11 and 10 bits (a sorted sequence is unique, so
// this is what any sort gives).
void sortPositive(std::vector<float>& v) {
    if (v.size() < 4096) {
        std::sort(v.begin(), v.end());
        return;
    }
    std::vector<std::uint32_t> a(v.size()), b(v.size());
    std::transform(v.begin(), v.end(), a.begin(),
                   [](float f) { return std::bit_cast<std::uint32_t>(f); });
    for (int shift = 0; shift < 32; shift += 11) {
        std::array<std::size_t, 2048> start{};
        for (const std::uint32_t u : a) {
            ++start[(u >> shift) & 2047u];
        }
        std::size_t sum = 0;
        for (std::size_t& c : start) {
            const std::size_t k = c;
            c = sum;
            sum += k;
        }
        for (const std::uint32_t u : a) {
            b[start[(u >> shift) & 2047u]++] = u;
        }
        a.swap(b);
    }
    std::transform(a.begin(), a.end(), v.begin(),
                   [](std::uint32_t u) { return std::bit_cast<float>(u); });
}

} // namespace

FlipPooled poolFlip(const std::vector<float>& map) {
    FlipPooled out;
    if (map.empty()) {
        return out;
    }
    // The sorted errors. A map of +0 and positive values only (the usual case: FLIP of equal
    // pixels is exactly +0) sorts as its zeros followed by its sorted positive values, which
    // is what sorting everything gives, since equal values here have equal bits.
    std::vector<float> s;
    s.reserve(map.size());
    bool plain = true;
    for (float v : map) {
        if (v > 0.0f) {
            s.push_back(v);
        } else if (std::bit_cast<std::uint32_t>(v) != 0u) {
            plain = false; // -0, negative or NaN
            break;
        }
    }
    if (plain) {
        const std::size_t zeros = map.size() - s.size();
        sortPositive(s);
        s.insert(s.begin(), zeros, 0.0f);
    } else {
        s.assign(map.begin(), map.end());
        std::sort(s.begin(), s.end());
    }
    double total = 0.0;
    for (float v : s) {
        total += static_cast<double>(v);
    }
    // The mean sums in the map's own order; sorted sums would round differently from a
    // row-by-row mean only in the last bits, but one order is kept everywhere.
    double sum = 0.0;
    for (float v : map) {
        sum += static_cast<double>(v);
    }
    out.mean = sum / static_cast<double>(map.size());
    out.min = s.front();
    out.max = s.back();
    auto weighted = [&](double q) {
        double run = 0.0;
        for (float v : s) {
            run += static_cast<double>(v);
            if (run > q * total) {
                return v;
            }
        }
        return 0.0f; // every error is 0
    };
    out.weightedQ1 = weighted(0.25);
    out.weightedMedian = weighted(0.5);
    out.weightedQ3 = weighted(0.75);
    return out;
}

} // namespace sandref::compare
