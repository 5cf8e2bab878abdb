// The screen-tile grid shared by the rasterizer's binning and tile passes, the G-buffer resolve
// and the lighting pass: square tiles of `tileSize` pixels from the top-left corner, the last
// column and row cut to the image, numbered row-major. Per-tile data (bins, coverage flags)
// are indexed through one TileGrid so that every stage numbers the tiles the same way.
#pragma once

#include <algorithm>

#include "sandref/core/parallel.h"
#include "sandref/core/types.h"

namespace sandref {

struct TileGrid {
    int width = 0, height = 0;  // image size in pixels
    int tileSize = 1;           // pixels per tile side, > 0
    int tilesX = 0, tilesY = 0; // ceil(width / tileSize), ceil(height / tileSize)

    TileGrid() = default;
    TileGrid(int imageWidth, int imageHeight, int size) noexcept
        : width(imageWidth), height(imageHeight), tileSize(size),
          tilesX((imageWidth + size - 1) / size), tilesY((imageHeight + size - 1) / size) {}

    [[nodiscard]] int count() const noexcept { return tilesX * tilesY; }
    // Row-major index of the tile in column tx, row ty.
    [[nodiscard]] int index(int tx, int ty) const noexcept { return ty * tilesX + tx; }
    // The tile column holding pixel column x, the tile row holding pixel row y (x, y >= 0).
    [[nodiscard]] int column(int x) const noexcept { return x / tileSize; }
    [[nodiscard]] int row(int y) const noexcept { return y / tileSize; }
    // Index of the tile holding pixel (x, y); for a tile's own rectangle, index(r.x0, r.y0)
    // is that tile.
    [[nodiscard]] int indexAt(int x, int y) const noexcept { return index(column(x), row(y)); }
    // The pixels [x0, x1) x [y0, y1) of the tile in column tx, row ty, cut to the image.
    [[nodiscard]] Rect rect(int tx, int ty) const noexcept {
        return Rect{tx * tileSize, ty * tileSize, std::min(width, (tx + 1) * tileSize),
                    std::min(height, (ty + 1) * tileSize)};
    }
    // The pixels of tile i (row-major index, 0 <= i < count()).
    [[nodiscard]] Rect rect(int i) const noexcept { return rect(i % tilesX, i / tilesX); }

    // body(i, rect(i)) for every tile, tiles in parallel (parallelFor). Each call may write only
    // its own tile's pixels and slot, so the result does not depend on the thread count.
    template <typename Body>
    void parallelForEach(const Body& body) const {
        parallelFor(0, count(), [&](int i) { body(i, rect(i)); });
    }
};

} // namespace sandref
