// The batch the resolve hands to its vector stage (surface/surface.cpp): up to kSize pixels of
// one material, their surfaces as far as the scalar stage computes them, and the inputs and
// results of the normal pipeline (surface/normals-inl.h) one array per component, so that a
// vector of lanes loads and stores them directly.
#pragma once

#include <cstdint>

#include "sandref/surface/surface.h"
#include "sandref/texture/params.h"
#include "sandref/texture/sampler.h"
#include "sandref/texture/texture.h"

namespace sandref::detail {

// The normal maps and composition constants of one material (spec §8.3).
struct NormalJob {
    const Texture* glitter = nullptr;
    const Texture* wavy = nullptr;
    const Texture* small = nullptr;
    SamplerDesc glitterSampler, detailSampler;
    float glitterTile = 1.0f, wavyTile = 1.0f, smallTile = 1.0f;
    float steepnessPower = 1.0f, kd = 0.0f, kg = 0.0f;
    bool perturb() const noexcept { return glitter != nullptr || wavy != nullptr; }
};

// T: float, or double for the double pipeline.
template <typename T>
struct NormalBatchT {
    static constexpr int kSize = 64; // a multiple of every target's float lane count
    int count = 0;
    std::uint16_t material = 0;
    int x[kSize] = {}, y[kSize] = {};
    PixelSurfaceT<T> surface[kSize];
    // Inputs: the interpolated vertex normal, +-1 for front / back faces, and the mesh-UV
    // frame's interpolated tangent (times the facing) with its sign w * facing (0: the
    // world-planar frame).
    alignas(64) T nx[kSize] = {}, ny[kSize] = {}, nz[kSize] = {};
    alignas(64) T facing[kSize] = {};
    alignas(64) T tx[kSize] = {}, ty[kSize] = {}, tz[kSize] = {};
    alignas(64) T sign[kSize] = {};
    // Filtered normal-map colours, [map][channel]: glitter, wavy, small.
    alignas(64) T color[3][3][kSize] = {};
    // Results, also read by `sandref probe`: the frame, the decoded map normals, the
    // tangent-space normal and the steepness (left as they are when no map perturbs).
    alignas(64) T frame[6][kSize] = {}; // T.xyz, B.xyz
    alignas(64) T decoded[3][3][kSize] = {};
    alignas(64) T tangentNormal[3][kSize] = {};
    alignas(64) T steepness[kSize] = {};
    alignas(64) T hasNormal[kSize] = {}; // 1 where the vertex normal has a direction
    alignas(64) T geoNormal[3][kSize] = {};
    alignas(64) T normal[3][kSize] = {};
};
using NormalBatch = NormalBatchT<float>;

// One batched lookup of `tex` at uv / scale for every pixel k of the batch with want(k), the
// RGB form when `rgb` (a normal map's alpha is unused); use(k, colour) takes the results.
template <typename T, class Want, class Use>
void lookupBatch(const Texture& tex, const SamplerDesc& sd, float scale, bool rgb,
                 const NormalBatchT<T>& b, Want&& want, Use&& use) {
    constexpr int K = NormalBatch::kSize;
    const T inv = T(1) / static_cast<T>(scale);
    Vec2T<T> uv[K] = {}, dx[K] = {}, dy[K] = {};
    int index[K];
    int m = 0;
    for (int k = 0; k < b.count; ++k) {
        if (!want(k)) {
            continue;
        }
        const PixelSurfaceT<T>& s = b.surface[k];
        uv[m] = s.uv * inv;
        dx[m] = s.duvdx * inv;
        dy[m] = s.duvdy * inv;
        index[m++] = k;
    }
    Vec4T<T> c[K];
    const auto n = static_cast<std::size_t>(m);
    if (rgb) {
        sampleRgbBatch(tex, sd, n, uv, dx, dy, c);
    } else {
        sampleBatch(tex, sd, n, uv, dx, dy, c);
    }
    for (int j = 0; j < m; ++j) {
        use(index[j], c[j]);
    }
}

} // namespace sandref::detail
