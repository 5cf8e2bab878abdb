// GPU-rule texture sampling: wrap modes, nearest / bilinear / trilinear, LOD from the quad
// derivatives (exact vector-length rho), EXT_texture_filter_anisotropic's example scheme, and
// the texel-exact nearest-lod0 mode. Coordinates are normalised (u, v) with the derivatives
// d(u,v)/dx and d(u,v)/dy of one pixel step.
#pragma once

#include <cstddef>

#include "sandref/core/types.h"
#include "sandref/texture/params.h"
#include "sandref/texture/texture.h"

namespace sandref {

// Footprint analysis of one lookup, exposed for tests and for `sandref probe`.
struct LodInfo {
    float rhoMax = 0.0f, rhoMin = 0.0f; // texels per pixel along the major / minor axis
    int probes = 1;                     // N anisotropic probes (1 = isotropic)
    float lambda = 0.0f;                // level of detail after bias and clamping
    Vec2 majorAxis{0.0f};               // (du, dv) of the major axis in normalised coords
};

[[nodiscard]] LodInfo computeLod(const Texture& tex, const SamplerDesc& s, Vec2 duvdx,
                                 Vec2 duvdy) noexcept;

// Lookups held as columns, one array per value, the way the resolve's batches hold them.
// Every value is multiplied by `scale` first (uv * scale, duvdx * scale, duvdy * scale, as a
// caller scaling the Vec2 pairs would; a scale of 1 passes the values unchanged).
template <typename T>
struct LookupColumnsT {
    const T* u = nullptr;
    const T* v = nullptr;
    const T* dudx = nullptr;
    const T* dvdx = nullptr;
    const T* dudy = nullptr;
    const T* dvdy = nullptr;
    T scale = T(1);
};
using LookupColumns = LookupColumnsT<float>;

// n lookups from columns, results as columns: out[c][k] is channel c of lookup k (channels 4:
// all four filtered; channels 3: x, y, z filtered, the fourth column untouched, for normal
// maps), for every column out[c] that is not null. Filtered lookups run on the SIMD target
// chosen at run time (core/simd.h); every target returns the same bits (docs/performance.md,
// "Sampler (SIMD)"). The double overload is the double pipeline's (`--precision double`,
// docs/accuracy.md): the same formulas with the coordinates, footprint, level of detail,
// filter weights and sums in double and the texels as stored (decoded to float, then widened);
// log2 is the C library's there. The tests' pair forms (src/texture/sampler_lookups.h) are built
// on these.
void sampleColumns(const Texture& tex, const SamplerDesc& s, std::size_t n, const LookupColumns& in,
                   float* const out[4], int channels) noexcept;
void sampleColumns(const Texture& tex, const SamplerDesc& s, std::size_t n,
                   const LookupColumnsT<double>& in, double* const out[4], int channels) noexcept;

} // namespace sandref
