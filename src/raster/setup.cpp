// Stage 1 of the rasterizer: reject, clip (homogeneous, before the divide), project, snap to
// 24.8, compute the exact area, cull and build SetupTriangle records (docs/rasterizer.md).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "raster_internal.h"
#include "sandref/core/parallel.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/raster/setup.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep

#include <hwy/highway.h>

// The types the per-target vertex stage and the rest of the setup share (defined once, before
// foreach_target includes this file again for each target).
#ifndef SANDREF_RASTER_SETUP_TYPES_
#define SANDREF_RASTER_SETUP_TYPES_
namespace sandref::raster::detail {
namespace {

struct GuardScale {
    double gx, gy; // guard-band planes are x = +-gx * w, y = +-gy * w
};

struct Viewport {
    double width, height;
    double limit; // accepted |window coordinate| beyond the viewport, in pixels
};

// A polygon vertex after the divide and the snap.
struct ScreenVertex {
    std::int32_t x = 0, y = 0;
    float fx = 0.0f, fy = 0.0f; // unsnapped window position, rounded to float (pixels)
    float z = 0.0f, invW = 0.0f;
    bool valid = false; // false for w <= 0 (a vertex at the clip-space origin)
};

// Per-vertex work shared by every triangle that uses the vertex (a post-transform cache):
// computed once per vertex with the same arithmetic the clipper applies to the vertices of a
// clipped polygon (project), so a triangle gets bit-identical values whichever path it takes.
struct VertexInfo {
    ScreenVertex screen;
    unsigned view = 0;      // view-volume outcode bits (trivial reject)
    bool needsClip = false; // outside near/far or a guard-band plane
    bool finite = true;
};

// A vertex's view outcode and finiteness in one word, for the triage of triangles on lanes.
constexpr std::uint32_t kCodeView = 0x3Fu;      // the six view-volume outcode bits
constexpr std::uint32_t kCodeNonFinite = 0x80u; // a coordinate is NaN or infinite
[[nodiscard]] inline std::uint32_t vertexCode(const VertexInfo& v) noexcept {
    return v.view | (v.finite ? 0u : kCodeNonFinite);
}

// Verdicts of the triage (TriageTriangles).
constexpr std::uint32_t kSetUp = 0, kDropped = 1, kOutside = 2;

} // namespace
} // namespace sandref::raster::detail
#endif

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

// Sutherland-Hodgman adds at most one vertex per plane: 3 + 6 planes.
constexpr int kMaxPolygon = 9;

// Clip planes, in the order they are applied. Distances are >= 0 inside.
enum Plane : int { kNear, kFar, kGuardLeft, kGuardRight, kGuardBottom, kGuardTop, kPlaneCount };

struct ClipVertex {
    DVec4 p; // clip-space position (double so clipping adds no float rounding)
    DVec3 w; // weights of the source triangle's vertices
};

[[nodiscard]] double planeDistance(const DVec4& p, int plane, const GuardScale& g) noexcept {
    switch (plane) {
    case kNear: return p.z + p.w; // GL near plane: z >= -w
    case kFar: return p.w - p.z;  // far plane: z <= w
    case kGuardLeft: return p.x + g.gx * p.w;
    case kGuardRight: return g.gx * p.w - p.x;
    case kGuardBottom: return p.y + g.gy * p.w;
    default: return g.gy * p.w - p.y; // kGuardTop
    }
}

// Strict lexicographic order on positions, so an edge is always cut from the same endpoint.
[[nodiscard]] bool lexLess(const DVec4& a, const DVec4& b) noexcept {
    if (a.x != b.x)
        return a.x < b.x;
    if (a.y != b.y)
        return a.y < b.y;
    if (a.z != b.z)
        return a.z < b.z;
    return a.w < b.w;
}

// Intersection of edge (u, v) with a plane, computed from the lexicographically smaller
// endpoint: two triangles sharing the edge (in either direction) get a bit-identical vertex.
[[nodiscard]] ClipVertex intersect(const ClipVertex& u, const ClipVertex& v, int plane,
                                   const GuardScale& g) noexcept {
    const bool swap = lexLess(v.p, u.p);
    const ClipVertex& a = swap ? v : u;
    const ClipVertex& b = swap ? u : v;
    const double da = planeDistance(a.p, plane, g);
    const double db = planeDistance(b.p, plane, g);
    const double t = da / (da - db); // da, db have opposite signs, so the divisor is non-zero
    ClipVertex r;
    r.p = a.p + t * (b.p - a.p);
    r.w = a.w + t * (b.w - a.w);
    // Put the new vertex exactly on the plane: with huge coordinates (1e30) the interpolated
    // plane coordinate cancels catastrophically (a vertex meant for x = -G*w can land at x = 0),
    // while the other coordinates only carry the relative error of t.
    switch (plane) {
    case kNear: r.p.z = -r.p.w; break;
    case kFar: r.p.z = r.p.w; break;
    case kGuardLeft: r.p.x = -g.gx * r.p.w; break;
    case kGuardRight: r.p.x = g.gx * r.p.w; break;
    case kGuardBottom: r.p.y = -g.gy * r.p.w; break;
    default: r.p.y = g.gy * r.p.w; break;
    }
    return r;
}

struct Polygon {
    std::array<ClipVertex, kMaxPolygon> v;
    int n = 0;
};

// Clips `poly` against one plane (Sutherland-Hodgman). Points on the plane are inside.
void clipPolygon(Polygon& poly, int plane, const GuardScale& g) noexcept {
    Polygon out;
    for (int i = 0; i < poly.n; ++i) {
        const ClipVertex& cur = poly.v[static_cast<std::size_t>(i)];
        const ClipVertex& next = poly.v[static_cast<std::size_t>((i + 1) % poly.n)];
        const bool curIn = planeDistance(cur.p, plane, g) >= 0.0;
        const bool nextIn = planeDistance(next.p, plane, g) >= 0.0;
        if (curIn)
            out.v[static_cast<std::size_t>(out.n++)] = cur;
        if (curIn != nextIn)
            out.v[static_cast<std::size_t>(out.n++)] = intersect(cur, next, plane, g);
    }
    poly = out;
}

[[nodiscard]] std::int32_t snap(double windowCoord, double size, double limit) noexcept {
    // Guard-band clipping keeps the coordinate within kGuardBandPx of the viewport; the margin
    // of `limit` only absorbs rounding of vertices created on a guard plane, and the clamp makes
    // the float -> integer conversion defined whatever happens.
    const double c = std::clamp(windowCoord, -limit, size + limit);
    // Round to nearest, ties away from zero (as the Khronos CTS reference rasterizer does):
    // truncate, then step away from zero when the exact remainder is at least one half.
    const double v = c * kSubpixelScale;
    auto r = static_cast<std::int64_t>(v);         // |v| < 2^24, so the conversion is defined
    const double rem = v - static_cast<double>(r); // exact (Sterbenz)
    r += rem >= 0.5 ? 1 : (rem <= -0.5 ? -1 : 0);
    return static_cast<std::int32_t>(r);
}

[[nodiscard]] ScreenVertex project(const DVec4& p, const Viewport& vp) noexcept {
    ScreenVertex s;
    if (!(p.w > 0.0)) {
        return s; // only the clip-space origin survives every plane with w <= 0
    }
    // Viewport transform in double (GL: x_w = (x_ndc/2 + 1/2) W, image y flipped to y-down);
    // NDC = clip * (1/w) with one correctly rounded reciprocal.
    const double rw = 1.0 / p.w;
    const double xn = p.x * rw;
    const double yn = p.y * rw;
    const double zn = p.z * rw;
    const double wx = (xn * 0.5 + 0.5) * vp.width;
    const double wy = (0.5 - yn * 0.5) * vp.height;
    s.x = snap(wx, vp.width, vp.limit);
    s.y = snap(wy, vp.height, vp.limit);
    s.fx = static_cast<float>(wx);
    s.fy = static_cast<float>(wy);
    // Window depth d = z_ndc / 2 + 1/2; clipping keeps it in [0, 1] up to rounding.
    s.z = static_cast<float>(std::clamp(zn * 0.5 + 0.5, 0.0, 1.0));
    s.invW = static_cast<float>(rw);
    s.valid = true;
    return s;
}

struct ChunkOutput {
    std::vector<SetupTriangle> tris;
    SetupCounters counters;
};

// Unsnapped attribute planes (raster spec §4.4, SetupTriangle::lc): the edge functions of the
// float window positions, in double, at the anchor pixel's centre and per pixel step, divided by
// their twice-area. A triangle whose float positions have no area (a sliver the snap widened)
// keeps the snapped planes.
void unsnappedPlanes(const ScreenVertex* sv, const int (&order)[3], SetupTriangle& t) noexcept {
    double X[3], Y[3];
    for (int k = 0; k < 3; ++k) {
        X[k] = static_cast<double>(sv[order[k]].fx);
        Y[k] = static_cast<double>(sv[order[k]].fy);
    }
    const double area = (X[1] - X[0]) * (Y[2] - Y[0]) - (Y[1] - Y[0]) * (X[2] - X[0]);
    if (!(area != 0.0) || !std::isfinite(area)) {
        return;
    }
    const double ax = static_cast<double>(t.pixelBounds.x0) + 0.5;
    const double ay = static_cast<double>(t.pixelBounds.y0) + 0.5;
    for (int i = 0; i < 3; ++i) {
        const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
        const double ex = X[i2] - X[i1];
        const double ey = Y[i2] - Y[i1];
        const double e = ex * (ay - Y[i1]) - ey * (ax - X[i1]);
        t.lc[i] = e / area;
        t.la[i] = -ey / area;
        t.lb[i] = ex / area;
    }
}

// Builds one set-up triangle from polygon vertices i0, i1, i2 (or counts why it was rejected).
void emitTriangle(const ScreenVertex* sv, const ClipVertex* cv, const int (&idx)[3],
                  std::uint32_t source, CullMode cull, Interpolation interp, int width, int height,
                  ChunkOutput& out) {
    const ScreenVertex& s0 = sv[idx[0]];
    const ScreenVertex& s1 = sv[idx[1]];
    const ScreenVertex& s2 = sv[idx[2]];
    if (!s0.valid || !s1.valid || !s2.valid) {
        ++out.counters.degenerate; // a vertex has no projection: nothing to rasterize
        return;
    }
    // Exact twice-area in 24.8 (|coordinate differences| < 2^25, so the products fit in 2^51).
    const std::int64_t ex1 = std::int64_t{s1.x} - s0.x, ey1 = std::int64_t{s1.y} - s0.y;
    const std::int64_t ex2 = std::int64_t{s2.x} - s0.x, ey2 = std::int64_t{s2.y} - s0.y;
    const std::int64_t area2 = ex1 * ey2 - ey1 * ex2;
    if (area2 == 0) {
        ++out.counters.degenerate;
        return;
    }
    // Counter-clockwise in NDC (y up) is clockwise in y-down window space: negative area here.
    const bool front = area2 < 0;
    if (!front && cull == CullMode::Back) {
        ++out.counters.culled;
        return;
    }
    // Pixel centres inside the snapped bounding box: centre p*256+128 in [min, max].
    const std::int64_t minX = std::min({s0.x, s1.x, s2.x}), maxX = std::max({s0.x, s1.x, s2.x});
    const std::int64_t minY = std::min({s0.y, s1.y, s2.y}), maxY = std::max({s0.y, s1.y, s2.y});
    Rect pb;
    pb.x0 = static_cast<int>(std::max<std::int64_t>(0, (minX - 128 + 255) >> 8));
    pb.x1 = static_cast<int>(std::min<std::int64_t>(width - 1, (maxX - 128) >> 8)) + 1;
    pb.y0 = static_cast<int>(std::max<std::int64_t>(0, (minY - 128 + 255) >> 8));
    pb.y1 = static_cast<int>(std::min<std::int64_t>(height - 1, (maxY - 128) >> 8)) + 1;
    if (pb.empty()) {
        ++out.counters.outside;
        return;
    }

    SetupTriangle t;
    t.sourceTriangle = source;
    t.frontFacing = front;
    // Front faces are stored with vertices 1 and 2 swapped so that area2 > 0 for every triangle.
    const int order[3] = {idx[0], front ? idx[2] : idx[1], front ? idx[1] : idx[2]};
    for (int k = 0; k < 3; ++k) {
        const ScreenVertex& s = sv[order[k]];
        t.x[k] = s.x;
        t.y[k] = s.y;
        t.z[k] = s.z;
        t.invW[k] = s.invW;
        t.srcWeights[k] = Vec3(cv[order[k]].w);
    }
    t.area2 = front ? -area2 : area2;
    t.pixelBounds = pb;
    // Depth plane z = z0 + l1 (z1 - z0) + l2 (z2 - z0) with l_i = E_i / area2; per pixel step
    // (256 fixed units) the gradients are 256 (a_1 dz1 + a_2 dz2) / area2 (same for b).
    const double dz1 = static_cast<double>(t.z[1]) - static_cast<double>(t.z[0]);
    const double dz2 = static_cast<double>(t.z[2]) - static_cast<double>(t.z[0]);
    const double a1 = static_cast<double>(std::int64_t{t.y[2]} - t.y[0]);
    const double a2 = static_cast<double>(std::int64_t{t.y[0]} - t.y[1]);
    const double b1 = static_cast<double>(std::int64_t{t.x[0]} - t.x[2]);
    const double b2 = static_cast<double>(std::int64_t{t.x[1]} - t.x[0]);
    const double scale = 256.0 / static_cast<double>(t.area2);
    t.zdx = (a1 * dz1 + a2 * dz2) * scale;
    t.zdy = (b1 * dz1 + b2 * dz2) * scale;
    // Barycentric planes (see SetupTriangle::lc): exact int64 edge function at the anchor
    // pixel's centre, divided once; steps of one pixel are 256 fixed-point units.
    const std::int64_t ax = std::int64_t{pb.x0} * kSubpixelScale + kSubpixelScale / 2;
    const std::int64_t ay = std::int64_t{pb.y0} * kSubpixelScale + kSubpixelScale / 2;
    const double area = static_cast<double>(t.area2);
    for (int i = 0; i < 3; ++i) {
        const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
        const std::int64_t ex = std::int64_t{t.x[i2]} - t.x[i1];
        const std::int64_t ey = std::int64_t{t.y[i2]} - t.y[i1];
        const std::int64_t e = ex * (ay - t.y[i1]) - ey * (ax - t.x[i1]);
        t.lc[i] = static_cast<double>(e) / area;
        t.la[i] = static_cast<double>(-ey * kSubpixelScale) / area;
        t.lb[i] = static_cast<double>(ex * kSubpixelScale) / area;
    }
    if (interp == Interpolation::Unsnapped) {
        unsnappedPlanes(sv, order, t);
    }
    out.tris.push_back(t);
}

void setupOne(const DrawInput& in, const Buffer<VertexInfo>& verts, std::uint32_t tri,
              CullMode cull, const GuardScale& g, const Viewport& vp, ChunkOutput& out) {
    const std::size_t base = static_cast<std::size_t>(tri) * 3;
    const std::uint32_t vi[3] = {in.indices[base], in.indices[base + 1], in.indices[base + 2]};
    const VertexInfo* info[3] = {&verts[vi[0]], &verts[vi[1]], &verts[vi[2]]};
    if (!info[0]->finite || !info[1]->finite || !info[2]->finite) {
        ++out.counters.dropped;
        return;
    }
    if ((info[0]->view & info[1]->view & info[2]->view) != 0) {
        ++out.counters.outside; // all three vertices beyond one plane of the view volume
        return;
    }
    if (!info[0]->needsClip && !info[1]->needsClip && !info[2]->needsClip) {
        // Common case: inside near/far and the guard band, so no polygon is built at all.
        static const ClipVertex kIdentity[3] = {{DVec4(0.0), DVec3(1.0, 0.0, 0.0)},
                                                {DVec4(0.0), DVec3(0.0, 1.0, 0.0)},
                                                {DVec4(0.0), DVec3(0.0, 0.0, 1.0)}};
        const ScreenVertex sv[3] = {info[0]->screen, info[1]->screen, info[2]->screen};
        const int idx[3] = {0, 1, 2};
        emitTriangle(sv, kIdentity, idx, tri, cull, in.interpolation, in.width, in.height, out);
        return;
    }
    Polygon poly;
    poly.n = 3;
    for (int k = 0; k < 3; ++k) {
        poly.v[static_cast<std::size_t>(k)].p = DVec4(in.clipPositions[vi[k]]);
        poly.v[static_cast<std::size_t>(k)].w =
            DVec3(k == 0 ? 1.0 : 0.0, k == 1 ? 1.0 : 0.0, k == 2 ? 1.0 : 0.0);
    }
    bool clipped = false;
    for (int plane = 0; plane < kPlaneCount && poly.n >= 3; ++plane) {
        bool anyOut = false;
        for (int k = 0; k < poly.n; ++k) {
            anyOut |= planeDistance(poly.v[static_cast<std::size_t>(k)].p, plane, g) < 0.0;
        }
        if (anyOut) {
            clipPolygon(poly, plane, g);
            clipped = true;
        }
    }
    if (clipped) {
        ++out.counters.clipped;
    }
    if (poly.n < 3) {
        ++out.counters.outside;
        return;
    }
    std::array<ScreenVertex, kMaxPolygon> sv;
    for (int k = 0; k < poly.n; ++k) {
        sv[static_cast<std::size_t>(k)] = project(poly.v[static_cast<std::size_t>(k)].p, vp);
    }
    // Fan triangulation (0, k, k+1): diagonals reuse the same snapped vertices, so the pieces of
    // one clipped triangle meet without cracks.
    for (int k = 1; k + 1 < poly.n; ++k) {
        const int idx[3] = {0, k, k + 1};
        emitTriangle(sv.data(), poly.v.data(), idx, tri, cull, in.interpolation, in.width,
                     in.height, out);
    }
}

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
