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
// vector stage is compiled for every SIMD target.
// resolvePixel is a batch of one, so `sandref probe` and the resolve pass agree bit for bit on
// every target (docs/performance.md, "Resolve (SIMD)").
#include "sandref/surface/surface.h"

#include <algorithm>
#include <bit>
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

#include "sandref/raster/planes-inl.h"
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
    T* const cols[4] = {out[0], out[1], out[2], nullptr};
    detail::lookupBatch(
        tex, sd, tile, true, b, [&](int k) { return b.hasNormal[k] != T(0); }, cols);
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
        const FrameL<D> wp = WorldPlanarFrame(d, MulS(ngeo, facing));
        V3T<D> T = MulS(wp.tangent, facing), B = MulS(wp.bitangent, facing);
        const VT<D> sign = hn::Load(d, b.sign + i);
        const MT<D> mesh = hn::Ne(sign, hn::Zero(d));
        if (!hn::AllFalse(d, mesh)) {
            const FrameL<D> mf = MeshTangentFrame(d, ngeo, Load3(d, b.tx, b.ty, b.tz, i), sign);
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
        const V3T<D> nGlitter = job.glitter ? DecodeNormal(d, Load3(d, b.color[0], i)) : z;
        const V3T<D> nWavy = job.wavy ? DecodeNormal(d, Load3(d, b.color[1], i)) : z;
        const V3T<D> nSmall = job.wavy ? DecodeNormal(d, Load3(d, b.color[2], i)) : z;
        const V3T<D> ngeo = Load3(d, b.geoNormal, i);
        const VT<D> steep = Sat(d, ngeo.y); // s = dot(N_geo, up), spec §8.3
        const V3T<D> nt =
            ComposeShadingNormal(d, nSmall, nWavy, nGlitter, steep, Real(job.steepnessPower),
                                 Real(job.kd), Real(job.kg));
        const V3T<D> world =
            ApplyTangentFrame(d, nt, Load3(d, b.frame, i), Load3(d, b.frame + 3, i), ngeo);
        Store3(d, Select3(has, world, Load3(d, b.normal, i)), b.normal, i);
        Store3(d, nGlitter, b.decoded[0], i);
        Store3(d, nWavy, b.decoded[1], i);
        Store3(d, nSmall, b.decoded[2], i);
        Store3(d, nt, b.tangentNormal, i);
        hn::Store(steep, d, b.steepness + i);
    }
}

// The lanes of a batch's quads (detail::QuadLanesT): each run's triangle is read once into
// the run arrays, then every lane evaluates its triangle's planes at its pixel
// (raster::EvalPlanes, evalPixel's values) and interpolates the source vertices' attributes
// at its weights, (a0 w0 + a1 w1) + a2 w2 per component: the mapping coordinate (mesh UVs then
// times uvScale), the vertex normal and, for the mesh-UV frame, the tangent. A vector's lanes take
// their run's values by a lane permutation.
template <typename T>
void EvalQuadLanesT(const detail::QuadJob& job, detail::QuadLanesT<T>& q) {
    using D = hn::ScalableTag<double>;
    const D dd;
    const hn::Rebind<T, D> dt;
    const hn::Rebind<std::int32_t, D> di;
    using VT = hn::Vec<decltype(dt)>;
    const Geometry& geo = *job.geometry;
    for (int g = 0; g < q.runs; ++g) {
        const raster::SetupTriangle& st = job.triangles[q.runTri[g]];
        q.planes.set(g, st);
        q.facing[g] = st.frontFacing ? T(1) : T(-1);
        const std::uint32_t* idx = &geo.indices[3u * st.sourceTriangle];
        if (job.tangents) {
            q.handed[g] = static_cast<T>(geo.tangents[idx[0]].w);
        }
        for (int k = 0; k < 3; ++k) {
            for (int c = 0; c < 3; ++c) {
                q.normal[k][c][g] = static_cast<T>(geo.normals[idx[k]][c]);
                if (job.tangents) {
                    q.tangent[k][c][g] = static_cast<T>(geo.tangents[idx[k]][c]);
                }
            }
            if (job.worldXZ) {
                q.attr[k][0][g] = static_cast<T>(geo.positions[idx[k]].x);
                q.attr[k][1][g] = static_cast<T>(geo.positions[idx[k]].z);
            } else {
                q.attr[k][0][g] = static_cast<T>(geo.uvs[idx[k]].x);
                q.attr[k][1][g] = static_cast<T>(geo.uvs[idx[k]].y);
            }
        }
    }
    // A vector holds at most two groups (8 double lanes); lane j is in group g0 + j / 4. Its
    // lanes read run s0 = run[g0], and the second group's lanes run s0 + 1 where that group
    // starts a run (step) or s0 again (same).
    static_assert(HWY_MAX_BYTES / sizeof(double) <= 8);
    const auto stepD = raster::HWY_NAMESPACE::EntryPerm(dd, 4);
    const auto stepT = raster::HWY_NAMESPACE::EntryPerm(dt, 4);
    const std::size_t N = hn::Lanes(dd);
    const auto sameD = raster::HWY_NAMESPACE::EntryPerm(dd, N);
    const auto sameT = raster::HWY_NAMESPACE::EntryPerm(dt, N);
    const std::size_t end = 4 * static_cast<std::size_t>(q.groups);
    for (std::size_t i = 0; i < end; i += N) {
        const std::size_t g0 = i / 4;
        const std::size_t s0 = q.run[g0];
        const bool step =
            N > 4 && g0 + 1 < static_cast<std::size_t>(q.groups) && q.run[g0 + 1] != s0;
        const auto permD = step ? stepD : sameD;
        const auto permT = step ? stepT : sameT;
        const auto pl = raster::HWY_NAMESPACE::EvalPlanes(
            dd, q.planes, s0, permD, permT, hn::PromoteTo(dd, hn::Load(di, q.px + i)),
            hn::PromoteTo(dd, hn::Load(di, q.py + i)));
        for (std::size_t c = 0; c < 3; ++c) {
            hn::Store(pl.w[c], dt, q.w[c] + i);
        }
        hn::Store(pl.depth, dt, q.depth + i);
        hn::Store(pl.invW, dt, q.invW + i);
        // The lane's facing and the mesh-UV frame's sign: the handedness (vertex 0's; the mesh
        // marks "no frame" with 0) times the facing, 0 for the world-planar frame (spec §8.1).
        const VT facing = raster::HWY_NAMESPACE::EntryOf(dt, q.facing, s0, permT);
        hn::Store(facing, dt, q.facingLane + i);
        if (job.tangents) {
            const VT handed = raster::HWY_NAMESPACE::EntryOf(dt, q.handed, s0, permT);
            hn::Store(hn::IfThenElseZero(hn::Ne(handed, hn::Zero(dt)), hn::Mul(handed, facing)), dt,
                      q.sign + i);
        } else {
            hn::Store(hn::Zero(dt), dt, q.sign + i);
        }
        const auto persp = hn::Gt(pl.invW, hn::Zero(dt));
        hn::Store(hn::IfThenElseZero(persp, hn::Div(hn::Set(dt, T(1)), pl.invW)), dt,
                  q.viewDepth + i);
        // An attribute of the three source vertices at the lanes' weights.
        const auto interp = [&](const T* a0, const T* a1, const T* a2) {
            const auto at = [&](const T* a) {
                return raster::HWY_NAMESPACE::EntryOf(dt, a, s0, permT);
            };
            return raster::HWY_NAMESPACE::WeightedSum3(at(a0), pl.w[0], at(a1), pl.w[1], at(a2),
                                                       pl.w[2]);
        };
        for (int c = 0; c < 2; ++c) {
            VT m = interp(q.attr[0][c], q.attr[1][c], q.attr[2][c]);
            if (!job.worldXZ) {
                m = hn::Mul(m, hn::Set(dt, static_cast<T>(job.uvScale)));
            }
            hn::Store(m, dt, c == 0 ? q.u + i : q.v + i);
        }
        for (int c = 0; c < 3; ++c) {
            hn::Store(interp(q.normal[0][c], q.normal[1][c], q.normal[2][c]), dt, q.n[c] + i);
            if (job.tangents) {
                hn::Store(interp(q.tangent[0][c], q.tangent[1][c], q.tangent[2][c]), dt,
                          q.t[c] + i);
            }
        }
    }
}

// resolveQuads' copy of the quad lanes into the batch: the lanes that are pixels of the batch
// (QuadLanesT::keep), in lane order, which is the order of the groups and of the positions in
// each, compressed into the batch's columns, then the material's albedo and a zero sparkle
// for every pixel. Only values move, so every target fills the same batch.
template <typename T>
void CopyQuadLanesT(detail::QuadLanesT<T>& q, const detail::CopyJobT<T>& job,
                    detail::NormalBatchT<T>& b) {
    using D = hn::ScalableTag<T>;
    const D d;
    const hn::Rebind<std::int32_t, D> di;
    const hn::RebindToSigned<D> dk;
    using V = hn::Vec<D>;
    const std::size_t N = hn::Lanes(d);
    static_assert(detail::NormalBatchT<T>::kPadded - detail::NormalBatchT<T>::kSize >=
                  HWY_MAX_BYTES / sizeof(float));
    const std::size_t end = 4 * static_cast<std::size_t>(q.groups);
    // The quad derivatives (laneDerivatives' differences) of every lane: where a vector holds
    // whole groups, by lane permutations within each group; else group by group.
    const bool inVectors = N >= 4;
    alignas(64) hn::TFromD<decltype(dk)> perm[4][HWY_MAX_BYTES / sizeof(float)];
    if (inVectors) {
        for (std::size_t j = 0; j < N; ++j) {
            const auto base = static_cast<hn::TFromD<decltype(dk)>>(4 * (j / 4));
            const auto p = static_cast<hn::TFromD<decltype(dk)>>(j % 4);
            const bool coarse = job.coarse;
            perm[0][j] = base + (coarse ? 1 : (p >= 2 ? 3 : 1)); // d/dx: this minus ...
            perm[1][j] = base + (coarse ? 0 : (p >= 2 ? 2 : 0)); // ... this
            perm[2][j] = base + (coarse ? 2 : 2 + (p & 1));      // d/dy: this minus ...
            perm[3][j] = base + (coarse ? 0 : (p & 1));          // ... this
        }
    } else if (job.derivatives) {
        for (int g = 0; g < q.groups; ++g) {
            for (int p = 0; p < 4; ++p) {
                const QuadDerivativesT<T> qd =
                    detail::laneDerivatives(q, g, p, job.coarse, job.scale);
                const int j = 4 * g + p;
                q.dudx[j] = qd.dx.x;
                q.dvdx[j] = qd.dx.y;
                q.dudy[j] = qd.dy.x;
                q.dvdy[j] = qd.dy.y;
            }
        }
    }
    std::size_t k = 0;
    for (std::size_t i = 0; i < end; i += N) {
        const auto m = hn::Ne(hn::Load(d, q.keep + i), hn::Zero(d));
        const auto mi = hn::Ne(hn::Load(di, q.keepI + i), hn::Zero(di));
        const auto put = [&](V v, T* dst) { hn::StoreU(hn::Compress(v, m), d, dst + k); };
        const auto copy = [&](const T* src, T* dst) { put(hn::Load(d, src + i), dst); };
        hn::StoreU(hn::Compress(hn::Load(di, q.px + i), mi), di, b.x + k);
        hn::StoreU(hn::Compress(hn::Load(di, q.py + i), mi), di, b.y + k);
        copy(q.depth, b.depth);
        copy(q.viewDepth, b.viewDepth);
        copy(q.u, b.u);
        copy(q.v, b.v);
        if (!job.derivatives) {
            const V z = hn::Zero(d);
            put(z, b.dudx);
            put(z, b.dvdx);
            put(z, b.dudy);
            put(z, b.dvdy);
        } else if (inVectors) {
            const V u = hn::Load(d, q.u + i), v = hn::Load(d, q.v + i);
            const auto diff = [&](V a, int first) {
                const V r =
                    hn::Sub(hn::TableLookupLanes(a, hn::SetTableIndices(d, perm[first])),
                            hn::TableLookupLanes(a, hn::SetTableIndices(d, perm[first + 1])));
                return job.scale != T(1) ? hn::Mul(r, hn::Set(d, job.scale)) : r;
            };
            put(diff(u, 0), b.dudx);
            put(diff(v, 0), b.dvdx);
            put(diff(u, 2), b.dudy);
            put(diff(v, 2), b.dvdy);
        } else {
            copy(q.dudx, b.dudx);
            copy(q.dvdx, b.dvdx);
            copy(q.dudy, b.dudy);
            copy(q.dvdy, b.dvdy);
        }
        copy(q.n[0], b.nx);
        copy(q.n[1], b.ny);
        copy(q.n[2], b.nz);
        copy(q.facingLane, b.facing);
        copy(q.sign, b.sign);
        if (job.meshFrame) { // the tangent times the facing (read only where the sign is not 0)
            const V f = hn::Load(d, q.facingLane + i);
            put(hn::Mul(hn::Load(d, q.t[0] + i), f), b.tx);
            put(hn::Mul(hn::Load(d, q.t[1] + i), f), b.ty);
            put(hn::Mul(hn::Load(d, q.t[2] + i), f), b.tz);
        }
        k += hn::CountTrue(d, m);
    }
    b.count = static_cast<int>(k);
    for (int c = 0; c < 3; ++c) {
        std::fill(b.albedo[c], b.albedo[c] + k, job.albedo[c]);
    }
    std::fill(b.sparkle, b.sparkle + k, T(0));
}

// storeBatch for float: every run of Lanes pixels that is Lanes / 4 whole quads side by side
// (the batch's order: top-left, top-right, bottom-left, bottom-right of each quad) is written
// as two row segments per plane, the lanes permuted into rows and interleaved as the plane
// stores them; every other pixel through detail::storePixel. The same values reach the same
// places either way.
void StoreBatchLanes(GBuffer& gb, const detail::NormalBatch& b) {
    int k = 0;
#if HWY_TARGET != HWY_SCALAR
    const hn::ScalableTag<float> d;
    const hn::RebindToSigned<decltype(d)> di;
    const hn::Half<decltype(d)> dh;
    const std::size_t N = hn::Lanes(d);
    alignas(64) std::int32_t patX[HWY_MAX_BYTES / 4], patY[HWY_MAX_BYTES / 4];
    alignas(64) std::int32_t perm[HWY_MAX_BYTES / 4];
    for (std::size_t j = 0; j < N; ++j) {
        patX[j] = static_cast<std::int32_t>(2 * (j / 4) + (j & 1));
        patY[j] = static_cast<std::int32_t>((j >> 1) & 1);
        const std::size_t r = j % (N / 2); // position along the row segment
        perm[j] = static_cast<std::int32_t>(4 * (r / 2) + (r & 1) + (j < N / 2 ? 0 : 2));
    }
    const auto rows = hn::SetTableIndices(d, perm);
    const auto px = hn::Load(di, patX), py = hn::Load(di, patY);
    const std::size_t half = N / 2;
    while (k + static_cast<int>(N) <= b.count) {
        const std::size_t kk = static_cast<std::size_t>(k);
        const auto ex = hn::Add(hn::Set(di, b.x[kk]), px);
        const auto ey = hn::Add(hn::Set(di, b.y[kk]), py);
        if (!hn::AllTrue(di, hn::And(hn::Eq(hn::LoadU(di, b.x + kk), ex),
                                     hn::Eq(hn::LoadU(di, b.y + kk), ey)))) {
            detail::storePixel(gb, b, k++);
            continue;
        }
        const std::size_t top = gb.index(b.x[kk], b.y[kk]);
        const std::size_t bottom = gb.index(b.x[kk], b.y[kk] + 1);
        const auto row = [&](const float* c) {
            return hn::TableLookupLanes(hn::LoadU(d, c + kk), rows);
        };
        const auto plane1 = [&](Buffer<float>& v, const float* c) {
            if (!v.empty()) {
                const auto r = row(c);
                hn::StoreU(hn::LowerHalf(dh, r), dh, v.data() + top);
                hn::StoreU(hn::UpperHalf(dh, r), dh, v.data() + bottom);
            }
        };
        const auto plane2 = [&](Buffer<float>& v, const float* c0, const float* c1) {
            if (!v.empty()) {
                const auto r0 = row(c0), r1 = row(c1);
                hn::StoreInterleaved2(hn::LowerHalf(dh, r0), hn::LowerHalf(dh, r1), dh,
                                      v.data() + 2 * top);
                hn::StoreInterleaved2(hn::UpperHalf(dh, r0), hn::UpperHalf(dh, r1), dh,
                                      v.data() + 2 * bottom);
            }
        };
        const auto plane3 = [&](Buffer<float>& v, const float(*c)[detail::NormalBatch::kSize]) {
            if (!v.empty()) {
                const auto r0 = row(c[0]), r1 = row(c[1]), r2 = row(c[2]);
                hn::StoreInterleaved3(hn::LowerHalf(dh, r0), hn::LowerHalf(dh, r1),
                                      hn::LowerHalf(dh, r2), dh, v.data() + 3 * top);
                hn::StoreInterleaved3(hn::UpperHalf(dh, r0), hn::UpperHalf(dh, r1),
                                      hn::UpperHalf(dh, r2), dh, v.data() + 3 * bottom);
            }
        };
        plane1(gb.depth, b.depth);
        std::fill_n(gb.material.data() + top, half, b.material);
        std::fill_n(gb.material.data() + bottom, half, b.material);
        plane3(gb.normal, b.normal);
        plane3(gb.geoNormal, b.geoNormal);
        plane3(gb.albedo, b.albedo);
        plane1(gb.viewDepth, b.viewDepth);
        plane1(gb.sparkle, b.sparkle);
        plane2(gb.uv, b.u, b.v);
        plane2(gb.duvdx, b.dudx, b.dvdx);
        plane2(gb.duvdy, b.dudy, b.dvdy);
        k += static_cast<int>(N);
    }
#endif
    for (; k < b.count; ++k) {
        detail::storePixel(gb, b, k);
    }
}

} // namespace

void ResolveNormals(const detail::NormalJob& job, detail::NormalBatch& b) {
    ResolveNormalsT(job, b);
}
void ResolveNormalsDouble(const detail::NormalJob& job, detail::NormalBatchT<double>& b) {
    ResolveNormalsT(job, b);
}
void EvalQuadLanes(const detail::QuadJob& job, detail::QuadLanesT<float>& q) {
    EvalQuadLanesT(job, q);
}
void EvalQuadLanesDouble(const detail::QuadJob& job, detail::QuadLanesT<double>& q) {
    EvalQuadLanesT(job, q);
}
void CopyQuadLanes(detail::QuadLanesT<float>& q, const detail::CopyJobT<float>& job,
                   detail::NormalBatch& b) {
    CopyQuadLanesT(q, job, b);
}
void CopyQuadLanesDouble(detail::QuadLanesT<double>& q, const detail::CopyJobT<double>& job,
                         detail::NormalBatchT<double>& b) {
    CopyQuadLanesT(q, job, b);
}
void StoreBatch(GBuffer& gb, const detail::NormalBatch& b) {
    StoreBatchLanes(gb, b);
}

} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sandref {

HWY_EXPORT(ResolveNormals);
HWY_EXPORT(ResolveNormalsDouble);
HWY_EXPORT(EvalQuadLanes);
HWY_EXPORT(EvalQuadLanesDouble);
HWY_EXPORT(CopyQuadLanes);
HWY_EXPORT(CopyQuadLanesDouble);
HWY_EXPORT(StoreBatch);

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
    if constexpr (std::is_same_v<T, float>) {
        HWY_DYNAMIC_DISPATCH(EvalQuadLanes)(job, q);
    } else {
        HWY_DYNAMIC_DISPATCH(EvalQuadLanesDouble)(job, q);
    }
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
    if constexpr (std::is_same_v<T, float>) {
        HWY_DYNAMIC_DISPATCH(CopyQuadLanes)(q, job, b);
    } else {
        HWY_DYNAMIC_DISPATCH(CopyQuadLanesDouble)(q, job, b);
    }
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
    if constexpr (std::is_same_v<T, float>) {
        HWY_DYNAMIC_DISPATCH(ResolveNormals)(normalJob(ctx, b.material), b);
    } else {
        HWY_DYNAMIC_DISPATCH(ResolveNormalsDouble)(normalJob(ctx, b.material), b);
    }
}

// Writes the batch's pixels into the G-buffer planes that are allocated: through the vector
// stores for float (StoreBatch), pixel by pixel for the double pipeline.
template <typename T>
void storeBatch(GBufferT<T>& gb, const detail::NormalBatchT<T>& b) noexcept {
    if constexpr (std::is_same_v<T, float>) {
        HWY_DYNAMIC_DISPATCH(StoreBatch)(gb, b);
    } else {
        for (int k = 0; k < b.count; ++k) {
            detail::storePixel(gb, b, k);
        }
    }
    // roughness, metalness, materialId and sandMask: storeConstantPlanes, once per rect.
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
#endif
