// The resolve's vector stages (surface.cpp describes the whole resolve), compiled for every SIMD
// target: the quad lanes (EvalQuadLanes), their copy into a batch's columns (CopyQuadLanes), the
// normal pipeline of spec §8 on full vectors of pixels (ResolveNormals) and the float G-buffer's
// row stores (StoreBatch). Each runs at both precisions but the store, which only the float
// pipeline vectorises; resolve_batch.h declares the calls that dispatch them.
#include <algorithm>
#include <bit>
#include <cmath>

#include "resolve_batch.h"
#include "sandref/core/dispatch.h"
#include "sandref/core/math.h"
#include "sandref/shading/common.h"
#include "sandref/texture/sampler.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/surface/surface_lanes.cpp"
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
void ResolveNormals(const detail::NormalJob& job, detail::NormalBatchT<Real>& b) {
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
void EvalQuadLanes(const detail::QuadJob& job, detail::QuadLanesT<T>& q) {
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
void CopyQuadLanes(detail::QuadLanesT<T>& q, const detail::CopyJobT<T>& job,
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

// The stages that run at both precisions (core/dispatch.h), and the float pipeline's store.
SANDREF_PRECISION_KERNELS(ResolveNormals);
SANDREF_PRECISION_KERNELS(EvalQuadLanes);
SANDREF_PRECISION_KERNELS(CopyQuadLanes);
void StoreBatch(GBuffer& gb, const detail::NormalBatch& b) {
    StoreBatchLanes(gb, b);
}

} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sandref {

SANDREF_EXPORT_BY_PRECISION(ResolveNormals);
SANDREF_EXPORT_BY_PRECISION(EvalQuadLanes);
SANDREF_EXPORT_BY_PRECISION(CopyQuadLanes);
HWY_EXPORT(StoreBatch);

namespace detail {

template <typename T>
void evalQuadLanes(const QuadJob& job, QuadLanesT<T>& q) noexcept {
    SANDREF_DISPATCH_BY_PRECISION(T, EvalQuadLanes)(job, q);
}
template <typename T>
void copyQuadLanes(QuadLanesT<T>& q, const CopyJobT<T>& job, NormalBatchT<T>& b) noexcept {
    SANDREF_DISPATCH_BY_PRECISION(T, CopyQuadLanes)(q, job, b);
}
template <typename T>
void resolveNormals(const NormalJob& job, NormalBatchT<T>& b) noexcept {
    SANDREF_DISPATCH_BY_PRECISION(T, ResolveNormals)(job, b);
}
void storeBatchLanes(GBuffer& gb, const NormalBatch& b) noexcept {
    HWY_DYNAMIC_DISPATCH(StoreBatch)(gb, b);
}

template void evalQuadLanes(const QuadJob&, QuadLanesT<float>&) noexcept;
template void evalQuadLanes(const QuadJob&, QuadLanesT<double>&) noexcept;
template void copyQuadLanes(QuadLanesT<float>&, const CopyJobT<float>&,
                            NormalBatchT<float>&) noexcept;
template void copyQuadLanes(QuadLanesT<double>&, const CopyJobT<double>&,
                            NormalBatchT<double>&) noexcept;
template void resolveNormals(const NormalJob&, NormalBatchT<float>&) noexcept;
template void resolveNormals(const NormalJob&, NormalBatchT<double>&) noexcept;

} // namespace detail
} // namespace sandref
#endif // HWY_ONCE
