// The rasterizer's entry points: input validation, the three stages (setup, binning, tiles)
// with their timings, and per-pixel evaluation of set-up triangles (docs/rasterizer.md).
#include "sandref/raster/raster.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <string>
#include <type_traits>

#include <hwy/highway.h>

#include "raster_internal.h"
#include "sandref/core/error.h"
#include "sandref/raster/planes-inl.h"

namespace sandref::raster {
namespace {

using Clock = std::chrono::steady_clock;

[[nodiscard]] double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void validate(const DrawInput& in) {
    if (in.width < 1 || in.height < 1 || in.width > kMaxViewportPx || in.height > kMaxViewportPx) {
        throw RenderError("rasterize: viewport " + std::to_string(in.width) + "x" +
                          std::to_string(in.height) + " outside [1, " +
                          std::to_string(kMaxViewportPx) + "]");
    }
    if (in.tileSize < 8 || in.tileSize > 256) {
        throw RenderError("rasterize: tile size " + std::to_string(in.tileSize) +
                          " outside [8, 256]");
    }
    if (in.indices.size() % 3 != 0) {
        throw RenderError("rasterize: index count " + std::to_string(in.indices.size()) +
                          " is not a multiple of 3");
    }
    const std::size_t numTris = in.indices.size() / 3;
    // Draw ranges must tile [0, numTris) exactly once (in any order).
    std::vector<std::pair<std::uint64_t, std::uint64_t>> ranges;
    ranges.reserve(in.draws.size());
    for (const DrawRange& d : in.draws) {
        ranges.emplace_back(d.firstTriangle, std::uint64_t{d.firstTriangle} + d.triangleCount);
    }
    std::sort(ranges.begin(), ranges.end());
    std::uint64_t next = 0;
    for (const auto& [first, last] : ranges) {
        if (first != next) {
            throw RenderError("rasterize: draw ranges do not cover every triangle exactly once");
        }
        next = last;
    }
    if (next != numTris) {
        throw RenderError("rasterize: draw ranges cover " + std::to_string(next) + " of " +
                          std::to_string(numTris) + " triangles");
    }
    const std::size_t numVerts = in.clipPositions.size();
    for (std::size_t i = 0; i < in.indices.size(); ++i) {
        if (in.indices[i] >= numVerts) {
            throw InputError("rasterize: index " + std::to_string(i) + " = " +
                             std::to_string(in.indices[i]) + " but only " +
                             std::to_string(numVerts) + " vertices");
        }
    }
}

} // namespace

float evalDepth(const SetupTriangle& tri, int px, int py) noexcept {
    return detail::depthInRow(tri, detail::depthRow(tri, py), px);
}

PixelEval evalPixel(const SetupTriangle& tri, int px, int py) noexcept {
    namespace hn = hwy::HWY_NAMESPACE;
    const hn::CappedTag<double, 1> dd;
    const hn::Rebind<float, decltype(dd)> df;
    PlaneTableT<float, 1> tab;
    tab.set(0, tri);
    const auto r = HWY_NAMESPACE::EvalPlanes(
        dd, tab, 0, HWY_NAMESPACE::EntryPerm(dd, 1), HWY_NAMESPACE::EntryPerm(df, 1),
        hn::Set(dd, static_cast<double>(px)), hn::Set(dd, static_cast<double>(py)));
    PixelEval e;
    e.weights = Vec3(hn::GetLane(r.w[0]), hn::GetLane(r.w[1]), hn::GetLane(r.w[2]));
    e.invW = hn::GetLane(r.invW);
    e.depth = hn::GetLane(r.depth);
    return e;
}

RasterResult rasterize(const DrawInput& input, const std::function<void(const Rect&)>& onTileDone) {
    RasterResult res;
    rasterizeInto(input, res, onTileDone);
    return res;
}

void rasterizeInto(const DrawInput& input, RasterResult& res,
                   const std::function<void(const Rect&)>& onTileDone) {
    validate(input);
    res.stats = RasterStats{};
    RasterStats& st = res.stats;
    st.trianglesIn = input.indices.size() / 3;

    auto t0 = Clock::now();
    detail::SetupCounters counters;
    detail::setupTriangles(input, res.triangles, counters);
    st.culled = counters.culled;
    st.clipped = counters.clipped;
    st.outside = counters.outside;
    st.degenerate = counters.degenerate;
    st.dropped = counters.dropped;
    st.setup = res.triangles.size();
    st.setupMs = msSince(t0);

    t0 = Clock::now();
    detail::TileBins bins;
    detail::binTriangles(input, res.triangles, bins);
    st.binned = bins.items.size();
    const auto numTiles = static_cast<std::size_t>(bins.grid.count());
    for (std::size_t t = 0; t < numTiles; ++t) {
        st.tilesNonEmpty += bins.start[t + 1] > bins.start[t] ? 1 : 0;
    }
    st.binningMs = msSince(t0);

    t0 = Clock::now();
    VisBuffer& vis = res.vis;
    vis.width = input.width;
    vis.height = input.height;
    const std::size_t numPixels =
        static_cast<std::size_t>(input.width) * static_cast<std::size_t>(input.height);
    // Sized without a serial clear: every tile task clears its own rectangle (in parallel, and
    // while the tile's lines are about to be used anyway).
    resizeForOverwrite(vis.depth, numPixels);
    resizeForOverwrite(vis.triangle, numPixels);
    std::atomic<std::uint64_t> covered{0}; // integer sum: order-independent
    bins.grid.parallelForEach([&](int i, const Rect& tile) {
        const auto t = static_cast<std::size_t>(i);
        for (int y = tile.y0; y < tile.y1; ++y) {
            const std::size_t row =
                static_cast<std::size_t>(y) * static_cast<std::size_t>(vis.width);
            std::fill_n(vis.depth.begin() +
                            static_cast<std::ptrdiff_t>(row + static_cast<std::size_t>(tile.x0)),
                        tile.width(), 1.0f);
            std::fill_n(vis.triangle.begin() +
                            static_cast<std::ptrdiff_t>(row + static_cast<std::size_t>(tile.x0)),
                        tile.width(), kNoTriangle);
        }
        const std::uint32_t first = bins.start[t];
        const std::uint32_t count = bins.start[t + 1] - first;
        if (count == 0) {
            return; // empty tile: cleared, not rasterized, not reported
        }
        const Rect& sc = input.scissor;
        const Rect r = sc.empty() ? tile
                                  : Rect{std::max(tile.x0, sc.x0), std::max(tile.y0, sc.y0),
                                         std::min(tile.x1, sc.x1), std::min(tile.y1, sc.y1)};
        covered += detail::rasterizeTile(r, bins.items.data() + first, count, res.triangles,
                                         input.fillRule, vis);
        if (onTileDone) {
            onTileDone(tile);
        }
    });
    st.pixelsCovered = covered.load();
    st.rasterMs = msSince(t0);
}

} // namespace sandref::raster
