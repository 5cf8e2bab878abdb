// Per-lookup pieces of the sampler shared by every SIMD target's kernel (src/texture/sampler.cpp
// is compiled once per target): the level reference, float-to-index floor and the wrap modes.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "sandref/texture/params.h"
#include "sandref/texture/texture.h"

namespace sandref::detail {

// Everything one level needs, computed once per sample() call, not per probe or texel.
struct LevelRef {
    const std::uint8_t* data = nullptr;
    int w = 1, h = 1;
    float fw = 1.0f, fh = 1.0f;
    bool pow2W = true, pow2H = true;
};

[[nodiscard]] inline LevelRef levelRef(const TextureLevel& lv) noexcept {
    LevelRef r;
    r.data = lv.bytes.data();
    r.w = lv.width;
    r.h = lv.height;
    r.fw = static_cast<float>(lv.width);
    r.fh = static_cast<float>(lv.height);
    r.pow2W = (lv.width & (lv.width - 1)) == 0;
    r.pow2H = (lv.height & (lv.height - 1)) == 0;
    return r;
}

// floor() to int without undefined behaviour: NaN maps to 0 and the range is limited to
// +-2^30 (beyond 2^24 a float has no fraction left, and 2^30 is a multiple of every
// power-of-two size, so repeat-wrapped indices stay exact up to there).
inline constexpr float kFloorLimit = 1073741824.0f; // 2^30

// For float and double (the double pipeline's coordinates, docs/accuracy.md).
template <typename T>
[[nodiscard]] inline int floorToInt(T x) noexcept {
    if (!(x == x)) {
        return 0;
    }
    x = std::clamp(x, static_cast<T>(-kFloorLimit), static_cast<T>(kFloorLimit));
    // Truncate, then step down for negative non-integers: floor without a libm call
    // (baseline x86-64 has no SSE4.1 round instruction).
    const int t = static_cast<int>(x);
    return static_cast<T>(t) > x ? t - 1 : t;
}

// raster spec §4.7: wrap modes act on integer texel indices (Vulkan's formulas).
[[nodiscard]] inline int wrapIndex(int i, int size, bool pow2, Wrap mode) noexcept {
    switch (mode) {
    case Wrap::Repeat:
        if (pow2) {
            return i & (size - 1); // two's complement makes this the floor-mod for negatives too
        }
        return ((i % size) + size) % size;
    case Wrap::ClampToEdge: return std::clamp(i, 0, size - 1);
    case Wrap::MirroredRepeat: {
        // (size - 1) - mirror((i mod 2 size) - size), mirror(a) = a >= 0 ? a : -(1 + a).
        const int period = 2 * size;
        const int m = (((i % period) + period) % period) - size;
        return (size - 1) - (m >= 0 ? m : -(1 + m));
    }
    }
    return 0;
}

// The scalar form of the kernels' Quantise: t rounded to `bits` fraction bits, half up; 0 and NaN
// stay as they are. One definition for the scalar recomputations of a lookup (the probe's trace,
// texture/sampler_trace.h, and the debug views' level choice, texture/level_choice.h).
template <typename T>
[[nodiscard]] T quantiseScalar(T t, int bits) noexcept {
    if (bits <= 0) {
        return t;
    }
    const T scale = static_cast<T>(std::ldexp(1.0f, std::min(bits, 23))); // 23: float's fraction
    const T y = t * scale;
    const T f = std::floor(y);
    T r = (y - f >= static_cast<T>(0.5f)) ? f + T(1) : f;
    if (y == T(0) || y != y) {
        r = y;
    }
    return r / scale;
}

// The kernels' PickLevels for one lookup of level of detail lambda (>= 0, or NaN) in a chain of
// `levels` levels: the first level floor(lambda) (at most the last), the level blended in, and
// its weight lambda - first rounded to mipFractionBits (0 at the last level).
template <typename T>
struct PickedLevels {
    int level = 0, next = 0;
    T weight = T(0);
};
template <typename T>
[[nodiscard]] PickedLevels<T> pickLevels(T lambda, int levels, int mipFractionBits) noexcept {
    const int last = levels - 1;
    const int l0 = lambda == lambda ? static_cast<int>(lambda) : 0; // lambda >= 0: floor
    PickedLevels<T> p;
    p.weight = l0 >= last ? T(0) : quantiseScalar(lambda - static_cast<T>(l0), mipFractionBits);
    p.level = std::min(l0, last);
    p.next = std::min(p.level + 1, last);
    return p;
}

} // namespace sandref::detail
