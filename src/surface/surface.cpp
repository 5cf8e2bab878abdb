// Geometry-pass "fragment shader": visibility buffer -> G-buffer, with GPU-style 2x2 quads.
//
// For a covered pixel the triangle that won the depth test is evaluated again at the pixel
// centre (the same exact evaluation the rasterizer used, so depth matches bit for bit) and at
// the quad's other pixel centres, which act as helper pixels: the triangle's plane equations
// are simply extrapolated there, as a GPU does. dFdx/dFdy are differences between those
// evaluations: coarse (one pair per quad: top-right minus top-left, bottom-left minus top-left)
// or fine (per row / per column).
//
// The work runs over batches of pixels of one material (resolve_batch.h), in stages: the quad
// lanes (every quad with a pixel of the batch, once per triangle in it, four lanes each: the
// plane evaluation, the mapping coordinate and the vertex normal on SIMD lanes; the quad
// derivatives are differences between a group's lanes), the batch's texture lookups
// (texture/sampler.h, a SIMD lane per lookup), and a vector stage that runs the normal
// pipeline of spec §8 (surface/normals-inl.h) on full vectors of pixels, with the normal-map
// lookups between its two halves. The lanes that are pixels reach the batch's columns by a
// vector compress, and runs of whole quads reach the G-buffer by vector row stores. Each
// vector stage is compiled for every SIMD target (surface_lanes.cpp); this file holds the rest.
// resolvePixel is a batch of one, so `sandref probe` and the resolve pass agree bit for bit on
// every target (docs/performance.md, "Resolve (SIMD)").
#include "sandref/surface/surface.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "resolve_batch.h"
#include "sandref/core/math.h"
#include "sandref/shading/common.h"
#include "sandref/texture/sampler.h"

namespace sandref {

namespace {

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

// The material of set-up triangle `tri` (its source triangle's).
std::uint16_t materialOf(const ResolveContext& ctx, std::uint32_t tri) noexcept {
    return ctx.geometry->triangleMaterial[ctx.raster->triangles[tri].sourceTriangle];
}

// What the resolve reads of a batch's material, looked up once per batch.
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

// Quad derivatives of position p of group g (detail::laneDerivatives) as ctx asks for them.
template <typename T>
QuadDerivativesT<T> laneDerivatives(const ResolveContext& ctx, const detail::QuadLanesT<T>& q,
                                    int g, int p) noexcept {
    return detail::laneDerivatives(q, g, p, ctx.derivatives == Derivatives::Coarse,
                                   static_cast<T>(ctx.derivativeScale));
}

// The quad lanes of material bm's job.
template <typename T>
void evalQuadLanes(const ResolveContext& ctx, const BatchMaterialT<T>& bm,
                   detail::QuadLanesT<T>& q) noexcept {
    const detail::QuadJob job{ctx.raster->triangles.data(), ctx.geometry,
                              bm.material->mapping == Mapping::WorldXZ, bm.material->uvScale,
                              bm.meshFrame};
    detail::evalQuadLanes(job, q);
}

// Everything but the normal pipeline for the pixels of q's groups (material bm), into the
// batch's columns in group order: the lanes, then per lane whether it is a pixel, its facing,
// its quad derivatives (only where `derivatives`, else zero) and the mesh-UV frame's sign, then
// the vector copy of the pixels' lanes (CopyQuadLanes).
template <typename T>
void resolveQuads(const ResolveContext& ctx, const BatchMaterialT<T>& bm, bool derivatives,
                  detail::QuadLanesT<T>& q, detail::NormalBatchT<T>& b) noexcept {
    evalQuadLanes(ctx, bm, q);
    b.material = bm.id;
    // The lanes past the last group in its vector are not pixels (QuadLanesT::add marks the
    // others).
    const int end = 4 * q.groups;
    for (int j = end; j < std::min(end + 16, detail::QuadLanesT<T>::kMaxLanes); ++j) {
        q.keep[j] = T(0);
        q.keepI[j] = 0;
    }
    const detail::CopyJobT<T> job{bm.meshFrame, derivatives, ctx.derivatives == Derivatives::Coarse,
                                  static_cast<T>(ctx.derivativeScale), bm.albedo};
    detail::copyQuadLanes(q, job, b);
}

// The one group of pixel (x, y) of triangle `tri`: its quad, the pixel alone marked.
template <typename T>
void pixelGroup(std::uint32_t tri, int x, int y, detail::QuadLanesT<T>& q) noexcept {
    q.clear();
    q.add(tri, x & ~1, y & ~1, static_cast<std::uint8_t>(1u << ((x & 1) + 2 * (y & 1))));
}

// The albedo and sparkle lookups and the vector stage. The normals stay in the batch's columns
// (geoNormal, normal); the surfaces' normal fields are not set.
template <typename T>
void finishBatch(const ResolveContext& ctx, detail::NormalBatchT<T>& b) noexcept {
    const Material& m = ctx.scene->materials[b.material];
    const MaterialTextures& tex = ctx.textures->perMaterial[b.material];
    const auto all = [](int) { return true; };
    if (tex.albedo) {
        T* const cols[4] = {b.albedo[0], b.albedo[1], b.albedo[2], nullptr};
        detail::lookupBatch(*tex.albedo, m.albedoTexture->sampler, m.uvScale, true, b, all, cols);
    }
    if (tex.sparkle) {
        T* const cols[4] = {b.sparkle, nullptr, nullptr, nullptr};
        detail::lookupBatch(*tex.sparkle, m.sparkleMap.sampler, m.sparkleMap.map.tile, true, b, all,
                            cols);
    }
    detail::resolveNormals(normalJob(ctx, b.material), b);
}

// Writes the batch's pixels into the G-buffer planes that are allocated: through the vector
// stores for float (StoreBatch), pixel by pixel for the double pipeline. roughness, metalness,
// materialId and sandMask: storeConstantPlanes, once per rect.
void storeBatch(GBuffer& gb, const detail::NormalBatch& b) noexcept {
    detail::storeBatchLanes(gb, b);
}
void storeBatch(GBufferT<double>& gb, const detail::NormalBatchT<double>& b) noexcept {
    for (int k = 0; k < b.count; ++k) {
        detail::storePixel(gb, b, k);
    }
}

// The planes that hold a constant of the pixel's material (roughness, metalness, materialId,
// sandMask: the values resolveQuads gives the surface, BatchMaterialT's), written for every
// pixel of `rect` from the material plane after the batches, run by run (pixels of one
// material side by side in a row) while the rect is in the cache; pixels nothing covers get
// the planes' nothing-drawn values, as fillRect. Cheaper than a scattered store per pixel and
// plane in storeBatch (docs/performance.md, "Resolve (SIMD)"). Which planes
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

QuadDerivatives quadDerivatives(const ResolveContext& ctx, std::uint32_t tri, int x,
                                int y) noexcept {
    detail::QuadLanesT<float> q;
    pixelGroup(tri, x, y, q);
    evalQuadLanes(ctx, batchMaterial<float>(ctx, materialOf(ctx, tri)), q);
    return laneDerivatives(ctx, q, 0, (x & 1) + 2 * (y & 1));
}

PixelSurface resolvePixel(const ResolveContext& ctx, std::uint32_t tri, int x, int y,
                          const QuadDerivatives& d, ResolveTrace* trace) noexcept {
    detail::NormalBatch b;
    detail::QuadLanesT<float> q;
    pixelGroup(tri, x, y, q);
    const BatchMaterialT<float> bm = batchMaterial<float>(ctx, materialOf(ctx, tri));
    resolveQuads(ctx, bm, false, q, b);
    b.dudx[0] = d.dx.x;
    b.dvdx[0] = d.dx.y;
    b.dudy[0] = d.dy.x;
    b.dvdy[0] = d.dy.y;
    finishBatch(ctx, b);
    PixelSurface s;
    s.material = bm.id;
    s.depth = b.depth[0];
    s.viewDepth = b.viewDepth[0];
    s.uv = Vec2(b.u[0], b.v[0]);
    s.duvdx = d.dx;
    s.duvdy = d.dy;
    s.geoNormal = column3(b.geoNormal, 0);
    s.normal = column3(b.normal, 0);
    s.albedo = column3(b.albedo, 0);
    s.sand = bm.sand;
    s.roughness = bm.roughness;
    s.metalness = bm.metalness;
    s.sparkle = b.sparkle[0];
    if (trace) {
        const raster::SetupTriangle& st = ctx.raster->triangles[tri];
        const Material& m = ctx.scene->materials[s.material];
        const MaterialTextures& tex = ctx.textures->perMaterial[s.material];
        const int j = (x & 1) + 2 * (y & 1);
        trace->eval.weights = Vec3(q.w[0][j], q.w[1][j], q.w[2][j]);
        trace->eval.depth = q.depth[j];
        trace->eval.invW = q.invW[j];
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
    detail::NormalBatchT<T> b;
    detail::QuadLanesT<T> q;
    BatchMaterialT<T> bm; // the batch's material, looked up when it changes
    auto flush = [&] {
        if (q.groups == 0) {
            return;
        }
        // Derivatives feed texture lookups and the derivative planes only: a material
        // without textures in a frame that stores no derivatives skips them (zero).
        resolveQuads(ctx, bm, needsDerivatives(ctx, q.runTri[0], gb.layout), q, b);
        finishBatch(ctx, b);
        storeBatch(gb, b);
        q.clear();
    };
    // Group (triangle, quad at qx, qy, positions `mask`) into the batch, which is flushed first
    // when the material changes or the pixels would not fit. The material of the last triangle
    // looked up is kept: consecutive groups are mostly one triangle's.
    std::uint32_t lastTri = raster::kNoTriangle;
    std::uint16_t lastMat = 0;
    const auto group = [&](std::uint32_t tri, int qx, int qy, unsigned mask) {
        if (tri != lastTri) {
            lastTri = tri;
            lastMat = materialOf(ctx, tri);
        }
        const std::uint16_t m = lastMat;
        if (q.groups > 0 &&
            (m != bm.id || q.pixels + std::popcount(mask) > detail::NormalBatch::kSize)) {
            flush();
        }
        if (bm.material == nullptr || bm.id != m) {
            bm = batchMaterial<T>(ctx, m);
        }
        q.add(tri, qx, qy, static_cast<std::uint8_t>(mask));
    };
    const auto visAt = [&](int x, int y) {
        return vis.triangle[static_cast<std::size_t>(y) * static_cast<std::size_t>(vis.width) +
                            static_cast<std::size_t>(x)];
    };
    // Walk 2x2 quads (tiles start on even pixels). Each triangle with a pixel in the quad
    // makes one group of four lanes (detail::QuadLanesT), so the quad derivatives are
    // differences between lanes of one triangle's planes, as on a GPU. A batch holds groups of
    // one material and at most NormalBatch::kSize pixels.
    for (int qy = rect.y0 & ~1; qy < rect.y1; qy += 2) {
        const bool bothRows = qy >= rect.y0 && qy + 1 < rect.y1;
        for (int qx = rect.x0 & ~1; qx < rect.x1; qx += 2) {
            std::uint32_t tris[4];
            if (bothRows && qx >= rect.x0 && qx + 1 < rect.x1) {
                tris[0] = visAt(qx, qy);
                tris[1] = visAt(qx + 1, qy);
                tris[2] = visAt(qx, qy + 1);
                tris[3] = visAt(qx + 1, qy + 1);
                // One triangle covers the whole quad (most quads): one group of four pixels.
                if (tris[0] == tris[1] && tris[0] == tris[2] && tris[0] == tris[3]) {
                    if (tris[0] != raster::kNoTriangle) {
                        group(tris[0], qx, qy, 0xFu);
                    }
                    continue;
                }
            } else {
                for (int k = 0; k < 4; ++k) {
                    const int x = qx + (k & 1), y = qy + (k >> 1);
                    tris[k] = x < rect.x0 || x >= rect.x1 || y < rect.y0 || y >= rect.y1
                                  ? raster::kNoTriangle
                                  : visAt(x, y);
                }
            }
            for (int k = 0; k < 4; ++k) {
                const std::uint32_t tri = tris[k];
                unsigned mask = 0; // the quad's positions this triangle covers
                for (int p = 0; p < 4; ++p) {
                    mask |= tris[p] == tri ? 1u << p : 0u;
                }
                if (tri != raster::kNoTriangle && (mask & ((1u << k) - 1)) == 0) {
                    group(tri, qx, qy, mask); // the first position of a triangle makes its group
                }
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
    const MaterialTextures& t = ctx.textures->perMaterial[materialOf(ctx, tri)];
    return t.albedo || t.glitter || t.wavy || t.small || t.sparkle;
}

} // namespace sandref
