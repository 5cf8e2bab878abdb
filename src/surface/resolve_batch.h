// The batch the resolve hands to its vector stage (surface/surface_lanes.cpp): up to kSize pixels
// of one material, their surfaces as far as the quad lanes compute them, and the inputs and results
// of the normal pipeline (surface/normals-inl.h) one array per component, so that a vector of lanes
// loads and stores them directly.
#pragma once

#include <cstdint>

#include "sandref/gbuffer/gbuffer.h"
#include "sandref/mesh/geometry.h"
#include "sandref/raster/raster.h"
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
    // Room past kSize in the arrays the quad lanes' copy fills: it stores whole vectors of
    // compressed lanes, of which only the first ones are pixels.
    static constexpr int kPadded = kSize + 16;
    int count = 0;
    std::uint16_t material = 0;
    alignas(64) std::int32_t x[kPadded] = {}, y[kPadded] = {};
    // The surface values of each pixel that vary within a material (the material's constants
    // are the resolve's, looked up once per batch): window and view depth, the mapping
    // coordinate (u, v) and its quad derivatives, and the albedo and sparkle values (the
    // material's, replaced by its maps' lookups in finishBatch).
    alignas(64) T depth[kPadded] = {}, viewDepth[kPadded] = {};
    alignas(64) T u[kPadded] = {}, v[kPadded] = {};
    alignas(64) T dudx[kPadded] = {}, dvdx[kPadded] = {}, dudy[kPadded] = {}, dvdy[kPadded] = {};
    alignas(64) T albedo[3][kSize] = {};
    alignas(64) T sparkle[kSize] = {};
    // Inputs: the interpolated vertex normal, +-1 for front / back faces, and the mesh-UV
    // frame's interpolated tangent (times the facing) with its sign w * facing (0: the
    // world-planar frame).
    alignas(64) T nx[kPadded] = {}, ny[kPadded] = {}, nz[kPadded] = {};
    alignas(64) T facing[kPadded] = {};
    alignas(64) T tx[kPadded] = {}, ty[kPadded] = {}, tz[kPadded] = {};
    alignas(64) T sign[kPadded] = {};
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

// What the quad lanes of a batch read: the set-up triangles, the mesh, how the batch's
// material maps (world XZ, or mesh UV times uvScale; spec §8.1) and whether its pixels want the
// mesh's UV tangents (the mesh-UV frame).
struct QuadJob {
    const raster::SetupTriangle* triangles = nullptr;
    const Geometry* geometry = nullptr;
    bool worldXZ = true;
    float uvScale = 1.0f;
    bool tangents = false;
};

// What the copy of a batch's quad lanes into its columns needs of the material and the frame:
// whether the mesh-UV frame's tangents are wanted, whether the quad derivatives are (else they
// are zero), coarse or fine, their factor (ResolveContext::derivativeScale) and the material's
// albedo.
template <typename T>
struct CopyJobT {
    bool meshFrame = false;
    bool derivatives = false;
    bool coarse = true;
    T scale = T(1);
    Vec3T<T> albedo{T(1)};
};

// The 2x2 quads of one batch, GPU style: group g is one quad and one triangle with a pixel of
// the batch in it; lane 4g + p is position p of that quad (0
// top-left, 1 top-right, 2 bottom-left, 3 bottom-right), evaluated on that triangle's planes
// whether it covers the position or not (a helper lane), so that the quad derivatives are
// differences between lanes. Bit p of mask[g] marks the positions that are pixels of the
// batch. A quad whose pixels belong to two triangles is two groups.
//
// Consecutive groups of one triangle (a run of quads along a row inside it: about 60 % of the
// groups of the default frame) make one *run*: run[g] is group g's, and run[g + 1] is run[g]
// or run[g] + 1. The triangle's values are read once per run.
template <typename T>
struct QuadLanesT {
    static constexpr int kMaxGroups = NormalBatchT<T>::kSize; // each group has a pixel
    static constexpr int kMaxLanes = 4 * kMaxGroups; // a multiple of every target's lane count
    int groups = 0;
    int pixels = 0; // bits set in mask[0..groups)
    int runs = 0;   // run[groups - 1] + 1
    std::uint8_t mask[kMaxGroups] = {};
    std::uint8_t run[kMaxGroups] = {};     // group g's triangle is runTri[run[g]]
    std::uint32_t runTri[kMaxGroups] = {}; // the triangle of each run
    // Inputs per lane: the pixel position.
    alignas(64) std::int32_t px[kMaxLanes] = {}, py[kMaxLanes] = {};
    // Per run, what its lanes read of the triangle (filled by the vector stage): its planes
    // (the rasterizer's table), its source vertices' mapping attribute (position x, z or UV),
    // normals and (QuadJob::tangents) tangents, padded as the planes.
    static constexpr int kGroupPad = raster::PlaneTableT<T, kMaxGroups>::kSize;
    raster::PlaneTableT<T, kMaxGroups> planes;
    alignas(64) T attr[3][2][kGroupPad] = {}, normal[3][3][kGroupPad] = {};
    alignas(64) T tangent[3][3][kGroupPad] = {};
    alignas(64) T handed[kGroupPad] = {}; // the mesh-UV frame's handedness (vertex 0's w)
    T facing[kGroupPad] = {};             // +1 front face, -1 back face
    // Results per lane: raster::evalPixel's weights, depth and invW, the view depth 1 / invW
    // (0 where invW <= 0), the mapping coordinate, the interpolated vertex normal and tangent
    // (xyz; only for QuadJob::tangents).
    alignas(64) T w[3][kMaxLanes] = {};
    alignas(64) T depth[kMaxLanes] = {}, invW[kMaxLanes] = {}, viewDepth[kMaxLanes] = {};
    alignas(64) T u[kMaxLanes] = {}, v[kMaxLanes] = {};
    alignas(64) T n[3][kMaxLanes] = {}, t[3][kMaxLanes] = {};
    // Per lane, for the copy into the batch (resolveQuads): 1 where the lane is a pixel of the
    // batch (as a lane value and as an integer; set by add), its triangle's facing and the
    // mesh-UV frame's sign (handedness times facing; 0 for the world-planar frame; both set by
    // the vector stage) and, on targets whose vectors split groups, its quad derivatives.
    alignas(64) T keep[kMaxLanes] = {};
    alignas(64) std::int32_t keepI[kMaxLanes] = {};
    alignas(64) T facingLane[kMaxLanes] = {}, sign[kMaxLanes] = {};
    alignas(64) T dudx[kMaxLanes] = {}, dvdx[kMaxLanes] = {}, dudy[kMaxLanes] = {},
                  dvdy[kMaxLanes] = {};
    // No groups.
    void clear() noexcept {
        groups = 0;
        pixels = 0;
        runs = 0;
    }
    // Appends group (triangle, quad at x, y, positions `m`); the caller keeps groups and pixels
    // within kMaxGroups and NormalBatchT::kSize.
    void add(std::uint32_t triangle, int x, int y, std::uint8_t m) noexcept {
        const int g = groups++;
        if (runs == 0 || runTri[runs - 1] != triangle) {
            runTri[runs++] = triangle;
        }
        run[g] = static_cast<std::uint8_t>(runs - 1);
        mask[g] = m;
        for (int p = 0; p < 4; ++p) {
            const int j = 4 * g + p, pixel = (m >> p) & 1;
            px[j] = x + (p & 1);
            py[j] = y + (p >> 1);
            keep[j] = static_cast<T>(pixel);
            keepI[j] = pixel;
            pixels += pixel;
        }
    }
};

// Quad derivatives of position p of group g from the group's lanes: differences of the
// mapping coordinate at the quad's pixel centres, coarse (one pair per quad: top-right minus
// top-left, bottom-left minus top-left) or fine (per row / column), times `scale` where it is
// not 1. The vector copy (surface_lanes.cpp, CopyQuadLanes) takes the same differences by lane
// permutations.
template <typename T>
QuadDerivativesT<T> laneDerivatives(const QuadLanesT<T>& q, int g, int p, bool coarse,
                                    T scale) noexcept {
    const int j = 4 * g;
    const auto at = [&](int r) { return Vec2T<T>(q.u[j + r], q.v[j + r]); };
    QuadDerivativesT<T> d;
    if (coarse) {
        const Vec2T<T> tl = at(0);
        d.dx = at(1) - tl;
        d.dy = at(2) - tl;
    } else {
        const int row = 2 * (p >> 1), col = p & 1;
        d.dx = at(row + 1) - at(row);
        d.dy = at(col + 2) - at(col);
    }
    if (scale != T(1)) {
        d.dx *= scale;
        d.dy *= scale;
    }
    return d;
}

// One batched lookup of `tex` at uv / scale for every pixel k of the batch with want(k), the
// RGB form when `rgb` (a normal map's alpha is unused): channel c of pixel k goes to
// out[c][k] for every out[c] that is not null. The lookups read the batch's columns
// themselves where every pixel wants one, else columns of the wanted pixels.
template <typename T, class Want>
void lookupBatch(const Texture& tex, const SamplerDesc& sd, float scale, bool rgb,
                 const NormalBatchT<T>& b, Want&& want, T* const (&out)[4]) {
    constexpr int K = NormalBatch::kSize;
    const int channels = rgb ? 3 : 4;
    const T inv = T(1) / static_cast<T>(scale);
    int m = 0;
    while (m < b.count && want(m)) {
        ++m;
    }
    if (m == b.count) {
        const LookupColumnsT<T> c{b.u, b.v, b.dudx, b.dvdx, b.dudy, b.dvdy, inv};
        sampleColumns(tex, sd, static_cast<std::size_t>(m), c, out, channels);
        return;
    }
    T u[K], v[K], dudx[K], dvdx[K], dudy[K], dvdy[K];
    int index[K];
    m = 0;
    for (int k = 0; k < b.count; ++k) {
        if (!want(k)) {
            continue;
        }
        u[m] = b.u[k];
        v[m] = b.v[k];
        dudx[m] = b.dudx[k];
        dvdx[m] = b.dvdx[k];
        dudy[m] = b.dudy[k];
        dvdy[m] = b.dvdy[k];
        index[m++] = k;
    }
    const LookupColumnsT<T> c{u, v, dudx, dvdx, dudy, dvdy, inv};
    T r[4][K];
    T* cols[4] = {};
    for (int ch = 0; ch < channels; ++ch) {
        cols[ch] = out[ch] != nullptr ? r[ch] : nullptr;
    }
    sampleColumns(tex, sd, static_cast<std::size_t>(m), c, cols, channels);
    for (int ch = 0; ch < channels; ++ch) {
        for (int j = 0; j < m && cols[ch] != nullptr; ++j) {
            out[ch][index[j]] = r[ch][j];
        }
    }
}

// The G-buffer values of batch pixel k, plane by plane where the plane is allocated (the
// constant planes are the resolve's storeConstantPlanes). The vector stores of the resolve
// (surface_lanes.cpp, StoreBatch) write the same values for runs of whole quads.
template <typename T>
void storePixel(GBufferT<T>& gb, const NormalBatchT<T>& b, int k) noexcept {
    const std::size_t i = gb.index(b.x[k], b.y[k]);
    gb.depth[i] = b.depth[k];
    gb.material[i] = b.material;
    const auto put = [&](Buffer<T>& plane, std::size_t n, T c0, T c1, T c2) {
        if (!plane.empty()) {
            T* p = plane.data() + n * i;
            p[0] = c0;
            if (n > 1) {
                p[1] = c1;
            }
            if (n > 2) {
                p[2] = c2;
            }
        }
    };
    put(gb.normal, 3, b.normal[0][k], b.normal[1][k], b.normal[2][k]);
    put(gb.geoNormal, 3, b.geoNormal[0][k], b.geoNormal[1][k], b.geoNormal[2][k]);
    put(gb.albedo, 3, b.albedo[0][k], b.albedo[1][k], b.albedo[2][k]);
    put(gb.viewDepth, 1, b.viewDepth[k], T(0), T(0));
    put(gb.sparkle, 1, b.sparkle[k], T(0), T(0));
    put(gb.uv, 2, b.u[k], b.v[k], T(0));
    put(gb.duvdx, 2, b.dudx[k], b.dvdx[k], T(0));
    put(gb.duvdy, 2, b.dudy[k], b.dvdy[k], T(0));
}

// The vector stages of surface_lanes.cpp on the SIMD target chosen at run time, each at the
// precision of its batch: the quad lanes of job's runs in q (EvalQuadLanes), the lanes that are
// pixels into the batch's columns (CopyQuadLanes), the normal pipeline of spec §8 over the
// batch (ResolveNormals), and the float batch's pixels into the G-buffer (StoreBatch).
template <typename T>
void evalQuadLanes(const QuadJob& job, QuadLanesT<T>& q) noexcept;
template <typename T>
void copyQuadLanes(QuadLanesT<T>& q, const CopyJobT<T>& job, NormalBatchT<T>& b) noexcept;
template <typename T>
void resolveNormals(const NormalJob& job, NormalBatchT<T>& b) noexcept;
void storeBatchLanes(GBuffer& gb, const NormalBatch& b) noexcept;

} // namespace sandref::detail
