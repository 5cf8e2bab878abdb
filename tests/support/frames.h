// Walking a prepared frame in the tests: every pixel the rasterizer covered, with its triangle.
#pragma once

#include <cstddef>
#include <cstdint>

#include "sandref/passes/frame.h"

namespace sandref::test {

// f(x, y, tri) for every covered pixel of `pf`'s visibility buffer, rows top to bottom; returns
// how many there were.
template <typename F>
int forEachCoveredPixel(const PreparedFrame& pf, F&& f) {
    const raster::VisBuffer& vis = pf.raster.vis;
    int covered = 0;
    for (int y = 0; y < vis.height; ++y) {
        for (int x = 0; x < vis.width; ++x) {
            const std::uint32_t tri =
                vis.triangle[static_cast<std::size_t>(y) * static_cast<std::size_t>(vis.width) +
                             static_cast<std::size_t>(x)];
            if (tri != raster::kNoTriangle) {
                f(x, y, tri);
                ++covered;
            }
        }
    }
    return covered;
}

} // namespace sandref::test
