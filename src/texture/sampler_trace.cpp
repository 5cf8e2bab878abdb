// traceLookup (sampler_trace.h): one lookup of src/texture/sampler.cpp recomputed in scalar
// code. Each step names the kernel function whose lane arithmetic it repeats; the operations
// and their order are the kernel's (no fused multiply-add: -ffp-contract=off), so the value is
// the kernel's bit for bit (tests/unit/texture/test_sampler_trace.cpp checks it against
// sample() and the double sampleBatch for every format, filter and wrap mode).
#include "sandref/texture/sampler_trace.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "sampler_common.h"
#include "sandref/core/exp2log2.h"
#include "texel_decode.h"

namespace sandref {

namespace {

// Log2R: sandref's log2 for float (the kernels' Log2), the C library's for double.
template <typename T>
T log2R(T x) noexcept {
    if constexpr (std::is_same_v<T, float>) {
        return log2Float(x);
    } else {
        return std::log2(x);
    }
}

// ClampStd: std::clamp's comparisons, NaN passing through.
template <typename T>
T clampStd(T v, T lo, T hi) noexcept {
    return v < lo ? lo : (hi < v ? hi : v);
}

using detail::quantiseScalar;

// The stored channels of texel `index` of a level, as numbers.
std::vector<double> storedTexel(TexelFormat f, const std::uint8_t* p) {
    std::vector<double> v;
    switch (f) {
    case TexelFormat::R8: v.push_back(p[0]); break;
    case TexelFormat::RGBA8:
        for (int c = 0; c < 4; ++c) {
            v.push_back(p[c]);
        }
        break;
    case TexelFormat::RGBA16:
        for (int c = 0; c < 4; ++c) {
            v.push_back(detail::load16(p + 2 * c));
        }
        break;
    case TexelFormat::RGBA32F:
        for (int c = 0; c < 4; ++c) {
            float x = 0.0f;
            std::memcpy(&x, p + 4 * c, sizeof x);
            v.push_back(static_cast<double>(x));
        }
        break;
    }
    return v;
}

TexelRead readTexel(const Texture& tex, const detail::LevelRef& L, int i, int j, double weight) {
    TexelRead r;
    r.i = i;
    r.j = j;
    r.index =
        static_cast<std::size_t>(j) * static_cast<std::size_t>(L.w) + static_cast<std::size_t>(i);
    const std::uint8_t* p = L.data + r.index * static_cast<std::size_t>(bytesPerTexel(tex.format));
    r.stored = storedTexel(tex.format, p);
    r.decoded = detail::decodeTexel(tex.format, tex.colorSpace, p);
    r.weight = weight;
    return r;
}

// FloorToInt's general path: NaN -> 0, clamp to +-2^30, floor; as value and as index.
template <typename T>
T floorClamped(T x) noexcept {
    const T lim = static_cast<T>(detail::kFloorLimit);
    const T xc = std::min(std::max(x != x ? T(0) : x, -lim), lim);
    return std::floor(xc);
}

// Bilinear: x = u W - 1/2, i0 = floor(x), a = frac(x) (quantised), both indices wrapped,
// mix(mix(t00, t10, a), mix(t01, t11, a), b).
template <typename T>
LevelReadT<T> bilinear(const Texture& tex, const SamplerDesc& s, int level, Vec2T<T> p) {
    const detail::LevelRef L = detail::levelRef(tex.levels[static_cast<std::size_t>(level)]);
    LevelReadT<T> r;
    r.level = level;
    r.width = L.w;
    r.height = L.h;
    const T half = static_cast<T>(0.5f);
    const T x = p.x * static_cast<T>(L.fw) - half;
    const T y = p.y * static_cast<T>(L.fh) - half;
    r.texel = Vec2T<T>(x, y);
    const T fx = floorClamped(x), fy = floorClamped(y);
    const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
    const T a = quantiseScalar(clampStd(x - fx, T(0), T(1)), s.subTexelBits);
    const T b = quantiseScalar(clampStd(y - fy, T(0), T(1)), s.subTexelBits);
    r.fraction = Vec2T<T>(a, b);
    const int c0 = detail::wrapIndex(ix, L.w, L.pow2W, s.wrapU);
    const int c1 = detail::wrapIndex(ix + 1, L.w, L.pow2W, s.wrapU);
    const int j0 = detail::wrapIndex(iy, L.h, L.pow2H, s.wrapV);
    const int j1 = detail::wrapIndex(iy + 1, L.h, L.pow2H, s.wrapV);
    const T a1 = T(1) - a;
    const T b1 = T(1) - b;
    const double da = static_cast<double>(a), db = static_cast<double>(b);
    const double da1 = static_cast<double>(a1), db1 = static_cast<double>(b1);
    r.texels.push_back(readTexel(tex, L, c0, j0, da1 * db1));
    r.texels.push_back(readTexel(tex, L, c1, j0, da * db1));
    r.texels.push_back(readTexel(tex, L, c0, j1, da1 * db));
    r.texels.push_back(readTexel(tex, L, c1, j1, da * db));
    for (int c = 0; c < 4; ++c) {
        const T t00 = static_cast<T>(r.texels[0].decoded[c]);
        const T t10 = static_cast<T>(r.texels[1].decoded[c]);
        const T t01 = static_cast<T>(r.texels[2].decoded[c]);
        const T t11 = static_cast<T>(r.texels[3].decoded[c]);
        const T row0 = t00 * a1 + t10 * a;
        const T row1 = t01 * a1 + t11 * a;
        r.value[c] = row0 * b1 + row1 * b;
    }
    return r;
}

// ComputeLod and PickLevels for one lookup.
template <typename T>
void footprint(const Texture& tex, const SamplerDesc& s, LookupTraceT<T>& t) {
    const T w = static_cast<T>(static_cast<float>(tex.levels[0].width));
    const T h = static_cast<T>(static_cast<float>(tex.levels[0].height));
    const T ax = t.duvdx.x * w, ay = t.duvdx.y * h;
    const T bx = t.duvdy.x * w, by = t.duvdy.y * h;
    const T px = std::sqrt(ax * ax + ay * ay);
    const T py = std::sqrt(bx * bx + by * by);
    const bool xMajor = px >= py;
    t.rhoMax = xMajor ? px : py;
    t.rhoMin = xMajor ? py : px;
    t.anisotropy = t.rhoMax / t.rhoMin;
    const T inf = std::numeric_limits<T>::infinity();
    const bool finite = std::abs(px) < inf && std::abs(py) < inf;
    t.majorAxis = finite ? (xMajor ? t.duvdx : t.duvdy) : Vec2T<T>(T(0));
    T n = T(1), lambda = T(0);
    if (s.filter == Filter::Trilinear) {
        const float bias = std::isfinite(s.lodBias) ? s.lodBias : 0.0f;
        const bool minified =
            finite &&
            (bias == 0.0f ? t.rhoMax > T(1) : log2R(t.rhoMax) + static_cast<T>(bias) > T(0));
        if (minified) {
            const int maxAniso = std::clamp(s.maxAniso, 1, 16);
            if (maxAniso > 1) {
                const T ratio = t.rhoMax / t.rhoMin;
                const T cap = static_cast<T>(maxAniso);
                const T c = std::ceil(ratio >= cap ? T(1) : ratio);
                n = ratio >= cap ? cap : (c < T(1) ? T(1) : c);
            }
            const T l = log2R(t.rhoMax / n) + static_cast<T>(bias);
            const T last = static_cast<T>(tex.levels.size() - 1);
            lambda = l < T(0) ? T(0) : (last < l ? last : l);
        }
    }
    t.probeCount = static_cast<int>(n);
    t.lambda = lambda;
    const detail::PickedLevels<T> p =
        detail::pickLevels(lambda, static_cast<int>(tex.levels.size()), s.mipFractionBits);
    t.level = p.level;
    t.nextLevel = p.next;
    t.levelWeight = p.weight;
}

// FilterGroup for one lookup: probe i = 1..N at uv + (i / (N + 1) - 1/2) major, each blended
// between the two levels where the weight is above zero, summed in probe order, over N.
template <typename T>
void filtered(const Texture& tex, const SamplerDesc& s, LookupTraceT<T>& t) {
    footprint(tex, s, t);
    const T n = static_cast<T>(t.probeCount);
    const T f = t.levelWeight, f1 = T(1) - f;
    const bool single = n <= T(1);
    const T np1 = n + T(1);
    Vec4T<T> sum(T(0));
    for (int i = 1; i <= t.probeCount; ++i) {
        ProbeReadT<T> pr;
        const T ti = static_cast<T>(i) / np1 - static_cast<T>(0.5f);
        pr.uv = single ? t.uv : Vec2T<T>(t.uv.x + ti * t.majorAxis.x, t.uv.y + ti * t.majorAxis.y);
        pr.levels.push_back(bilinear(tex, s, t.level, pr.uv));
        pr.value = pr.levels[0].value;
        if (f > T(0)) {
            pr.levels.push_back(bilinear(tex, s, t.nextLevel, pr.uv));
            for (int c = 0; c < 4; ++c) {
                pr.value[c] = pr.levels[0].value[c] * f1 + pr.levels[1].value[c] * f;
            }
        }
        for (int c = 0; c < 4; ++c) {
            sum[c] = sum[c] + pr.value[c];
        }
        t.probes.push_back(std::move(pr));
    }
    if (single) {
        t.value = t.probes[0].value;
    } else {
        for (int c = 0; c < 4; ++c) {
            t.value[c] = sum[c] / n;
        }
    }
}

// sampleNearest: one texel of level 0.
template <typename T>
void nearest(const Texture& tex, const SamplerDesc& s, LookupTraceT<T>& t) {
    footprint(tex, s, t); // reported only: level 0, one probe
    const detail::LevelRef L = detail::levelRef(tex.levels[0]);
    const T fw = static_cast<T>(L.fw), fh = static_cast<T>(L.fh);
    T x = T(0), y = T(0);
    int i = 0, j = 0;
    if (s.filter == Filter::Nearest) {
        x = t.uv.x * fw;
        y = t.uv.y * fh;
        i = detail::wrapIndex(detail::floorToInt(x), L.w, L.pow2W, s.wrapU);
        j = detail::wrapIndex(detail::floorToInt(y), L.h, L.pow2H, s.wrapV);
    } else {
        x = (t.uv.x - std::floor(t.uv.x)) * fw;
        y = (t.uv.y - std::floor(t.uv.y)) * fh;
        i = std::clamp(detail::floorToInt(x), 0, L.w - 1);
        j = std::clamp(detail::floorToInt(y), 0, L.h - 1);
    }
    const auto edge = [](T c) {
        const T fr = c - std::floor(c);
        return std::min(fr, T(1) - fr);
    };
    t.edgeDistance = Vec2T<T>(edge(x), edge(y));
    t.nearestEdge = std::min(t.edgeDistance.x, t.edgeDistance.y);
    ProbeReadT<T> pr;
    pr.uv = t.uv;
    LevelReadT<T> lr;
    lr.width = L.w;
    lr.height = L.h;
    lr.texel = Vec2T<T>(x, y);
    lr.texels.push_back(readTexel(tex, L, i, j, 1.0));
    lr.value = Vec4T<T>(lr.texels[0].decoded);
    pr.value = lr.value;
    pr.levels.push_back(std::move(lr));
    t.value = pr.value;
    t.probes.push_back(std::move(pr));
}

} // namespace

template <typename T>
LookupTraceT<T> traceLookup(const Texture& tex, const SamplerDesc& s, Vec2T<T> uv, Vec2T<T> duvdx,
                            Vec2T<T> duvdy) {
    LookupTraceT<T> t;
    t.filter = s.filter;
    t.uv = uv;
    t.duvdx = duvdx;
    t.duvdy = duvdy;
    if (tex.levels.empty() || tex.levels[0].width <= 0 || tex.levels[0].height <= 0) {
        t.empty = true;
        t.value = Vec4T<T>(T(0), T(0), T(0), T(1));
        return t;
    }
    if (s.filter == Filter::Nearest || s.filter == Filter::NearestLod0) {
        nearest(tex, s, t);
    } else {
        filtered(tex, s, t);
    }
    return t;
}

template LookupTraceT<float> traceLookup(const Texture&, const SamplerDesc&, Vec2, Vec2, Vec2);
template LookupTraceT<double> traceLookup(const Texture&, const SamplerDesc&, DVec2, DVec2, DVec2);

} // namespace sandref
