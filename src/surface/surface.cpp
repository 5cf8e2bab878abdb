// Geometry-pass "fragment shader": visibility buffer -> G-buffer, with GPU-style 2x2 quads.
//
// For a covered pixel the triangle that won the depth test is evaluated again at the pixel
// centre (the same exact evaluation the rasterizer used, so depth matches bit for bit) and at
// the quad's other pixel centres, which act as helper pixels: the triangle's plane equations
// are simply extrapolated there, as a GPU does. dFdx/dFdy are differences between those
// evaluations: coarse (one pair per quad: top-right minus top-left, bottom-left minus top-left)
// or fine (per row / per column).
//
// The work is split in two stages over batches of pixels of one material (resolve_batch.h):
// a scalar stage per pixel (plane evaluation, interpolation, derivatives), the batch's texture
// lookups (texture/sampler.h, a SIMD lane per lookup), and a vector stage, compiled for every
// SIMD target, that runs the normal pipeline of spec §8 (surface/normals-inl.h) on full vectors
// of pixels, with the normal-map lookups between its two halves. resolvePixel is a batch of one, so
// `sandref probe` and the resolve pass agree bit for bit on every target (docs/performance.md,
// "Resolve (SIMD)").
#include "sandref/surface/surface.h"

#include <cmath>
#include <type_traits>

#include "resolve_batch.h"
#include "sandref/core/math.h"
#include "sandref/shading/common.h"
#include "sandref/texture/sampler.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/surface/surface.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep

#include <hwy/highway.h>

#include "sandref/surface/normals-inl.h"

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace {

using namespace lanes;

template <class D, typename T = hn::TFromD<D>>
HWY_INLINE V3T<D> Load3(D d, const T* x, const T* y, const T* z, std::size_t i) {
    return {hn::Load(d, x + i), hn::Load(d, y + i), hn::Load(d, z + i)};
}
template <class D, typename T = hn::TFromD<D>>
HWY_INLINE V3T<D> Load3(D d, const T (*c)[detail::NormalBatch::kSize], std::size_t i) {
    return Load3(d, c[0], c[1], c[2], i);
}
template <class D, typename T = hn::TFromD<D>>
HWY_INLINE void Store3(D d, const V3T<D>& v, T (*c)[detail::NormalBatch::kSize], std::size_t i) {
    hn::Store(v.x, d, c[0] + i);
    hn::Store(v.y, d, c[1] + i);
    hn::Store(v.z, d, c[2] + i);
}

// One normal map's filtered colour for every pixel of the batch that has a direction.
template <typename T>
void SampleMap(const Texture& tex, const SamplerDesc& sd, float tile, detail::NormalBatchT<T>& b,
               T (*out)[detail::NormalBatch::kSize]) {
    detail::lookupBatch(
        tex, sd, tile, true, b, [&](int k) { return b.hasNormal[k] != T(0); },
        [&](int k, const Vec4T<T>& c) {
            out[0][k] = c.x;
            out[1][k] = c.y;
            out[2][k] = c.z;
        });
}

// The vector stage of one batch: geometric normal, tangent frame, normal-map decode and
// composition, world shading normal (spec §8.1-§8.3), as resolvePixel documents; in float, or
// in double lanes for the double pipeline.
template <typename Real>
void ResolveNormalsT(const detail::NormalJob& job, detail::NormalBatchT<Real>& b) {
    using D = hn::ScalableTag<Real>;
    const D d;
    const std::size_t N = hn::Lanes(d);
    const std::size_t end = (static_cast<std::size_t>(b.count) + N - 1) / N * N;
    const V3T<D> up = Set3(d, Vec3(0.0f, 1.0f, 0.0f));
    const VT<D> one = hn::Set(d, Real(1));
    const bool perturb = job.perturb();
    for (std::size_t i = 0; i < end; i += N) {
        // Geometric (vertex) normal; back faces of two-sided materials see the flipped normal,
        // as a GPU shader using gl_FrontFacing would. Zero (or cancelling) vertex normals
        // leave no direction: the shading normal is stored as zero, so the lighting pass
        // applies spec §3 (N zero -> (0, 1, 0)) and counts the pixel in
        // RenderStats::badNormals, and there is no frame to perturb.
        MT<D> has;
        const V3T<D> n = SafeNormalize(d, Load3(d, b.nx, b.ny, b.nz, i), up, &has);
        const VT<D> facing = hn::Load(d, b.facing + i);
        const V3T<D> ngeo = MulS(n, hn::IfThenElse(has, facing, one));
        Store3(d, ngeo, b.geoNormal, i);
        Store3(d, Zero3Unless(has, ngeo), b.normal, i);
        hn::Store(hn::IfThenElseZero(has, one), d, b.hasNormal + i);
        if (!perturb) {
            continue;
        }
        // Tangent frame (spec §8.1): the mesh's UV tangents where the material maps by mesh UV
        // and the mesh has them (Gram-Schmidt against N, B = cross(N, T) w), else the
        // per-pixel world-planar frame of the front-face normal, negated on back faces.
        const FrameL<D> wp = WorldPlanarFrameL(d, MulS(ngeo, facing));
        V3T<D> T = MulS(wp.tangent, facing), B = MulS(wp.bitangent, facing);
        const VT<D> sign = hn::Load(d, b.sign + i);
        const MT<D> mesh = hn::Ne(sign, hn::Zero(d));
        if (!hn::AllFalse(d, mesh)) {
            const FrameL<D> mf = MeshTangentFrameL(d, ngeo, Load3(d, b.tx, b.ty, b.tz, i), sign);
            T = Select3(mesh, mf.tangent, T);
            B = Select3(mesh, mf.bitangent, B);
        }
        Store3(d, T, b.frame, i);
        Store3(d, B, b.frame + 3, i);
    }
    if (!perturb) {
        return;
    }
    if (job.glitter) {
        SampleMap(*job.glitter, job.glitterSampler, job.glitterTile, b, b.color[0]);
    }
    if (job.wavy) {
        SampleMap(*job.wavy, job.detailSampler, job.wavyTile, b, b.color[1]);
        SampleMap(*job.small, job.detailSampler, job.smallTile, b, b.color[2]);
    }
    const V3T<D> z = Set3(d, Vec3(0.0f, 0.0f, 1.0f));
    for (std::size_t i = 0; i < end; i += N) {
        const MT<D> has = hn::Ne(hn::Load(d, b.hasNormal + i), hn::Zero(d));
        const V3T<D> nGlitter = job.glitter ? DecodeNormalL(d, Load3(d, b.color[0], i)) : z;
        const V3T<D> nWavy = job.wavy ? DecodeNormalL(d, Load3(d, b.color[1], i)) : z;
        const V3T<D> nSmall = job.wavy ? DecodeNormalL(d, Load3(d, b.color[2], i)) : z;
        const V3T<D> ngeo = Load3(d, b.geoNormal, i);
        const VT<D> steep = Sat(d, ngeo.y); // s = dot(N_geo, up), spec §8.3
        const V3T<D> nt =
            ComposeShadingNormalL(d, nSmall, nWavy, nGlitter, steep, Real(job.steepnessPower),
                                  Real(job.kd), Real(job.kg));
        const V3T<D> world =
            ApplyTangentFrameL(d, nt, Load3(d, b.frame, i), Load3(d, b.frame + 3, i), ngeo);
        Store3(d, Select3(has, world, Load3(d, b.normal, i)), b.normal, i);
        Store3(d, nGlitter, b.decoded[0], i);
        Store3(d, nWavy, b.decoded[1], i);
        Store3(d, nSmall, b.decoded[2], i);
        Store3(d, nt, b.tangentNormal, i);
        hn::Store(steep, d, b.steepness + i);
    }
}

} // namespace

void ResolveNormals(const detail::NormalJob& job, detail::NormalBatch& b) {
    ResolveNormalsT(job, b);
}
void ResolveNormalsDouble(const detail::NormalJob& job, detail::NormalBatchT<double>& b) {
    ResolveNormalsT(job, b);
}

} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sandref {

HWY_EXPORT(ResolveNormals);
HWY_EXPORT(ResolveNormalsDouble);

namespace {

// Vertex attribute A (float data) at weights w, in T: ((a0*w0 + a1*w1) + a2*w2), no
// contraction; the double pipeline widens the attributes first.
template <typename T, typename A>
auto interp(const std::vector<A>& attr, const std::uint32_t* idx, const Vec3T<T>& w) noexcept {
    using R = glm::vec<A::length(), T, glm::defaultp>;
    return (R(attr[idx[0]]) * w.x + R(attr[idx[1]]) * w.y) + R(attr[idx[2]]) * w.z;
}

detail::NormalJob normalJob(const ResolveContext& ctx, std::uint16_t matId) noexcept {
    const Material& m = ctx.scene->materials[matId];
    const MaterialTextures& tex = ctx.textures->perMaterial[matId];
    detail::NormalJob j;
    j.glitter = tex.glitter;
    j.wavy = tex.wavy;
    j.small = tex.wavy ? tex.small : nullptr;
    j.glitterSampler = m.glitter.sampler;
    j.detailSampler = m.detail.sampler;
    j.glitterTile = m.glitter.map.tile;
    j.wavyTile = m.detail.wavy.tile;
    j.smallTile = m.detail.small.tile;
    j.steepnessPower = m.detail.steepnessPower;
    j.kd = tex.wavy ? m.detail.strength : 0.0f;
    j.kg = tex.glitter ? m.glitter.strength : 0.0f;
    return j;
}

template <typename T>
Vec2T<T> mappingCoordinateT(const Geometry& geo, const Material& m, const std::uint32_t* idx,
                            const Vec3T<T>& w) noexcept {
    if (m.mapping == Mapping::WorldXZ) {
        const Vec3T<T> p = interp(geo.positions, idx, w);
        return Vec2T<T>{p.x, p.z};
    }
    return interp(geo.uvs, idx, w) * static_cast<T>(m.uvScale);
}

// What the scalar stage reads of a batch's material, looked up once per batch.
template <typename T>
struct BatchMaterialT {
    const Material* material = nullptr;
    std::uint16_t id = 0;
    // The mesh-UV frame's inputs are wanted: the material maps by mesh UV, the mesh has UV
    // tangents and a normal map perturbs (spec §8.1).
    bool meshFrame = false;
    Vec3T<T> albedo{T(1)};
    T sand = T(1), roughness = T(1), metalness = T(0);
};

template <typename T>
BatchMaterialT<T> batchMaterial(const ResolveContext& ctx, std::uint16_t matId) noexcept {
    const Material& m = ctx.scene->materials[matId];
    const MaterialTextures& tex = ctx.textures->perMaterial[matId];
    BatchMaterialT<T> r;
    r.material = &m;
    r.id = matId;
    r.meshFrame = m.mapping == Mapping::MeshUV && !ctx.geometry->tangents.empty() &&
                  (tex.glitter || tex.wavy);
    r.albedo = Vec3T<T>(m.albedo); // an albedo map replaces it in finishBatch
    r.sand = ctx.needs->shading[matId].sand ? T(1) : T(0);
    r.roughness = static_cast<T>(m.roughness);
    r.metalness = static_cast<T>(m.metalness);
    return r;
}

// The scalar stage of one pixel into slot k of the batch: everything but the normals. `ev` is
// the triangle's evaluation at the pixel (evalPixelT's values), `bm` the batch's material.
template <typename T>
void resolveScalar(const ResolveContext& ctx, const BatchMaterialT<T>& bm, std::uint32_t tri, int x,
                   int y, const raster::PixelEvalT<T>& ev, const QuadDerivativesT<T>& d,
                   detail::NormalBatchT<T>& b, int k) noexcept {
    const Geometry& geo = *ctx.geometry;
    const raster::SetupTriangle& st = ctx.raster->triangles[tri];
    const std::uint32_t* idx = &geo.indices[3u * st.sourceTriangle];

    b.x[k] = x;
    b.y[k] = y;
    PixelSurfaceT<T>& s = b.surface[k];
    s = PixelSurfaceT<T>{};
    s.material = bm.id;
    s.depth = ev.depth;
    s.viewDepth = ev.invW > T(0) ? T(1) / ev.invW : T(0);
    s.uv = mappingCoordinateT(geo, *bm.material, idx, ev.weights);
    s.duvdx = d.dx;
    s.duvdy = d.dy;

    const T facing = st.frontFacing ? T(1) : T(-1);
    const Vec3T<T> nInterp = interp(geo.normals, idx, ev.weights);
    b.nx[k] = nInterp.x;
    b.ny[k] = nInterp.y;
    b.nz[k] = nInterp.z;
    b.facing[k] = facing;
    // The mesh-UV frame's inputs (spec §8.1); sign 0 selects the world-planar frame.
    b.sign[k] = T(0);
    if (bm.meshFrame) {
        const T handed = static_cast<T>(geo.tangents[idx[0]].w);
        if (handed != T(0)) {
            const Vec4T<T> t4 = interp(geo.tangents, idx, ev.weights);
            b.tx[k] = t4.x * facing;
            b.ty[k] = t4.y * facing;
            b.tz[k] = t4.z * facing;
            b.sign[k] = handed * facing;
        }
    }

    s.albedo = bm.albedo;
    s.sand = bm.sand;
    s.roughness = bm.roughness;
    s.metalness = bm.metalness;
}

// The albedo and sparkle lookups and the vector stage. The normals stay in the batch's columns
// (geoNormal, normal); the surfaces' normal fields are not set.
template <typename T>
void finishBatch(const ResolveContext& ctx, detail::NormalBatchT<T>& b) noexcept {
    const Material& m = ctx.scene->materials[b.material];
    const MaterialTextures& tex = ctx.textures->perMaterial[b.material];
    const auto all = [](int) { return true; };
    if (tex.albedo) {
        detail::lookupBatch(*tex.albedo, m.albedoTexture->sampler, m.uvScale, false, b, all,
                            [&](int k, const Vec4T<T>& a) {
                                b.surface[k].albedo = Vec3T<T>{a.x, a.y, a.z};
                            });
    }
    if (tex.sparkle) {
        detail::lookupBatch(*tex.sparkle, m.sparkleMap.sampler, m.sparkleMap.map.tile, false, b,
                            all, [&](int k, const Vec4T<T>& a) { b.surface[k].sparkle = a.x; });
    }
    if constexpr (std::is_same_v<T, float>) {
        HWY_DYNAMIC_DISPATCH(ResolveNormals)(normalJob(ctx, b.material), b);
    } else {
        HWY_DYNAMIC_DISPATCH(ResolveNormalsDouble)(normalJob(ctx, b.material), b);
    }
}

// Plane v, N values per pixel, gets get(surface) of every pixel of the batch (at: indices).
template <int N, typename T, class Get>
void storePlane(Buffer<T>& v, const detail::NormalBatchT<T>& b, const std::size_t* at,
                Get&& get) noexcept {
    if (v.empty()) {
        return;
    }
    for (int k = 0; k < b.count; ++k) {
        const auto a = get(b.surface[k]);
        if constexpr (N == 1) {
            v[at[k]] = a;
        } else {
            for (int c = 0; c < N; ++c) {
                v[N * at[k] + static_cast<std::size_t>(c)] = a[c];
            }
        }
    }
}

// Plane v, 3 values per pixel, gets the batch's columns c[0..2] (at: indices).
template <typename T>
void storeColumns3(Buffer<T>& v, const T (*c)[detail::NormalBatch::kSize], int count,
                   const std::size_t* at) noexcept {
    if (v.empty()) {
        return;
    }
    for (int k = 0; k < count; ++k) {
        T* p = v.data() + 3 * at[k];
        p[0] = c[0][k];
        p[1] = c[1][k];
        p[2] = c[2][k];
    }
}

// Writes the batch's surfaces into the G-buffer planes that are allocated, plane by plane.
template <typename T>
void storeBatch(GBufferT<T>& gb, const detail::NormalBatchT<T>& b) noexcept {
    std::size_t at[detail::NormalBatch::kSize];
    for (int k = 0; k < b.count; ++k) {
        at[k] = gb.index(b.x[k], b.y[k]);
        gb.depth[at[k]] = b.surface[k].depth;
        gb.material[at[k]] = b.surface[k].material;
    }
    using S = PixelSurfaceT<T>;
    storeColumns3(gb.normal, b.normal, b.count, at);
    storeColumns3(gb.geoNormal, b.geoNormal, b.count, at);
    storePlane<3>(gb.albedo, b, at, [](const S& s) { return s.albedo; });
    storePlane<1>(gb.viewDepth, b, at, [](const S& s) { return s.viewDepth; });
    storePlane<1>(gb.sparkle, b, at, [](const S& s) { return s.sparkle; });
    storePlane<2>(gb.uv, b, at, [](const S& s) { return s.uv; });
    storePlane<2>(gb.duvdx, b, at, [](const S& s) { return s.duvdx; });
    storePlane<2>(gb.duvdy, b, at, [](const S& s) { return s.duvdy; });
    // roughness, metalness, materialId and sandMask: storeConstantPlanes, once per rect.
}

// The planes that hold a constant of the pixel's material (roughness, metalness, materialId,
// sandMask: the values resolveScalar gives the surface, BatchMaterialT's), written for every
// pixel of `rect` from the material plane after the batches, run by run (pixels of one
// material side by side in a row) while the rect is in the cache; pixels nothing covers get
// the planes' nothing-drawn values, as fillRect. Cheaper than a scattered store per pixel and
// plane in storeBatch (docs/performance.md, "Against the goals", the last table). Which planes
// these are is GBufferT::isConstantPlane's list.
template <typename T>
void storeConstantPlanes(const ResolveContext& ctx, const Rect& rect, GBufferT<T>& gb) {
    using G = GBufferT<T>;
    struct Plane {
        T* data;
        T empty;
        T BatchMaterialT<T>::*field; // nullptr: materialId, the id itself
    };
    Plane planes[4];
    int count = 0;
    G::forEachFloatPlane(gb, gb.layout, [&](Buffer<T>& v, bool on, std::size_t, T empty) {
        if (!on || !gb.isConstantPlane(v)) {
            return;
        }
        T BatchMaterialT<T>::*field = &v == &gb.roughness   ? &BatchMaterialT<T>::roughness
                                      : &v == &gb.metalness ? &BatchMaterialT<T>::metalness
                                      : &v == &gb.sandMask  ? &BatchMaterialT<T>::sand
                                                            : nullptr; // materialId
        planes[count++] = {v.data(), empty, field};
    });
    if (count == 0) {
        return;
    }
    BatchMaterialT<T> bm;
    const auto w = static_cast<std::size_t>(rect.width());
    for (int y = rect.y0; y < rect.y1; ++y) {
        const std::size_t row = gb.index(rect.x0, y);
        const std::uint16_t* mat = gb.material.data() + row;
        for (std::size_t i = 0; i < w;) {
            const std::uint16_t m = mat[i];
            std::size_t j = i + 1;
            while (j < w && mat[j] == m) {
                ++j;
            }
            const bool drawn = m != G::kNoMaterial;
            if (drawn && (bm.material == nullptr || bm.id != m)) {
                bm = batchMaterial<T>(ctx, m);
            }
            for (int p = 0; p < count; ++p) {
                const Plane& pl = planes[p];
                const T value = !drawn                ? pl.empty
                                : pl.field != nullptr ? bm.*pl.field
                                                      : static_cast<T>(m);
                std::fill(pl.data + row + i, pl.data + row + j, value);
            }
            i = j;
        }
    }
}

Vec3 column3(const float (*c)[detail::NormalBatch::kSize], int k) noexcept {
    return Vec3(c[0][k], c[1][k], c[2][k]);
}

} // namespace

Vec2 mappingCoordinate(const Geometry& geo, const Material& m, const std::uint32_t* idx,
                       const Vec3& w) noexcept {
    return mappingCoordinateT(geo, m, idx, w);
}

namespace {

// The quad derivatives of `tri` for pixel (x, y): differences of the mapping coordinate at the
// pixel centres of its 2x2 quad, coarse (one pair per quad) or fine (per row / column). own(p)
// is the coordinate at quad position p (0 top-left, 1 top-right, 2 bottom-left, 3
// bottom-right) where the pixel there already computed it for this triangle, else nullptr;
// the other positions are helper evaluations of the triangle's planes (evalWeights, which
// gives evalPixel's weights bit for bit, so both are the same value).
template <typename T, class Own>
QuadDerivativesT<T> derivativesOf(const ResolveContext& ctx, std::uint32_t tri, int x, int y,
                                  Own&& own) noexcept {
    const raster::SetupTriangle& st = ctx.raster->triangles[tri];
    const std::uint32_t* idx = &ctx.geometry->indices[3u * st.sourceTriangle];
    const Material& m = ctx.scene->materials[ctx.geometry->triangleMaterial[st.sourceTriangle]];
    const int qx = x & ~1, qy = y & ~1;
    auto at = [&](int p) {
        if (const Vec2T<T>* known = own(p)) {
            return *known;
        }
        return mappingCoordinateT(*ctx.geometry, m, idx,
                                  raster::evalWeightsT<T>(st, qx + (p & 1), qy + (p >> 1)).weights);
    };
    QuadDerivativesT<T> d;
    if (ctx.derivatives == Derivatives::Coarse) {
        const Vec2T<T> tl = at(0);
        d.dx = at(1) - tl;
        d.dy = at(2) - tl;
    } else {
        const int row = 2 * (y - qy), col = x - qx;
        d.dx = at(row + 1) - at(row);
        d.dy = at(col + 2) - at(col);
    }
    if (ctx.derivativeScale != 1.0f) {
        d.dx *= static_cast<T>(ctx.derivativeScale);
        d.dy *= static_cast<T>(ctx.derivativeScale);
    }
    return d;
}

} // namespace

QuadDerivatives quadDerivatives(const ResolveContext& ctx, std::uint32_t tri, int x,
                                int y) noexcept {
    return derivativesOf<float>(ctx, tri, x, y, [](int) -> const Vec2* { return nullptr; });
}

PixelSurface resolvePixel(const ResolveContext& ctx, std::uint32_t tri, int x, int y,
                          const QuadDerivatives& d, ResolveTrace* trace) noexcept {
    detail::NormalBatch b;
    const raster::SetupTriangle& tr = ctx.raster->triangles[tri];
    const raster::PixelEval ev = raster::evalPixelT<float>(tr, x, y);
    resolveScalar(ctx, batchMaterial<float>(ctx, ctx.geometry->triangleMaterial[tr.sourceTriangle]),
                  tri, x, y, ev, d, b, 0);
    b.count = 1;
    b.material = b.surface[0].material;
    finishBatch(ctx, b);
    PixelSurface s = b.surface[0];
    s.geoNormal = column3(b.geoNormal, 0);
    s.normal = column3(b.normal, 0);
    if (trace) {
        const raster::SetupTriangle& st = ctx.raster->triangles[tri];
        const Material& m = ctx.scene->materials[s.material];
        const MaterialTextures& tex = ctx.textures->perMaterial[s.material];
        trace->eval = ev;
        trace->triangle = tri;
        trace->sourceTriangle = st.sourceTriangle;
        trace->frontFacing = st.frontFacing;
        if (b.hasNormal[0] != 0.0f && (tex.glitter || tex.wavy)) {
            trace->T = column3(b.frame, 0);
            trace->B = column3(b.frame + 3, 0);
            trace->nGlitter = column3(b.decoded[0], 0);
            trace->nWavy = column3(b.decoded[1], 0);
            trace->nSmall = column3(b.decoded[2], 0);
            trace->nTangent = column3(b.tangentNormal, 0);
            trace->steepness = b.steepness[0];
        }
        auto lod = [&](const Texture* t, float scale, const SamplerDesc& sd, LodInfo& out) {
            if (t) {
                const float inv = 1.0f / scale;
                out = computeLod(*t, sd, s.duvdx * inv, s.duvdy * inv);
            }
        };
        if (b.hasNormal[0] != 0.0f) {
            lod(tex.glitter, m.glitter.map.tile, m.glitter.sampler, trace->glitterLod);
            lod(tex.wavy, m.detail.wavy.tile, m.detail.sampler, trace->wavyLod);
            lod(tex.wavy ? tex.small : nullptr, m.detail.small.tile, m.detail.sampler,
                trace->smallLod);
        }
        lod(tex.albedo, m.uvScale, m.albedoTexture ? m.albedoTexture->sampler : SamplerDesc{},
            trace->albedoLod);
        lod(tex.sparkle, m.sparkleMap.map.tile, m.sparkleMap.sampler, trace->sparkleLod);
    }
    return s;
}

namespace {

template <typename T>
void resolveRectT(const ResolveContext& ctx, const Rect& rect, GBufferT<T>& gb) {
    const raster::VisBuffer& vis = ctx.raster->vis;
    const Geometry& geo = *ctx.geometry;
    const bool coarse = ctx.derivatives == Derivatives::Coarse;
    detail::NormalBatchT<T> b;
    BatchMaterialT<T> bm; // looked up at the first pixel
    // The covered pixel (x, y) of `tri` (material m) into the batch's next slot.
    auto add = [&](std::uint32_t tri, std::uint16_t m, int x, int y, const QuadDerivativesT<T>& d) {
        if (bm.material == nullptr || bm.id != m) {
            bm = batchMaterial<T>(ctx, m);
        }
        const raster::SetupTriangle& st = ctx.raster->triangles[tri];
        resolveScalar<T>(ctx, bm, tri, x, y, raster::evalPixelT<T>(st, x, y), d, b, b.count);
        ++b.count;
    };
    auto flush = [&] {
        if (b.count == 0) {
            return;
        }
        finishBatch(ctx, b);
        storeBatch(gb, b);
        b.count = 0;
    };
    // Walk 2x2 quads (tiles start on even pixels). A quad's pixels go into the batch together
    // (it is flushed between quads), so their derivatives can be taken afterwards from the
    // mapping coordinates the pixels computed themselves: evalPixel's weights are evalWeights'
    // bit for bit, so a position covered by the same triangle needs no helper evaluation, and
    // only the others are evaluated. With coarse derivatives all pixels of a quad covered by
    // one triangle share one pair of differences.
    for (int qy = rect.y0 & ~1; qy < rect.y1; qy += 2) {
        for (int qx = rect.x0 & ~1; qx < rect.x1; qx += 2) {
            std::uint32_t tris[4];
            int slot[4] = {-1, -1, -1, -1};
            std::uint16_t mat = 0;
            bool any = false, mixed = false;
            for (int k = 0; k < 4; ++k) {
                const int x = qx + (k & 1), y = qy + (k >> 1);
                tris[k] = raster::kNoTriangle;
                if (x < rect.x0 || x >= rect.x1 || y < rect.y0 || y >= rect.y1) {
                    continue;
                }
                tris[k] =
                    vis.triangle[static_cast<std::size_t>(y) * static_cast<std::size_t>(vis.width) +
                                 static_cast<std::size_t>(x)];
                if (tris[k] == raster::kNoTriangle) {
                    continue;
                }
                const std::uint16_t m =
                    geo.triangleMaterial[ctx.raster->triangles[tris[k]].sourceTriangle];
                mixed = mixed || (any && m != mat);
                mat = m;
                any = true;
            }
            if (!any) {
                continue;
            }
            if (mixed) {
                // Materials meet inside the quad (rare): pixel by pixel, each with its own
                // helper evaluations.
                for (int k = 0; k < 4; ++k) {
                    if (tris[k] == raster::kNoTriangle) {
                        continue;
                    }
                    const int x = qx + (k & 1), y = qy + (k >> 1);
                    const std::uint16_t m =
                        geo.triangleMaterial[ctx.raster->triangles[tris[k]].sourceTriangle];
                    if (b.count == detail::NormalBatch::kSize || (b.count > 0 && m != b.material)) {
                        flush();
                    }
                    b.material = m;
                    const QuadDerivativesT<T> d =
                        needsDerivatives(ctx, tris[k], gb.layout)
                            ? derivativesOf<T>(ctx, tris[k], x, y,
                                               [](int) -> const Vec2T<T>* { return nullptr; })
                            : QuadDerivativesT<T>{};
                    add(tris[k], m, x, y, d);
                }
                continue;
            }
            if (b.count > 0 && (mat != b.material || b.count > detail::NormalBatch::kSize - 4)) {
                flush();
            }
            b.material = mat;
            for (int k = 0; k < 4; ++k) {
                if (tris[k] != raster::kNoTriangle) {
                    slot[k] = b.count;
                    add(tris[k], mat, qx + (k & 1), qy + (k >> 1), QuadDerivativesT<T>{});
                }
            }
            // Derivatives feed texture lookups and the derivative planes only: a material
            // without textures in a frame that stores no derivatives skips them (zero).
            const int first = slot[0] >= 0 ? 0 : slot[1] >= 0 ? 1 : slot[2] >= 0 ? 2 : 3;
            if (!needsDerivatives(ctx, tris[first], gb.layout)) {
                continue;
            }
            std::uint32_t cachedTri = raster::kNoTriangle;
            QuadDerivativesT<T> cached;
            for (int k = 0; k < 4; ++k) {
                if (slot[k] < 0) {
                    continue;
                }
                const std::uint32_t tri = tris[k];
                if (!coarse || tri != cachedTri) {
                    cached = derivativesOf<T>(
                        ctx, tri, qx + (k & 1), qy + (k >> 1), [&](int p) -> const Vec2T<T>* {
                            return tris[p] == tri ? &b.surface[slot[p]].uv : nullptr;
                        });
                    cachedTri = coarse ? tri : raster::kNoTriangle;
                }
                b.surface[slot[k]].duvdx = cached.dx;
                b.surface[slot[k]].duvdy = cached.dy;
            }
        }
    }
    flush();
    storeConstantPlanes(ctx, rect, gb);
}

} // namespace

void resolveRect(const ResolveContext& ctx, const Rect& rect, GBuffer& gb) {
    resolveRectT(ctx, rect, gb);
}

void resolveRect(const ResolveContext& ctx, const Rect& rect, GBufferT<double>& gb) {
    resolveRectT(ctx, rect, gb);
}

bool needsDerivatives(const ResolveContext& ctx, std::uint32_t tri,
                      const GBufferLayout& layout) noexcept {
    if (layout.uvDerivatives) {
        return true;
    }
    const std::uint32_t src = ctx.raster->triangles[tri].sourceTriangle;
    const MaterialTextures& t = ctx.textures->perMaterial[ctx.geometry->triangleMaterial[src]];
    return t.albedo || t.glitter || t.wavy || t.small || t.sparkle;
}

} // namespace sandref
#endif
