// One texture lookup taken apart, for `sandref probe` (docs/probe.md, "Texture lookups"): the
// footprint analysis, the chosen levels and their weight, every anisotropic probe's position,
// and for each probe and level the texels read, as stored and decoded, with their weights.
// It recomputes the lookup in plain scalar code with the float (or double) operations of the
// sampler's kernels in their order (sampler.h), so its `value` is sample()'s (or the double
// sampleBatch's) bit for bit; the tests hold it to that. The kernels are not touched: a trace
// costs one lookup's arithmetic plus the bookkeeping, once per probed pixel.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sandref/core/types.h"
#include "sandref/texture/params.h"
#include "sandref/texture/texture.h"

namespace sandref {

// One texel read by a lookup.
struct TexelRead {
    int i = 0, j = 0;      // column, row of the level (after the wrap mode)
    std::size_t index = 0; // j * width + i
    // The stored channels: 8-bit codes (R8: 1, RGBA8: 4), 16-bit codes (RGBA16: 4) or floats
    // (RGBA32F: 4), each as a number.
    std::vector<double> stored;
    Vec4 decoded{0.0f};  // what the sampler filters (sRGB and UNORM decoded)
    double weight = 1.0; // its share of the probe's value at this level (a product of two)
};

// One probe's read of one level: nearest reads one texel, bilinear four, in the order
// (i0, j0), (i1, j0), (i0, j1), (i1, j1).
template <typename T>
struct LevelReadT {
    int level = 0;
    int width = 0, height = 0;
    // Texel-space coordinate: (u W - 1/2, v H - 1/2) for bilinear (the texel centres are the
    // integers), (u W, v H) for nearest (texel edges are the integers; nearest-lod0 uses the
    // fraction of u and v).
    Vec2T<T> texel{T(0)};
    Vec2T<T> fraction{T(0)}; // bilinear: the weights a, b (after subTexelBits)
    std::vector<TexelRead> texels;
    Vec4T<T> value{T(0)};
};

template <typename T>
struct ProbeReadT {
    Vec2T<T> uv{T(0)};                 // where this probe samples
    std::vector<LevelReadT<T>> levels; // one, or two where the level weight is above zero
    Vec4T<T> value{T(0)};              // blended across the levels
};

template <typename T>
struct LookupTraceT {
    Filter filter = Filter::Trilinear;
    Vec2T<T> uv{T(0)}, duvdx{T(0)}, duvdy{T(0)}; // as the sampler receives them (tile applied)
    bool empty = false;                          // a texture without texels: value is the default
    // Footprint (raster spec §4.8-§4.10), as computeLod reports it.
    T rhoMax = T(0), rhoMin = T(0);
    T anisotropy = T(1); // rhoMax / rhoMin (+inf for a degenerate footprint)
    int probeCount = 1;
    T lambda = T(0);
    Vec2T<T> majorAxis{T(0)};
    int level = 0;        // the first level
    int nextLevel = 0;    // the level blended in (level + 1, or level at the last)
    T levelWeight = T(0); // weight of nextLevel (after mipFractionBits); 0: level alone
    std::vector<ProbeReadT<T>> probes;
    // Nearest and nearest-lod0: the distance from the texel-space coordinate to the nearest
    // texel edge, in texels, along u and v and the smaller of the two.
    Vec2T<T> edgeDistance{T(0)};
    T nearestEdge = T(0);
    Vec4T<T> value{T(0)}; // the filtered result: sample()'s bits (channels 3: w as sample's)
};
using LookupTrace = LookupTraceT<float>;
using ProbeRead = ProbeReadT<float>;
using LevelRead = LevelReadT<float>;

// The trace of sample(tex, s, uv, duvdx, duvdy) (float) or of the double sampleBatch (double).
// uv and the derivatives are what the sampler receives (a caller's tile scale already applied).
template <typename T>
[[nodiscard]] LookupTraceT<T> traceLookup(const Texture& tex, const SamplerDesc& s, Vec2T<T> uv,
                                          Vec2T<T> duvdx, Vec2T<T> duvdy);

extern template LookupTraceT<float> traceLookup(const Texture&, const SamplerDesc&, Vec2, Vec2,
                                                Vec2);
extern template LookupTraceT<double> traceLookup(const Texture&, const SamplerDesc&, DVec2, DVec2,
                                                 DVec2);

} // namespace sandref
