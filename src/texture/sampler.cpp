// GPU-rule sampling (raster spec §4.7-§4.11, spec §9.3-§9.4): integer-index
// wrap modes, nearest/bilinear at level 0, trilinear with the exact-length LOD, the
// EXT_texture_filter_anisotropic example scheme, and texel-exact nearest-lod0.
//
// The filtering (bilinear, trilinear, anisotropic) is written once on Highway vectors
// (sampler_lanes-inl.h, sampler_filter-inl.h) and compiled for every SIMD target, one
// translation unit per texel format (sampler_kernels.h; docs/performance.md, "Sampler (SIMD)").
// The lanes are lookups: a batch of lookups of one texture is grouped by first mip level, and
// the same probe of every lookup of a group is filtered together, with the texels fetched by
// gathers. Each lane performs exactly the float operations of the one-probe formulas of
// docs/textures.md in their order (no fused multiply-add), the decoded texels are the
// decoder's (texel_decode.h) values, and each lookup's probes are summed one after another in
// probe order, so every target, SCALAR included, and any batch size return the same bits.
// sample() is a batch of one. This file holds the entry points, the unfiltered modes and the
// dispatch by texel format.
#include "sandref/texture/sampler.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <hwy/highway.h>

#include "sampler_common.h"
#include "sampler_kernels.h"
#include "sampler_lanes-inl.h"
#include "sampler_lookups.h"
#include "texel_decode.h"

namespace sandref {

namespace {

bool empty(const Texture& tex) noexcept {
    return tex.levels.empty() || tex.levels[0].width <= 0 || tex.levels[0].height <= 0;
}

const std::uint8_t* texelAt(const detail::LevelRef& L, int i, int j, TexelFormat f) noexcept {
    const std::size_t idx =
        static_cast<std::size_t>(j) * static_cast<std::size_t>(L.w) + static_cast<std::size_t>(i);
    return L.data + idx * static_cast<std::size_t>(bytesPerTexel(f));
}

// Nearest (raster spec §4.7: i = floor(u W), wrapped) and nearest-lod0 (spec §9.4:
// i = min(floor((u - floor(u)) W), W - 1), in float32, or in double for the double
// pipeline): one texel, no filtering.
template <typename T>
Vec4T<T> sampleNearest(const Texture& tex, const SamplerDesc& s, Vec2T<T> uv) noexcept {
    const detail::LevelRef L = detail::levelRef(tex.levels[0]);
    const T fw = static_cast<T>(L.fw), fh = static_cast<T>(L.fh);
    int i = 0, j = 0;
    if (s.filter == Filter::Nearest) {
        i = detail::wrapIndex(detail::floorToInt(uv.x * fw), L.w, L.pow2W, s.wrapU);
        j = detail::wrapIndex(detail::floorToInt(uv.y * fh), L.h, L.pow2H, s.wrapV);
    } else {
        const T fu = uv.x - std::floor(uv.x); // std::floor: exact for any |u|
        const T fv = uv.y - std::floor(uv.y);
        i = std::clamp(detail::floorToInt(fu * fw), 0, L.w - 1);
        j = std::clamp(detail::floorToInt(fv * fh), 0, L.h - 1);
    }
    return Vec4T<T>(detail::decodeTexel(tex.format, tex.colorSpace, texelAt(L, i, j, tex.format)));
}

// Filtered lookups (Bilinear, Trilinear) on the dispatched target, by texel format.
template <typename T>
void filtered(const Texture& tex, const SamplerDesc& s, std::size_t n, const LookupColumnsT<T>& c,
              T* const* out, int channels) noexcept {
    switch (tex.format) {
    case TexelFormat::R8: detail::filteredR8(tex, s, n, c, out, channels); return;
    case TexelFormat::RGBA8: detail::filteredRgba8(tex, s, n, c, out, channels); return;
    case TexelFormat::RGBA16: detail::filteredRgba16(tex, s, n, c, out, channels); return;
    case TexelFormat::RGBA32F: detail::filteredRgba32f(tex, s, n, c, out, channels); return;
    }
}

// What a texture without texels returns: 0, with alpha 1 where four channels are asked for.
template <typename T>
Vec4T<T> noTexels(int channels) noexcept {
    return channels == 3 ? Vec4T<T>(T(0)) : Vec4T<T>(T(0), T(0), T(0), T(1));
}

// Lookups as columns, every filter: the one definition of what each filter mode does with a
// lookup (the pair form below converts to it).
template <typename T>
void sampleColumnsT(const Texture& tex, const SamplerDesc& s, std::size_t n,
                    const LookupColumnsT<T>& c, T* const* out, int channels) noexcept {
    const int used = channels == 3 ? 3 : 4;
    const auto put = [&](std::size_t k, const Vec4T<T>& r) {
        for (int ch = 0; ch < used; ++ch) {
            if (out[ch] != nullptr) {
                out[ch][k] = r[ch];
            }
        }
    };
    if (empty(tex)) {
        for (std::size_t k = 0; k < n; ++k) {
            put(k, noTexels<T>(channels));
        }
        return;
    }
    switch (s.filter) {
    case Filter::Nearest:
    case Filter::NearestLod0: {
        const bool scaled = c.scale != T(1);
        for (std::size_t k = 0; k < n; ++k) {
            const Vec2T<T> uv(c.u[k], c.v[k]);
            put(k, sampleNearest(tex, s, scaled ? uv * c.scale : uv));
        }
        return;
    }
    case Filter::Bilinear:
    case Filter::Trilinear: filtered(tex, s, n, c, out, channels); return;
    }
}

// Lookups given as Vec2 pairs, results as Vec4 (w 0 when channels is 3), through the column
// form 64 lookups at a time.
template <typename T>
void sampleChannels(const Texture& tex, const SamplerDesc& s, std::size_t n, const Vec2T<T>* uv,
                    const Vec2T<T>* duvdx, const Vec2T<T>* duvdy, Vec4T<T>* out,
                    int channels) noexcept {
    constexpr std::size_t kStep = 64;
    for (std::size_t first = 0; first < n; first += kStep) {
        const std::size_t m = std::min(kStep, n - first);
        T u[kStep], v[kStep], dxu[kStep], dxv[kStep], dyu[kStep], dyv[kStep];
        T r[4][kStep];
        for (std::size_t k = 0; k < m; ++k) {
            u[k] = uv[first + k].x;
            v[k] = uv[first + k].y;
            dxu[k] = duvdx[first + k].x;
            dxv[k] = duvdx[first + k].y;
            dyu[k] = duvdy[first + k].x;
            dyv[k] = duvdy[first + k].y;
        }
        const LookupColumnsT<T> c{u, v, dxu, dxv, dyu, dyv, T(1)};
        T* const cols[4] = {r[0], r[1], r[2], channels == 3 ? nullptr : r[3]};
        sampleColumnsT(tex, s, m, c, cols, channels);
        for (std::size_t k = 0; k < m; ++k) {
            out[first + k] = Vec4T<T>(r[0][k], r[1][k], r[2][k], channels == 3 ? T(0) : r[3][k]);
        }
    }
}

} // namespace

LodInfo computeLod(const Texture& tex, const SamplerDesc& s, Vec2 duvdx, Vec2 duvdy) noexcept {
    LodInfo info;
    if (tex.levels.empty()) {
        return info;
    }
    // One lane of the vector code the filtering uses (static target).
    namespace hn = hwy::HWY_NAMESPACE;
    using D1 = hn::CappedTag<float, 1>;
    const D1 d;
    const HWY_NAMESPACE::LodL<D1> l =
        HWY_NAMESPACE::ComputeLod(d, tex, s, hn::Set(d, duvdx.x), hn::Set(d, duvdx.y),
                                  hn::Set(d, duvdy.x), hn::Set(d, duvdy.y));
    info.rhoMax = hn::GetLane(l.rhoMax);
    info.rhoMin = hn::GetLane(l.rhoMin);
    info.probes = static_cast<int>(hn::GetLane(l.probes));
    info.lambda = hn::GetLane(l.lambda);
    info.majorAxis = Vec2(hn::GetLane(l.majorU), hn::GetLane(l.majorV));
    return info;
}

Vec4 sample(const Texture& tex, const SamplerDesc& s, Vec2 uv, Vec2 duvdx, Vec2 duvdy) noexcept {
    Vec4 r;
    sampleChannels(tex, s, 1, &uv, &duvdx, &duvdy, &r, 4);
    return r;
}

Vec3 sampleRgb(const Texture& tex, const SamplerDesc& s, Vec2 uv, Vec2 duvdx, Vec2 duvdy) noexcept {
    Vec4 r;
    sampleChannels(tex, s, 1, &uv, &duvdx, &duvdy, &r, 3);
    return Vec3(r.x, r.y, r.z);
}

void sampleBatch(const Texture& tex, const SamplerDesc& s, std::size_t n, const Vec2* uv,
                 const Vec2* duvdx, const Vec2* duvdy, Vec4* out) noexcept {
    sampleChannels(tex, s, n, uv, duvdx, duvdy, out, 4);
}

void sampleRgbBatch(const Texture& tex, const SamplerDesc& s, std::size_t n, const Vec2* uv,
                    const Vec2* duvdx, const Vec2* duvdy, Vec4* out) noexcept {
    sampleChannels(tex, s, n, uv, duvdx, duvdy, out, 3);
}

void sampleBatch(const Texture& tex, const SamplerDesc& s, std::size_t n, const DVec2* uv,
                 const DVec2* duvdx, const DVec2* duvdy, DVec4* out) noexcept {
    sampleChannels(tex, s, n, uv, duvdx, duvdy, out, 4);
}

void sampleRgbBatch(const Texture& tex, const SamplerDesc& s, std::size_t n, const DVec2* uv,
                    const DVec2* duvdx, const DVec2* duvdy, DVec4* out) noexcept {
    sampleChannels(tex, s, n, uv, duvdx, duvdy, out, 3);
}

void sampleColumns(const Texture& tex, const SamplerDesc& s, std::size_t n, const LookupColumns& in,
                   float* const out[4], int channels) noexcept {
    sampleColumnsT(tex, s, n, in, out, channels);
}

void sampleColumns(const Texture& tex, const SamplerDesc& s, std::size_t n,
                   const LookupColumnsT<double>& in, double* const out[4], int channels) noexcept {
    sampleColumnsT(tex, s, n, in, out, channels);
}

} // namespace sandref
