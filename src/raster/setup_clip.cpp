// Stage 1 of the rasterizer, per triangle: reject, clip (homogeneous, before the divide),
// project, snap to 24.8, compute the exact area, cull and build SetupTriangle records
// (docs/rasterizer.md).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "setup_internal.h"

namespace sandref::raster::detail {

namespace {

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

} // namespace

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

} // namespace sandref::raster::detail
