// Stage 2 of the rasterizer: bins set-up triangles into per-tile lists, in parallel over chunks
// of triangles, merged deterministically so every list keeps submission order.
#include <cstddef>

#include <tbb/parallel_for.h>

#include "raster_internal.h"
#include "sandref/core/parallel.h"

namespace sandref::raster::detail {
namespace {

// Set-up triangles per binning task; the merged lists do not depend on it.
constexpr std::size_t kBinChunk = 4096;

struct BinEntry {
    std::uint32_t tile, tri;
};

// Whether the closed triangle (fill-rule biased edges) meets the rectangle spanned by the pixel
// centres of `r` (a tile clipped to the triangle's pixel bounds). Separating axes: the box axes
// are settled by the bounds, so one test per triangle edge at the box corner that maximises it
// (Abrash's trivial-reject corner) is exact.
[[nodiscard]] bool touches(const EdgeSet& e, const Rect& r) noexcept {
    for (int i = 0; i < 3; ++i) {
        const int cx = e.a[i] > 0 ? r.x1 - 1 : r.x0;
        const int cy = e.b[i] > 0 ? r.y1 - 1 : r.y0;
        if (edgeAt(e, i, cx, cy) < 0) {
            return false;
        }
    }
    return true;
}

void binChunk(const DrawInput& in, const std::vector<SetupTriangle>& tris, std::size_t first,
              std::size_t last, const TileGrid& grid, std::vector<BinEntry>& out) {
    const Rect& sc = in.scissor;
    const bool scissored = !sc.empty();
    for (std::size_t i = first; i < last; ++i) {
        const SetupTriangle& t = tris[i];
        Rect pb = t.pixelBounds;
        if (scissored) {
            // Only the part inside the scissor is rasterized: bin by that part.
            pb = Rect{std::max(pb.x0, sc.x0), std::max(pb.y0, sc.y0), std::min(pb.x1, sc.x1),
                      std::min(pb.y1, sc.y1)};
            if (pb.empty()) {
                continue;
            }
        }
        const int tx0 = grid.column(pb.x0), tx1 = grid.column(pb.x1 - 1);
        const int ty0 = grid.row(pb.y0), ty1 = grid.row(pb.y1 - 1);
        const auto id = static_cast<std::uint32_t>(i);
        if (tx0 == tx1 && ty0 == ty1) {
            // Small-triangle fast path: the bounds lie in one tile, which must get it (the
            // bounds are non-empty, the per-pixel test decides the rest).
            out.push_back({static_cast<std::uint32_t>(grid.index(tx0, ty0)), id});
            continue;
        }
        const EdgeSet e = makeEdges(t, in.fillRule);
        for (int ty = ty0; ty <= ty1; ++ty) {
            for (int tx = tx0; tx <= tx1; ++tx) {
                // The part of the bounds inside this tile (the bounds lie inside the viewport,
                // so cutting the tile to the image first changes nothing).
                const Rect tile = grid.rect(tx, ty);
                const Rect r{std::max(pb.x0, tile.x0), std::max(pb.y0, tile.y0),
                             std::min(pb.x1, tile.x1), std::min(pb.y1, tile.y1)};
                if (touches(e, r)) {
                    out.push_back({static_cast<std::uint32_t>(grid.index(tx, ty)), id});
                }
            }
        }
    }
}

} // namespace

void binTriangles(const DrawInput& input, const std::vector<SetupTriangle>& tris, TileBins& bins) {
    bins.grid = TileGrid(input.width, input.height, input.tileSize);
    const auto numTiles = static_cast<std::size_t>(bins.grid.count());
    const std::size_t numChunks = (tris.size() + kBinChunk - 1) / kBinChunk;

    // 1. Each chunk lists its (tile, triangle) pairs in triangle order and counts them per tile.
    std::vector<std::vector<BinEntry>> entries(numChunks);
    std::vector<std::uint32_t> counts(numChunks * numTiles, 0);
    parallelFor(std::size_t{0}, numChunks, [&](std::size_t c) {
        const std::size_t first = c * kBinChunk;
        const std::size_t last = std::min(tris.size(), first + kBinChunk);
        entries[c].reserve((last - first) * 2);
        binChunk(input, tris, first, last, bins.grid, entries[c]);
        std::uint32_t* cnt = counts.data() + c * numTiles;
        for (const BinEntry& b : entries[c]) {
            ++cnt[b.tile];
        }
    });

    // 2. Exclusive prefix sum in (tile, chunk) order: tile t's list is chunk 0's entries for t,
    //    then chunk 1's, ... which is submission order because chunks are consecutive.
    bins.start.assign(numTiles + 1, 0);
    std::uint32_t running = 0;
    for (std::size_t t = 0; t < numTiles; ++t) {
        bins.start[t] = running;
        for (std::size_t c = 0; c < numChunks; ++c) {
            const std::uint32_t n = counts[c * numTiles + t];
            counts[c * numTiles + t] = running; // becomes the chunk's write cursor for tile t
            running += n;
        }
    }
    bins.start[numTiles] = running;

    // 3. Scatter: every chunk writes its own disjoint slots.
    bins.items.resize(running);
    parallelFor(std::size_t{0}, numChunks, [&](std::size_t c) {
        std::uint32_t* cursor = counts.data() + c * numTiles;
        for (const BinEntry& b : entries[c]) {
            bins.items[cursor[b.tile]++] = b.tri;
        }
    });
}

} // namespace sandref::raster::detail
