// GPU-rule sampling (raster spec §4.7-§4.11, spec §9.3-§9.4): integer-index
// wrap modes, nearest/bilinear at level 0, trilinear with the exact-length LOD, the
// EXT_texture_filter_anisotropic example scheme, and texel-exact nearest-lod0.
// The texel decoder (texel_decode.h) is a template on the format so the inner loops carry no
// per-texel switch.
#include "sandref/texture/sampler.h"

#include <algorithm>
#include <cmath>

#include "texel_decode.h"

namespace sandref {

namespace {

// Everything one level needs, computed once per sample() call, not per probe or texel.
struct LevelRef {
    const std::uint8_t* data = nullptr;
    int w = 1, h = 1;
    float fw = 1.0f, fh = 1.0f;
    bool pow2W = true, pow2H = true;
};

LevelRef levelRef(const TextureLevel& lv) noexcept {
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
int floorToInt(float x) noexcept {
    constexpr float kLimit = 1073741824.0f; // 2^30
    if (!(x == x)) {
        return 0;
    }
    x = std::clamp(x, -kLimit, kLimit);
    // Truncate, then step down for negative non-integers: floor without a libm call
    // (baseline x86-64 has no SSE4.1 round instruction).
    const int t = static_cast<int>(x);
    return static_cast<float>(t) > x ? t - 1 : t;
}

// raster spec §4.7: wrap modes act on integer texel indices (Vulkan's formulas).
int wrapIndex(int i, int size, bool pow2, Wrap mode) noexcept {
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

// Optional fixed-point rounding of a weight in [0, 1] (0 bits: unchanged).
float quantise(float t, int bits) noexcept {
    if (bits <= 0) {
        return t;
    }
    const float scale = std::ldexp(1.0f, std::min(bits, 23)); // 23: a float's fraction width
    return std::round(t * scale) / scale;
}

Vec4 mixVec(const Vec4& a, const Vec4& b, float t) noexcept {
    return a * (1.0f - t) + b * t; // GLSL mix(): exact at t = 0 and t = 1
}

template <class D>
struct Sampler {
    const SamplerDesc& s;
    D decode{};

    Vec4 texel(const LevelRef& L, int i, int j) const noexcept {
        const std::size_t idx = static_cast<std::size_t>(j) * static_cast<std::size_t>(L.w) +
                                static_cast<std::size_t>(i);
        return decode(L.data + idx * static_cast<std::size_t>(D::kBytes));
    }

    // raster spec §4.7: i = floor(u W), wrapped.
    Vec4 nearest(const LevelRef& L, Vec2 uv) const noexcept {
        const int i = wrapIndex(floorToInt(uv.x * L.fw), L.w, L.pow2W, s.wrapU);
        const int j = wrapIndex(floorToInt(uv.y * L.fh), L.h, L.pow2H, s.wrapV);
        return texel(L, i, j);
    }

    // raster spec §4.7: i0 = floor(u W - 0.5), i1 = i0 + 1, alpha = frac(u W - 0.5).
    Vec4 bilinear(const LevelRef& L, Vec2 uv) const noexcept {
        const float x = uv.x * L.fw - 0.5f;
        const float y = uv.y * L.fh - 0.5f;
        const int ix = floorToInt(x), iy = floorToInt(y);
        // x - floor(x) is exact in float; the clamp only matters past +-2^30, where floorToInt
        // saturates.
        const float a =
            quantise(std::clamp(x - static_cast<float>(ix), 0.0f, 1.0f), s.subTexelBits);
        const float b =
            quantise(std::clamp(y - static_cast<float>(iy), 0.0f, 1.0f), s.subTexelBits);
        const int i0 = wrapIndex(ix, L.w, L.pow2W, s.wrapU);
        const int i1 = wrapIndex(ix + 1, L.w, L.pow2W, s.wrapU);
        const int j0 = wrapIndex(iy, L.h, L.pow2H, s.wrapV);
        const int j1 = wrapIndex(iy + 1, L.h, L.pow2H, s.wrapV);
        const Vec4 row0 = mixVec(texel(L, i0, j0), texel(L, i1, j0), a);
        const Vec4 row1 = mixVec(texel(L, i0, j1), texel(L, i1, j1), a);
        return mixVec(row0, row1, b);
    }

    // raster spec §4.8-§4.10: trilinear probes at the level pair of lambda.
    Vec4 trilinear(const Texture& tex, const LodInfo& lod, Vec2 uv) const noexcept {
        const int last = static_cast<int>(tex.levels.size()) - 1;
        int l0 = static_cast<int>(lod.lambda); // lambda >= 0: truncation is floor
        float frac = quantise(lod.lambda - static_cast<float>(l0), s.mipFractionBits);
        if (l0 >= last) { // lambda clamped to levels - 1: the smallest level alone
            l0 = last;
            frac = 0.0f;
        }
        const LevelRef L0 = levelRef(tex.levels[static_cast<std::size_t>(l0)]);
        const bool blend = frac > 0.0f;
        const LevelRef L1 =
            blend ? levelRef(tex.levels[static_cast<std::size_t>(std::min(l0 + 1, last))]) : L0;
        const auto probe = [&](Vec2 p) {
            const Vec4 c0 = bilinear(L0, p);
            return blend ? mixVec(c0, bilinear(L1, p), frac) : c0;
        };
        if (lod.probes <= 1) {
            return probe(uv);
        }
        // EXT_texture_filter_anisotropic example: average of N probes at
        // uv + (i / (N + 1) - 1/2) * major, i = 1..N, summed in order i = 1..N.
        Vec4 sum(0.0f);
        const float np1 = static_cast<float>(lod.probes + 1);
        for (int i = 1; i <= lod.probes; ++i) {
            const float t = static_cast<float>(i) / np1 - 0.5f;
            sum += probe(uv + t * lod.majorAxis);
        }
        return sum / static_cast<float>(lod.probes);
    }

    Vec4 run(const Texture& tex, Vec2 uv, Vec2 duvdx, Vec2 duvdy) const noexcept {
        switch (s.filter) {
        case Filter::Nearest: return nearest(levelRef(tex.levels[0]), uv);
        case Filter::Bilinear: return bilinear(levelRef(tex.levels[0]), uv);
        case Filter::Trilinear: return trilinear(tex, computeLod(tex, s, duvdx, duvdy), uv);
        case Filter::NearestLod0: {
            // Spec §9.4: i = min(floor((u - floor(u)) W), W - 1), all in float32.
            const LevelRef L = levelRef(tex.levels[0]);
            const float fu = uv.x - std::floor(uv.x); // std::floor: exact for any |u|
            const float fv = uv.y - std::floor(uv.y);
            const int i = std::clamp(floorToInt(fu * L.fw), 0, L.w - 1);
            const int j = std::clamp(floorToInt(fv * L.fh), 0, L.h - 1);
            return texel(L, i, j);
        }
        }
        return Vec4(0.0f);
    }
};

template <TexelFormat F>
Vec4 sampleFormat(const Texture& tex, const SamplerDesc& s, Vec2 uv, Vec2 dx, Vec2 dy) noexcept {
    if (tex.colorSpace == ColorSpace::SRGB) {
        return Sampler<detail::TexelDecoder<F, true>>{s}.run(tex, uv, dx, dy);
    }
    return Sampler<detail::TexelDecoder<F, false>>{s}.run(tex, uv, dx, dy);
}

} // namespace

LodInfo computeLod(const Texture& tex, const SamplerDesc& s, Vec2 duvdx, Vec2 duvdy) noexcept {
    LodInfo info;
    if (tex.levels.empty()) {
        return info;
    }
    const float w = static_cast<float>(tex.levels[0].width);
    const float h = static_cast<float>(tex.levels[0].height);
    // raster spec §4.8: rho = exact length of the scaled derivative vector (GL's ideal).
    const float ax = duvdx.x * w, ay = duvdx.y * h;
    const float bx = duvdy.x * w, by = duvdy.y * h;
    const float px = std::sqrt(ax * ax + ay * ay);
    const float py = std::sqrt(bx * bx + by * by);
    const bool xMajor = px >= py;
    info.rhoMax = xMajor ? px : py;
    info.rhoMin = xMajor ? py : px;
    if (!std::isfinite(px) || !std::isfinite(py)) {
        // NaN/Inf footprint: rho is forced to 0, so lambda = 0 and one probe (as llvmpipe).
        info.majorAxis = Vec2(0.0f);
        return info;
    }
    info.majorAxis = xMajor ? duvdx : duvdy;
    if (s.filter != Filter::Trilinear) {
        return info; // Nearest/Bilinear/NearestLod0 read level 0 and ignore the footprint
    }
    const float lastLevel = static_cast<float>(tex.levels.size() - 1);
    const float bias =
        std::isfinite(s.lodBias) ? s.lodBias : 0.0f; // a NaN bias would poison lambda
    // Magnification: the isotropic lambda log2(rho_max) + bias <= 0 means the whole footprint
    // fits in one texel, so one bilinear probe at level 0 is the answer (extra probes along a
    // sub-texel major axis would only blur).
    const bool minified = bias == 0.0f ? info.rhoMax > 1.0f // log2(r) > 0 exactly when r > 1
                                       : std::log2(info.rhoMax) + bias > 0.0f;
    if (!minified) {
        return info;
    }
    int n = 1;
    const int maxAniso = std::clamp(s.maxAniso, 1, 16); // [1, 16] as documented in params.h
    if (maxAniso > 1) {
        const float ratio = info.rhoMax / info.rhoMin; // rho_min = 0 gives +inf: N = maxAniso
        n = ratio >= static_cast<float>(maxAniso) ? maxAniso
                                                  : std::max(1, static_cast<int>(std::ceil(ratio)));
    }
    info.probes = n;
    // EXT_texture_filter_anisotropic example: lambda = log2(Pmax / N), then bias and clamp.
    const float lambda = std::log2(info.rhoMax / static_cast<float>(n)) + bias;
    info.lambda = std::clamp(lambda, 0.0f, lastLevel);
    return info;
}

Vec4 sample(const Texture& tex, const SamplerDesc& s, Vec2 uv, Vec2 duvdx, Vec2 duvdy) noexcept {
    if (tex.levels.empty() || tex.levels[0].width <= 0 || tex.levels[0].height <= 0) {
        return Vec4(0.0f, 0.0f, 0.0f, 1.0f);
    }
    switch (tex.format) {
    case TexelFormat::R8: return sampleFormat<TexelFormat::R8>(tex, s, uv, duvdx, duvdy);
    case TexelFormat::RGBA8: return sampleFormat<TexelFormat::RGBA8>(tex, s, uv, duvdx, duvdy);
    case TexelFormat::RGBA16: return sampleFormat<TexelFormat::RGBA16>(tex, s, uv, duvdx, duvdy);
    case TexelFormat::RGBA32F: return sampleFormat<TexelFormat::RGBA32F>(tex, s, uv, duvdx, duvdy);
    }
    return Vec4(0.0f, 0.0f, 0.0f, 1.0f);
}

} // namespace sandref
