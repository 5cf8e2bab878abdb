// Stage 1 of the rasterizer: every vertex classified, divided and snapped on lanes once, the
// triangles triaged on lanes, then set up in chunks of source triangles in parallel (clipping
// and the records: setup_clip.cpp) and concatenated in order (docs/rasterizer.md).
#include <algorithm>
#include <cstddef>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "raster_internal.h"
#include "sandref/core/parallel.h"
#include "setup_internal.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/raster/setup.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep

#include <hwy/highway.h>

// The vertex stage on lanes, compiled for every SIMD target.
HWY_BEFORE_NAMESPACE();
namespace sandref::raster::detail {
namespace HWY_NAMESPACE {
namespace {
namespace hn = hwy::HWY_NAMESPACE;

// std::clamp(v, lo, hi) per lane (v < lo ? lo : hi < v ? hi : v).
template <class V>
HWY_INLINE V ClampStd(V v, V lo, V hi) {
    return hn::IfThenElse(hn::Lt(v, lo), lo, hn::IfThenElse(hn::Lt(hi, v), hi, v));
}

// snap() per lane: clamp, scale to 24.8, round half away from zero. Trunc is the int64
// truncation of the scalar form (|v| < 2^24, an integer double either way) and the remainder
// and the step of one are exact, so the lanes hold snap's integers (as doubles).
template <class D, class V = hn::Vec<D>>
HWY_INLINE V Snap(D d, V windowCoord, double size, double limit) {
    const V c = ClampStd(windowCoord, hn::Set(d, -limit), hn::Set(d, size + limit));
    const V v = hn::Mul(c, hn::Set(d, static_cast<double>(kSubpixelScale)));
    const V r = hn::Trunc(v);
    const V rem = hn::Sub(v, r);
    const V one = hn::Set(d, 1.0);
    const V step = hn::IfThenElse(hn::Ge(rem, hn::Set(d, 0.5)), one,
                                  hn::IfThenElseZero(hn::Le(rem, hn::Set(d, -0.5)), hn::Neg(one)));
    return hn::Add(r, step);
}

// The per-vertex record of vertices [begin, end) of `clip` (see VertexInfo): finiteness, the
// view-volume outcode, whether a near/far or guard-band plane needs clipping, and for the
// others the divide, viewport transform and snap of project(), every operation the scalar
// formula's in its order. The lanes are doubles: the float position widens exactly, so the
// outcode's comparisons are the float ones, and the integer and float results are narrowed
// at the end (exact for the integers, the float rounding of project's casts). A vertex that is
// not finite, needs clipping or has w <= 0 keeps VertexInfo's default screen values.
void ClassifyVertices(const Vec4* clip, std::size_t begin, std::size_t end, const GuardScale& g,
                      const Viewport& vp, VertexInfo* out, std::uint32_t* codes) {
    const hn::CappedTag<double, 8> d;
    const hn::Rebind<float, decltype(d)> df;
    const hn::Rebind<std::int32_t, decltype(d)> di;
    using V = hn::Vec<decltype(d)>;
    using VF = hn::Vec<decltype(df)>;
    const std::size_t N = hn::Lanes(d);
    alignas(64) float tail[4 * 8];
    alignas(64) std::int32_t sx[8], sy[8], view[8], flags[8];
    alignas(64) float fx[8], fy[8], z[8], invW[8];
    const V zero = hn::Zero(d), half = hn::Set(d, 0.5), one = hn::Set(d, 1.0);
    const V gx = hn::Set(d, g.gx), gy = hn::Set(d, g.gy);
    const V width = hn::Set(d, vp.width), height = hn::Set(d, vp.height);
    const auto bit = [&](auto m, double b) { return hn::IfThenElseZero(m, hn::Set(d, b)); };
    const auto toInt = [&](V v, std::int32_t* dst) { hn::Store(hn::DemoteTo(di, v), di, dst); };
    const auto toFloat = [&](V v, float* dst) { hn::Store(hn::DemoteTo(df, v), df, dst); };
    for (std::size_t i = begin; i < end; i += N) {
        const std::size_t n = std::min(N, end - i);
        const float* src = &clip[i].x;
        if (n < N) { // the last vertices, padded with a harmless one
            for (std::size_t k = 0; k < N; ++k) {
                const Vec4 p = k < n ? clip[i + k] : Vec4(0.0f, 0.0f, 0.0f, 1.0f);
                tail[4 * k] = p.x;
                tail[4 * k + 1] = p.y;
                tail[4 * k + 2] = p.z;
                tail[4 * k + 3] = p.w;
            }
            src = tail;
        }
        VF qx, qy, qz, qw;
        hn::LoadInterleaved4(df, src, qx, qy, qz, qw);
        const V x = hn::PromoteTo(d, qx), y = hn::PromoteTo(d, qy);
        const V zc = hn::PromoteTo(d, qz), w = hn::PromoteTo(d, qw);
        const auto finite = hn::And(hn::And(hn::IsFinite(x), hn::IsFinite(y)),
                                    hn::And(hn::IsFinite(zc), hn::IsFinite(w)));
        // viewOutcode
        const V nw = hn::Neg(w);
        V code = hn::Add(hn::Add(bit(hn::Lt(x, nw), 1.0), bit(hn::Gt(x, w), 2.0)),
                         hn::Add(bit(hn::Lt(y, nw), 4.0), bit(hn::Gt(y, w), 8.0)));
        code = hn::Add(code, hn::Add(bit(hn::Lt(zc, nw), 16.0), bit(hn::Gt(zc, w), 32.0)));
        // planeDistance(p, plane, g) < 0 for some plane
        const V gxw = hn::Mul(gx, w), gyw = hn::Mul(gy, w);
        const auto outside =
            hn::Or(hn::Or(hn::Or(hn::Lt(hn::Add(zc, w), zero), hn::Lt(hn::Sub(w, zc), zero)),
                          hn::Or(hn::Lt(hn::Add(x, gxw), zero), hn::Lt(hn::Sub(gxw, x), zero))),
                   hn::Or(hn::Lt(hn::Add(y, gyw), zero), hn::Lt(hn::Sub(gyw, y), zero)));
        const auto valid = hn::AndNot(outside, hn::And(finite, hn::Gt(w, zero)));
        // project() on the valid lanes (the others compute on a harmless (0, 0, 0, 1))
        const V rw = hn::Div(one, hn::IfThenElse(valid, w, one));
        const V xn = hn::Mul(hn::IfThenElseZero(valid, x), rw);
        const V yn = hn::Mul(hn::IfThenElseZero(valid, y), rw);
        const V zn = hn::Mul(hn::IfThenElseZero(valid, zc), rw);
        const V wx = hn::Mul(hn::Add(hn::Mul(xn, half), half), width);
        const V wy = hn::Mul(hn::Sub(half, hn::Mul(yn, half)), height);
        const V depth = ClampStd(hn::Add(hn::Mul(zn, half), half), zero, one);
        toInt(hn::IfThenElseZero(valid, Snap(d, wx, vp.width, vp.limit)), sx);
        toInt(hn::IfThenElseZero(valid, Snap(d, wy, vp.height, vp.limit)), sy);
        toFloat(hn::IfThenElseZero(valid, wx), fx);
        toFloat(hn::IfThenElseZero(valid, wy), fy);
        toFloat(hn::IfThenElseZero(valid, depth), z);
        toFloat(hn::IfThenElseZero(valid, rw), invW);
        toInt(hn::IfThenElseZero(finite, code), view);
        toInt(
            hn::Add(hn::Add(bit(finite, 1.0), bit(hn::And(finite, outside), 2.0)), bit(valid, 4.0)),
            flags);
        for (std::size_t k = 0; k < n; ++k) {
            VertexInfo& v = out[i + k];
            v.screen.x = sx[k];
            v.screen.y = sy[k];
            v.screen.fx = fx[k];
            v.screen.fy = fy[k];
            v.screen.z = z[k];
            v.screen.invW = invW[k];
            v.screen.valid = (flags[k] & 4) != 0;
            v.view = static_cast<unsigned>(view[k]);
            v.finite = (flags[k] & 1) != 0;
            v.needsClip = (flags[k] & 2) != 0;
            codes[i + k] = vertexCode(v);
        }
    }
}

// The triage of triangles [0, count) of `indices` (three per triangle) from their vertices'
// codes: kDropped where a vertex is not finite, else kOutside where all three lie beyond one
// plane of the view volume (setupOne's first two tests, in its order), else kSetUp.
void TriageTriangles(const std::uint32_t* indices, std::size_t count, const std::uint32_t* codes,
                     std::uint8_t* verdict) {
    const hn::ScalableTag<std::uint32_t> du;
    const hn::RebindToSigned<decltype(du)> di;
    using VU = hn::Vec<decltype(du)>;
    const std::size_t N = hn::Lanes(du);
    alignas(64) std::uint32_t tail[3 * (HWY_MAX_BYTES / 4)];
    alignas(64) std::uint32_t v[HWY_MAX_BYTES / 4];
    const VU nonFinite = hn::Set(du, kCodeNonFinite), view = hn::Set(du, kCodeView);
    for (std::size_t i = 0; i < count; i += N) {
        const std::size_t n = std::min(N, count - i);
        const std::uint32_t* src = indices + 3 * i;
        if (n < N) { // the last triangles, padded with vertex 0 (its verdict is not stored)
            std::fill(tail, tail + 3 * N, 0u);
            std::copy(src, src + 3 * n, tail);
            src = tail;
        }
        VU i0, i1, i2;
        hn::LoadInterleaved3(du, src, i0, i1, i2);
        const auto gather = [&](VU idx) {
            return hn::GatherIndex(du, codes, hn::BitCast(di, idx));
        };
        const VU c0 = gather(i0), c1 = gather(i1), c2 = gather(i2);
        const auto dropped = hn::Ne(hn::And(hn::Or(hn::Or(c0, c1), c2), nonFinite), hn::Zero(du));
        const auto outside = hn::Ne(hn::And(hn::And(hn::And(c0, c1), c2), view), hn::Zero(du));
        const VU r = hn::IfThenElse(dropped, hn::Set(du, kDropped),
                                    hn::IfThenElseZero(outside, hn::Set(du, kOutside)));
        hn::Store(r, du, v);
        for (std::size_t k = 0; k < n; ++k) {
            verdict[i + k] = static_cast<std::uint8_t>(v[k]);
        }
    }
}

} // namespace
// NOLINTNEXTLINE(misc-use-internal-linkage): exported through HWY_EXPORT
void ClassifyVerticesLanes(const Vec4* clip, std::size_t begin, std::size_t end,
                           const GuardScale& g, const Viewport& vp, VertexInfo* out,
                           std::uint32_t* codes) {
    ClassifyVertices(clip, begin, end, g, vp, out, codes);
}

// NOLINTNEXTLINE(misc-use-internal-linkage): exported through HWY_EXPORT
void TriageTrianglesLanes(const std::uint32_t* indices, std::size_t count,
                          const std::uint32_t* codes, std::uint8_t* verdict) {
    TriageTriangles(indices, count, codes, verdict);
}

} // namespace HWY_NAMESPACE
} // namespace sandref::raster::detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sandref::raster::detail {
HWY_EXPORT(ClassifyVerticesLanes);
HWY_EXPORT(TriageTrianglesLanes);
namespace {

// Source triangles per setup task: large enough to amortise the task, small enough that a
// chunk's buffer (512 * 136 B) stays below glibc's 128 KiB mmap threshold, so it is recycled
// from the heap instead of being mapped and page-faulted anew on every call. The output does not
// depend on it (chunks are concatenated in order).
constexpr std::uint32_t kSetupChunk = 512;

} // namespace

void setupTriangles(const DrawInput& input, std::vector<SetupTriangle>& out,
                    SetupCounters& counters) {
    struct Chunk {
        std::uint32_t first, count;
        CullMode cull;
    };
    std::vector<Chunk> chunks;
    for (const DrawRange& d : input.draws) {
        for (std::uint32_t i = 0; i < d.triangleCount; i += kSetupChunk) {
            chunks.push_back(
                {d.firstTriangle + i, std::min(kSetupChunk, d.triangleCount - i), d.cull});
        }
    }
    // Guard-band planes in NDC: x_ndc = +-(W + 2G) / W puts them G pixels outside the viewport.
    const GuardScale g{(input.width + 2.0 * kGuardBandPx) / input.width,
                       (input.height + 2.0 * kGuardBandPx) / input.height};
    const Viewport vp{static_cast<double>(input.width), static_cast<double>(input.height),
                      kGuardBandPx + 64.0};
    Buffer<VertexInfo> verts(input.clipPositions.size());
    Buffer<std::uint32_t> codes(input.clipPositions.size());
    parallelFor(tbb::blocked_range<std::size_t>(0, verts.size(), 4096),
                [&](const tbb::blocked_range<std::size_t>& r) {
                    HWY_DYNAMIC_DISPATCH(ClassifyVerticesLanes)
                    (input.clipPositions.data(), r.begin(), r.end(), g, vp, verts.data(),
                     codes.data());
                });
    // The triage gathers codes by 32-bit signed lane indices.
    const bool triage = verts.size() <= std::size_t{1} << 31;
    std::vector<ChunkOutput> outs(chunks.size());
    parallelFor(std::size_t{0}, chunks.size(), [&](std::size_t c) {
        ChunkOutput o; // task-local: neighbouring chunks' counters would share cache lines
        std::uint8_t verdict[kSetupChunk];
        if (triage) {
            HWY_DYNAMIC_DISPATCH(TriageTrianglesLanes)
            (input.indices.data() + std::size_t{3} * chunks[c].first, chunks[c].count, codes.data(),
             verdict);
        } else {
            std::fill_n(verdict, chunks[c].count, static_cast<std::uint8_t>(kSetUp));
        }
        // Room for the triangles the triage lets through (a clipped one may make several, and
        // the vector grows then): reserving the whole chunk kept about 100 KiB per chunk alive
        // until the concatenation, most of it never touched, and a 2 M-triangle mesh paid its
        // page faults every frame.
        o.tris.reserve(
            static_cast<std::size_t>(std::count(verdict, verdict + chunks[c].count, kSetUp)) + 16);
        for (std::uint32_t i = 0; i < chunks[c].count; ++i) {
            if (verdict[i] == kDropped) {
                ++o.counters.dropped;
            } else if (verdict[i] == kOutside) {
                ++o.counters.outside;
            } else {
                setupOne(input, verts, chunks[c].first + i, chunks[c].cull, g, vp, o);
            }
        }
        outs[c] = std::move(o);
    });
    std::size_t total = 0;
    for (const ChunkOutput& o : outs) {
        total += o.tris.size();
    }
    out.clear();
    out.resize(total);
    std::vector<std::size_t> offset(outs.size() + 1, 0);
    for (std::size_t c = 0; c < outs.size(); ++c) {
        offset[c + 1] = offset[c] + outs[c].tris.size();
        counters.culled += outs[c].counters.culled;
        counters.clipped += outs[c].counters.clipped;
        counters.outside += outs[c].counters.outside;
        counters.degenerate += outs[c].counters.degenerate;
        counters.dropped += outs[c].counters.dropped;
    }
    parallelFor(std::size_t{0}, outs.size(), [&](std::size_t c) {
        std::copy(outs[c].tris.begin(), outs[c].tris.end(),
                  out.begin() + static_cast<std::ptrdiff_t>(offset[c]));
    });
}

} // namespace sandref::raster::detail
#endif // HWY_ONCE
