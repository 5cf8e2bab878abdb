// Private pieces shared by the rasterizer's stages (setup, binning, tile rasterization).
// Fixed-point conventions: window coordinates in 24.8, y down; the centre of pixel p lies at
// p * 256 + 128. See docs/rasterizer.md for the bit budget of every quantity below.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "sandref/core/tiles.h"
#include "sandref/raster/raster.h"

namespace sandref::raster::detail {

// Integer edge functions of one set-up triangle in the "pixel-index" form
//   e_i(px, py) = a[i] * px + b[i] * py + c[i],
// with e_i >= 0  <=>  the centre of pixel (px, py) passes edge i under the fill rule. It is
// derived from the exact 24.8 edge function E_i at the centre (x*256+128, y*256+128):
//   E_i - bias_i = 256 * (a*px + b*py) + k,  k = 128*(a+b) + C_i - bias_i,
// and since a*px + b*py is an integer, E_i - bias_i >= 0 <=> a*px + b*py + floor(k/256) >= 0.
// Edge i runs from vertex i+1 to vertex i+2 (mod 3); with area2 > 0 the interior is e >= 0.
struct EdgeSet {
    std::int64_t a[3], b[3], c[3];
};

// Whether edge (a, b) owns the samples exactly on it: top-left (y down) means a left edge
// (interior to its right, a > 0) or a horizontal edge with the interior below (a == 0, b > 0);
// bottom-left swaps the horizontal case.
[[nodiscard]] inline bool ownsEdge(std::int64_t a, std::int64_t b, FillRule rule) noexcept {
    if (a != 0) {
        return a > 0;
    }
    return rule == FillRule::TopLeft ? b > 0 : b < 0;
}

[[nodiscard]] inline EdgeSet makeEdges(const SetupTriangle& t, FillRule rule) noexcept {
    EdgeSet e{};
    for (int i = 0; i < 3; ++i) {
        const int i1 = (i + 1) % 3;
        const int i2 = (i + 2) % 3;
        const std::int64_t ax = t.x[i1], ay = t.y[i1], bx = t.x[i2], by = t.y[i2];
        const std::int64_t a = ay - by;
        const std::int64_t b = bx - ax;
        const std::int64_t cFixed = -(a * ax + b * ay);
        const std::int64_t bias = ownsEdge(a, b, rule) ? 0 : 1; // exclusive edges need E >= 1
        const std::int64_t k = 128 * (a + b) + cFixed - bias;
        e.a[i] = a;
        e.b[i] = b;
        e.c[i] = k >> 8; // arithmetic shift = floor division by 256 (C++20 semantics)
    }
    return e;
}

[[nodiscard]] inline std::int64_t edgeAt(const EdgeSet& e, int i, int px, int py) noexcept {
    return e.a[i] * px + e.b[i] * py + e.c[i];
}

// Depth plane, evaluated in double in this fixed order (the tile loop and evalDepth share it):
//   row = z0 + zdy * (py - y0);  depth = float(clamp(row + zdx * (px - x0), 0, 1)).
// Both differences are exact, so the only roundings are the two products and two sums.
[[nodiscard]] inline double depthRow(const SetupTriangle& t, int py) noexcept {
    return static_cast<double>(t.z[0]) + t.zdy * (static_cast<double>(py) - pixelCoord(t.y[0]));
}

// `dx` must equal px - x0 (exact either way).
[[nodiscard]] inline float depthFromOffset(const SetupTriangle& t, double row, double dx) noexcept {
    const double d = row + t.zdx * dx;
    // Window depth is defined on [0, 1]; rounding (or extrapolation at helper pixels) may step
    // just outside, and GL clamps window z to the depth range.
    return static_cast<float>(std::clamp(d, 0.0, 1.0));
}

[[nodiscard]] inline float depthInRow(const SetupTriangle& t, double row, int px) noexcept {
    return depthFromOffset(t, row, static_cast<double>(px) - pixelCoord(t.x[0]));
}

// Per-source-triangle counters of the setup stage (summed over chunks in a fixed order).
struct SetupCounters {
    std::uint64_t culled = 0, clipped = 0, outside = 0, degenerate = 0, dropped = 0;
};

// Stage 1: clip, project, snap, cull and set up every triangle of `input` in submission order.
void setupTriangles(const DrawInput& input, std::vector<SetupTriangle>& out,
                    SetupCounters& counters);

// Stage 2: per-tile lists of set-up triangle indices in submission order, as one flat array
// `items` with tile t owning items[start[t], start[t + 1]).
struct TileBins {
    TileGrid grid;
    std::vector<std::uint32_t> start; // grid.count() + 1 offsets
    std::vector<std::uint32_t> items;
};

void binTriangles(const DrawInput& input, const std::vector<SetupTriangle>& tris, TileBins& bins);

// Stage 3: rasterizes the triangles of one tile (list in submission order) into vis.
// Returns the number of pixels of the tile that end up covered.
std::uint64_t rasterizeTile(const Rect& tile, const std::uint32_t* ids, std::size_t count,
                            const std::vector<SetupTriangle>& tris, FillRule rule, VisBuffer& vis);

} // namespace sandref::raster::detail
