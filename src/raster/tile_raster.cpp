// Stage 3 of the rasterizer: coverage, depth test and visibility writes for one tile.
// Triangles are processed in submission order; 8x8 blocks are trivially rejected or accepted
// per edge, partial blocks test each pixel with integer edge values. The pixels of a block row
// are tested and depth-compared on Highway lanes, compiled for every SIMD target: each lane
// computes exactly the scalar formulas (integer edges e + k a, the double depth plane of
// raster_internal.h rounded to float once), so every target writes the same bits
// (docs/performance.md, "Rasterizer on lanes").
#include <cstddef>
#include <type_traits>

#include "raster_internal.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/raster/tile_raster.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep

#include <hwy/highway.h>

#include "sandref/raster/planes-inl.h"

HWY_BEFORE_NAMESPACE();
namespace sandref::raster::detail {
namespace HWY_NAMESPACE {
namespace {
namespace hn = hwy::HWY_NAMESPACE;

constexpr int kBlock = 8; // block side for the trivial accept / reject

// 32-bit stepping is exact when the snapped bounding box spans at most 2^18 fixed units
// (1024 px) per axis: every evaluated pixel centre lies inside that box, |a| <= H, |b| <= W,
// so |e| <= (|a| * W + |b| * H) / 256 + 1 <= 2 * 2^36 / 2^8 + 1 = 2^29 + 1 < 2^31.
constexpr std::int64_t kMaxSpan32 = std::int64_t{1} << 18;

template <typename I>
struct Edges3 {
    I a[3], b[3];
};

// Writes the pixels of one block row segment; kTest = false for blocks inside every edge.
// The pixels of one block row one by one (64-bit edges, for the triangles whose span does not
// fit 32 bits): the scalar form of ShadeSpan, with the edges stepped by one add per pixel.
template <bool kTest, typename I>
void ShadeRowScalar(const SetupTriangle& t, int bw, const I (&row)[3], const Edges3<I>& ed,
                    double zRow, double dx0, std::uint32_t id, float* dRow, std::uint32_t* tRow) {
    I e[3] = {row[0], row[1], row[2]};
    // px - x0 stepped by exact additions: a multiple of 1/256 below 2^17 in magnitude, so every
    // value equals the direct difference depthInRow forms (same product, same sum).
    double dx = dx0;
    for (int x = 0; x < bw; ++x, dx += 1.0) {
        if (!kTest || (e[0] | e[1] | e[2]) >= 0) { // all three signs clear
            const float d = depthFromOffset(t, zRow, dx);
            if (d < dRow[x]) { // depth test LESS
                dRow[x] = d;
                tRow[x] = id;
            }
        }
        if constexpr (kTest) {
            e[0] += ed.a[0];
            e[1] += ed.a[1];
            e[2] += ed.a[2];
        }
    }
}

// The pixels x .. of one block row in full vectors of dd (32-bit edges), as far as whole vectors
// fit in bw; returns the first column left. Lane k tests e_i + (x + k) a_i >= 0 for the three
// edges (all when !kTest), evaluates the depth plane at dx0 + x + k (exact) as depthFromOffset
// does, and writes depth and id where the LESS test passes. Only whole vectors inside the block
// are loaded and stored, so no lane touches a pixel of another tile.
template <bool kTest, class DD>
HWY_INLINE int ShadeSpan(DD dd, int x, int bw, const std::int32_t (&row)[3],
                         const Edges3<std::int32_t>& ed, double zRowValue, double zdxValue,
                         double dx0, std::uint32_t id, float* dRow, std::uint32_t* tRow) {
    const hn::Rebind<float, DD> df;
    const hn::Rebind<std::int32_t, DD> di;
    const hn::Rebind<std::uint32_t, DD> du;
    const int L = static_cast<int>(hn::Lanes(dd));
    const auto zRow = hn::Set(dd, zRowValue), zdx = hn::Set(dd, zdxValue);
    for (; x + L <= bw; x += L) {
        const auto k = hn::Add(hn::Iota(di, 0), hn::Set(di, x)); // column offsets x + k
        const auto dx = hn::Add(hn::Set(dd, dx0), hn::PromoteTo(dd, k));
        const auto z = hn::DemoteTo(df, raster::HWY_NAMESPACE::DepthFromOffset(dd, zRow, zdx, dx));
        auto pass = hn::Lt(z, hn::LoadU(df, dRow + x)); // depth test LESS
        if constexpr (kTest) {
            auto e = hn::Add(hn::Set(di, row[0]), hn::Mul(k, hn::Set(di, ed.a[0])));
            e = hn::Or(e, hn::Add(hn::Set(di, row[1]), hn::Mul(k, hn::Set(di, ed.a[1]))));
            e = hn::Or(e, hn::Add(hn::Set(di, row[2]), hn::Mul(k, hn::Set(di, ed.a[2]))));
            pass = hn::And(pass, hn::RebindMask(df, hn::Gt(e, hn::Set(di, -1)))); // all signs clear
        }
        hn::BlendedStore(z, pass, df, dRow + x);
        hn::BlendedStore(hn::Set(du, id), hn::RebindMask(du, pass), du, tRow + x);
    }
    return x;
}

// One block's pixels, row by row: with 32-bit edges in vectors of 8, 4, 2 and 1 pixels, with
// 64-bit edges one by one.
template <typename I, bool kTest>
void shadeBlock(const SetupTriangle& t, std::uint32_t id, const Edges3<I>& ed, const I (&e0)[3],
                int bx, int by, int bw, int bh, int stride, float* depth, std::uint32_t* tri) {
    I row[3] = {e0[0], e0[1], e0[2]};
    const double dx0 = static_cast<double>(bx) - pixelCoord(t.x[0]);
    for (int y = 0; y < bh; ++y) {
        const int py = by + y;
        const double zRow = depthRow(t, py);
        float* dRow = depth + static_cast<std::ptrdiff_t>(py) * stride + bx;
        std::uint32_t* tRow = tri + static_cast<std::ptrdiff_t>(py) * stride + bx;
        if constexpr (std::is_same_v<I, std::int32_t>) {
            int x = ShadeSpan<kTest>(hn::CappedTag<double, kBlock>(), 0, bw, row, ed, zRow, t.zdx,
                                     dx0, id, dRow, tRow);
            x = ShadeSpan<kTest>(hn::CappedTag<double, 4>(), x, bw, row, ed, zRow, t.zdx, dx0, id,
                                 dRow, tRow);
            x = ShadeSpan<kTest>(hn::CappedTag<double, 2>(), x, bw, row, ed, zRow, t.zdx, dx0, id,
                                 dRow, tRow);
            (void)ShadeSpan<kTest>(hn::CappedTag<double, 1>(), x, bw, row, ed, zRow, t.zdx, dx0, id,
                                   dRow, tRow);
        } else {
            ShadeRowScalar<kTest>(t, bw, row, ed, zRow, dx0, id, dRow, tRow);
        }
        if constexpr (kTest) {
            row[0] += ed.b[0];
            row[1] += ed.b[1];
            row[2] += ed.b[2];
        }
    }
}

template <typename I>
void rasterTriangle(const SetupTriangle& t, std::uint32_t id, const EdgeSet& es, const Rect& r,
                    int stride, float* depth, std::uint32_t* tri) {
    Edges3<I> ed{};
    for (int i = 0; i < 3; ++i) {
        ed.a[i] = static_cast<I>(es.a[i]);
        ed.b[i] = static_cast<I>(es.b[i]);
    }
    for (int by = r.y0; by < r.y1; by += kBlock) {
        const int bh = std::min(kBlock, r.y1 - by);
        for (int bx = r.x0; bx < r.x1; bx += kBlock) {
            const int bw = std::min(kBlock, r.x1 - bx);
            I e0[3];
            bool reject = false, inside = true;
            for (int i = 0; i < 3; ++i) {
                e0[i] = static_cast<I>(edgeAt(es, i, bx, by));
                // Extremes of a linear function over the block's pixel centres are at corners.
                const I dx = ed.a[i] * static_cast<I>(bw - 1);
                const I dy = ed.b[i] * static_cast<I>(bh - 1);
                const I lo = e0[i] + std::min<I>(dx, 0) + std::min<I>(dy, 0);
                const I hi = e0[i] + std::max<I>(dx, 0) + std::max<I>(dy, 0);
                reject |= hi < 0;
                inside &= lo >= 0;
            }
            if (reject) {
                continue;
            }
            if (inside) {
                shadeBlock<I, false>(t, id, ed, e0, bx, by, bw, bh, stride, depth, tri);
            } else {
                shadeBlock<I, true>(t, id, ed, e0, bx, by, bw, bh, stride, depth, tri);
            }
        }
    }
}

} // namespace

std::uint64_t RasterizeTileLanes(const Rect& tile, const std::uint32_t* ids, std::size_t count,
                                 const std::vector<SetupTriangle>& tris, FillRule rule,
                                 VisBuffer& vis) {
    float* depth = vis.depth.data();
    std::uint32_t* triBuf = vis.triangle.data();
    const int stride = vis.width;
    for (std::size_t k = 0; k < count; ++k) {
        const std::uint32_t id = ids[k];
        const SetupTriangle& t = tris[id];
        const Rect& pb = t.pixelBounds;
        const Rect r{std::max(pb.x0, tile.x0), std::max(pb.y0, tile.y0), std::min(pb.x1, tile.x1),
                     std::min(pb.y1, tile.y1)};
        if (r.empty()) {
            continue;
        }
        const EdgeSet es = makeEdges(t, rule);
        const std::int64_t spanX =
            std::max({t.x[0], t.x[1], t.x[2]}) - std::int64_t{std::min({t.x[0], t.x[1], t.x[2]})};
        const std::int64_t spanY =
            std::max({t.y[0], t.y[1], t.y[2]}) - std::int64_t{std::min({t.y[0], t.y[1], t.y[2]})};
        if (spanX <= kMaxSpan32 && spanY <= kMaxSpan32) {
            rasterTriangle<std::int32_t>(t, id, es, r, stride, depth, triBuf);
        } else {
            rasterTriangle<std::int64_t>(t, id, es, r, stride, depth, triBuf);
        }
    }
    std::uint64_t covered = 0;
    for (int y = tile.y0; y < tile.y1; ++y) {
        const std::uint32_t* row = triBuf + static_cast<std::ptrdiff_t>(y) * stride;
        for (int x = tile.x0; x < tile.x1; ++x) {
            covered += row[x] != kNoTriangle ? 1u : 0u;
        }
    }
    return covered;
}

} // namespace HWY_NAMESPACE
} // namespace sandref::raster::detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sandref::raster::detail {

HWY_EXPORT(RasterizeTileLanes);

std::uint64_t rasterizeTile(const Rect& tile, const std::uint32_t* ids, std::size_t count,
                            const std::vector<SetupTriangle>& tris, FillRule rule, VisBuffer& vis) {
    return HWY_DYNAMIC_DISPATCH(RasterizeTileLanes)(tile, ids, count, tris, rule, vis);
}

} // namespace sandref::raster::detail
#endif // HWY_ONCE
