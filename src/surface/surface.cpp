// Geometry-pass "fragment shader": visibility buffer -> G-buffer, with GPU-style 2x2 quads.
//
// For a covered pixel the triangle that won the depth test is evaluated again at the pixel
// centre (the same exact evaluation the rasterizer used, so depth matches bit for bit) and at
// the quad's other pixel centres, which act as helper pixels: the triangle's plane equations
// are simply extrapolated there, as a GPU does. dFdx/dFdy are differences between those
// evaluations: coarse (one pair per quad: top-right minus top-left, bottom-left minus top-left)
// or fine (per row / per column).
#include <cmath>

#include "sandref/core/math.h"
#include "sandref/shading/common.h"
#include "sandref/surface/normals.h"
#include "sandref/surface/surface.h"
#include "sandref/texture/sampler.h"

namespace sandref {

namespace {

template <typename A>
A interp(const std::vector<A>& attr, const std::uint32_t* idx, const Vec3& w) noexcept {
    // Fixed order: ((w0*a0 + w1*a1) + w2*a2), no contraction.
    return (attr[idx[0]] * w.x + attr[idx[1]] * w.y) + attr[idx[2]] * w.z;
}

} // namespace

Vec2 mappingCoordinate(const Geometry& geo, const Material& m, const std::uint32_t* idx,
                       const Vec3& w) noexcept {
    if (m.mapping == Mapping::WorldXZ) {
        const Vec3 p = interp(geo.positions, idx, w);
        return Vec2{p.x, p.z};
    }
    return interp(geo.uvs, idx, w) * m.uvScale;
}

QuadDerivatives quadDerivatives(const ResolveContext& ctx, std::uint32_t tri, int x,
                                int y) noexcept {
    const raster::SetupTriangle& st = ctx.raster->triangles[tri];
    const std::uint32_t* idx = &ctx.geometry->indices[3u * st.sourceTriangle];
    const Material& m = ctx.scene->materials[ctx.geometry->triangleMaterial[st.sourceTriangle]];
    const int qx = x & ~1, qy = y & ~1;
    auto at = [&](int px, int py) {
        return mappingCoordinate(*ctx.geometry, m, idx, raster::evalWeights(st, px, py).weights);
    };
    QuadDerivatives d;
    if (ctx.derivatives == Derivatives::Coarse) {
        const Vec2 tl = at(qx, qy);
        d.dx = at(qx + 1, qy) - tl;
        d.dy = at(qx, qy + 1) - tl;
    } else {
        d.dx = at(qx + 1, y) - at(qx, y);
        d.dy = at(x, qy + 1) - at(x, qy);
    }
    return d;
}

PixelSurface resolvePixel(const ResolveContext& ctx, std::uint32_t tri, int x, int y,
                          const QuadDerivatives& d, ResolveTrace* trace) noexcept {
    const Geometry& geo = *ctx.geometry;
    const raster::SetupTriangle& st = ctx.raster->triangles[tri];
    const std::uint32_t* idx = &geo.indices[3u * st.sourceTriangle];
    const std::uint16_t matId = geo.triangleMaterial[st.sourceTriangle];
    const Material& m = ctx.scene->materials[matId];
    const MaterialTextures& tex = ctx.textures->perMaterial[matId];

    PixelSurface s;
    s.material = matId;
    const raster::PixelEval ev = raster::evalPixel(st, x, y);
    s.depth = ev.depth;
    s.viewDepth = ev.invW > 0.0f ? 1.0f / ev.invW : 0.0f;
    s.uv = mappingCoordinate(geo, m, idx, ev.weights);
    s.duvdx = d.dx;
    s.duvdy = d.dy;

    // Geometric (vertex) normal; back faces of two-sided materials see the flipped normal, as
    // a GPU shader using gl_FrontFacing would.
    const float facing = st.frontFacing ? 1.0f : -1.0f;
    const Vec3 nInterp = interp(geo.normals, idx, ev.weights);
    // Zero (or cancelling) vertex normals leave no direction to shade with. The shading normal
    // is then stored as zero, so the lighting pass applies spec §3 (N zero -> (0, 1, 0)) and
    // counts the pixel in RenderStats::badNormals; there is no frame to perturb either.
    const bool hasNormal = lengthSq(nInterp) > kNormalizeEps<float>;
    Vec3 Ngeo = safeNormalize(nInterp, Vec3{0.0f, 1.0f, 0.0f}) * (hasNormal ? facing : 1.0f);
    s.geoNormal = Ngeo;
    s.normal = hasNormal ? Ngeo : Vec3{0.0f};

    const bool perturb = hasNormal && (tex.glitter || tex.wavy);
    if (perturb) {
        // Tangent frame (spec §8.1). The frame follows the material's mapping: meshUV uses the
        // mesh's UV tangents (interpolated, Gram-Schmidt against N, B = cross(N, T) w); worldXZ,
        // and meshUV on a mesh without a UV frame, use the per-pixel world-planar frame of the
        // front-face normal, negated on back faces.
        const float handed =
            m.mapping == Mapping::MeshUV && !geo.tangents.empty() ? geo.tangents[idx[0]].w : 0.0f;
        Vec3 T, B;
        if (handed != 0.0f) {
            const Vec4 t4 = interp(geo.tangents, idx, ev.weights);
            const Vec3 t = Vec3{t4.x, t4.y, t4.z} * facing;
            T = safeNormalize(t - Ngeo * dot3(Ngeo, t), Vec3{1.0f, 0.0f, 0.0f});
            B = cross3(Ngeo, T) * (handed * facing);
        } else {
            const TangentFrame<float> f = worldPlanarFrame(Ngeo * facing);
            T = f.tangent * facing;
            B = f.bitangent * facing;
        }
        const Vec3 up{0.0f, 0.0f, 1.0f};
        Vec3 nGlitter = up, nWavy = up, nSmall = up;
        auto fetchNormal = [&](const Texture* t, float tile, const SamplerDesc& sd, LodInfo* lod) {
            const float inv = 1.0f / tile;
            // A normal map's alpha is unused: sampleRgb leaves it unfiltered.
            const Vec3 c = sampleRgb(*t, sd, s.uv * inv, s.duvdx * inv, s.duvdy * inv);
            if (lod) {
                *lod = computeLod(*t, sd, s.duvdx * inv, s.duvdy * inv);
            }
            return decodeNormal(c);
        };
        if (tex.glitter) {
            nGlitter = fetchNormal(tex.glitter, m.glitter.map.tile, m.glitter.sampler,
                                   trace ? &trace->glitterLod : nullptr);
        }
        if (tex.wavy) {
            nWavy = fetchNormal(tex.wavy, m.detail.wavy.tile, m.detail.sampler,
                                trace ? &trace->wavyLod : nullptr);
            nSmall = fetchNormal(tex.small, m.detail.small.tile, m.detail.sampler,
                                 trace ? &trace->smallLod : nullptr);
        }
        const float steep = sat(Ngeo.y); // s = dot(N_geo, up), spec §8.3
        const Vec3 nt = composeShadingNormal(
            nSmall, nWavy, nGlitter, steep, m.detail.steepnessPower,
            tex.wavy ? m.detail.strength : 0.0f, tex.glitter ? m.glitter.strength : 0.0f);
        s.normal = applyTangentFrame(nt, T, B, Ngeo);
        if (trace) {
            trace->T = T;
            trace->B = B;
            trace->nGlitter = nGlitter;
            trace->nWavy = nWavy;
            trace->nSmall = nSmall;
            trace->nTangent = nt;
            trace->steepness = steep;
        }
    }

    if (tex.albedo) {
        const float inv = 1.0f / m.uvScale;
        const Vec4 a =
            sample(*tex.albedo, m.albedoTexture->sampler, s.uv * inv, s.duvdx * inv, s.duvdy * inv);
        s.albedo = Vec3{a.x, a.y, a.z};
        if (trace) {
            trace->albedoLod =
                computeLod(*tex.albedo, m.albedoTexture->sampler, s.duvdx * inv, s.duvdy * inv);
        }
    } else {
        s.albedo = m.albedo;
    }
    if (tex.sparkle) {
        const float inv = 1.0f / m.sparkleMap.map.tile;
        s.sparkle =
            sample(*tex.sparkle, m.sparkleMap.sampler, s.uv * inv, s.duvdx * inv, s.duvdy * inv).x;
        if (trace) {
            trace->sparkleLod =
                computeLod(*tex.sparkle, m.sparkleMap.sampler, s.duvdx * inv, s.duvdy * inv);
        }
    }
    s.sand = ctx.needs->shading[matId].sand ? 1.0f : 0.0f;
    s.roughness = m.roughness;
    s.metalness = m.metalness;
    if (trace) {
        trace->eval = ev;
        trace->triangle = tri;
        trace->sourceTriangle = st.sourceTriangle;
        trace->frontFacing = st.frontFacing;
    }
    return s;
}

bool needsDerivatives(const ResolveContext& ctx, std::uint32_t tri, const GBuffer& gb) noexcept {
    if (gb.layout.uvDerivatives) {
        return true;
    }
    const std::uint32_t src = ctx.raster->triangles[tri].sourceTriangle;
    const MaterialTextures& t = ctx.textures->perMaterial[ctx.geometry->triangleMaterial[src]];
    return t.albedo || t.glitter || t.wavy || t.small || t.sparkle;
}

void storePixel(GBuffer& gb, int x, int y, const PixelSurface& s) noexcept {
    const std::size_t i = gb.index(x, y);
    gb.depth[i] = s.depth;
    gb.material[i] = s.material;
    auto put3 = [i](Buffer<float>& v, const Vec3& a) {
        if (!v.empty()) {
            v[3 * i] = a.x;
            v[3 * i + 1] = a.y;
            v[3 * i + 2] = a.z;
        }
    };
    auto put2 = [i](Buffer<float>& v, const Vec2& a) {
        if (!v.empty()) {
            v[2 * i] = a.x;
            v[2 * i + 1] = a.y;
        }
    };
    auto put1 = [i](Buffer<float>& v, float a) {
        if (!v.empty()) {
            v[i] = a;
        }
    };
    put3(gb.normal, s.normal);
    put3(gb.geoNormal, s.geoNormal);
    put3(gb.albedo, s.albedo);
    put1(gb.viewDepth, s.viewDepth);
    put1(gb.roughness, s.roughness);
    put1(gb.metalness, s.metalness);
    put1(gb.sparkle, s.sparkle);
    put2(gb.uv, s.uv);
    put2(gb.duvdx, s.duvdx);
    put2(gb.duvdy, s.duvdy);
}

} // namespace sandref
