// Shared helpers of the rasterizer tests: exact scene construction in window coordinates, a
// brute-force reference rasterizer with plain int64 edge functions, and coverage counting.
#pragma once

#include <cstdint>
#include <vector>

#include "sandref/raster/raster.h"

namespace sandref::raster::test {

// A window-space vertex in 24.8 fixed point (y down), exactly what the rasterizer must snap to.
struct FixedVertex {
    std::int64_t x, y;
};

// Fixed-point value of a pixel-centre coordinate: centre of pixel p is p * 256 + 128.
[[nodiscard]] constexpr std::int64_t centre(int p) {
    return std::int64_t{p} * 256 + 128;
}

struct Scene {
    int width = 128, height = 128;
    std::vector<Vec4> clip;
    std::vector<std::uint32_t> indices;
    std::vector<DrawRange> draws;

    // Appends a vertex whose window position is exactly (xFixed, yFixed) / 256 (for power-of-two
    // sizes and w a power of two every step below is exact in float).
    std::uint32_t addVertex(std::int64_t xFixed, std::int64_t yFixed, float depth = 0.5f,
                            float w = 1.0f) {
        const double xn = static_cast<double>(xFixed) / 256.0 / width * 2.0 - 1.0;
        const double yn = 1.0 - static_cast<double>(yFixed) / 256.0 / height * 2.0;
        const double zn = static_cast<double>(depth) * 2.0 - 1.0;
        const double wd = w;
        clip.emplace_back(static_cast<float>(xn * wd), static_cast<float>(yn * wd),
                          static_cast<float>(zn * wd), w);
        return static_cast<std::uint32_t>(clip.size() - 1);
    }
    void addTriangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
        indices.insert(indices.end(), {a, b, c});
    }
    [[nodiscard]] std::uint32_t triangleCount() const {
        return static_cast<std::uint32_t>(indices.size() / 3);
    }
    // One draw covering everything with the given cull mode (replaces existing draws).
    void singleDraw(CullMode cull = CullMode::None) {
        draws = {DrawRange{0, triangleCount(), cull}};
    }

    [[nodiscard]] DrawInput input(int tileSize = 64, FillRule rule = FillRule::TopLeft) const {
        DrawInput in;
        in.width = width;
        in.height = height;
        in.tileSize = tileSize;
        in.fillRule = rule;
        in.clipPositions = clip;
        in.indices = indices;
        in.draws = draws;
        return in;
    }
};

// Reference coverage test by symbolic perturbation: a sample on an edge counts as inside iff
// the sample moved to (x + eps, y + eps^2) (TopLeft) or (x + eps, y - eps^2) (BottomLeft) is
// strictly inside, for an infinitesimal eps. Works for either winding; zero area covers nothing.
[[nodiscard]] inline bool referenceCovers(const FixedVertex (&v)[3], std::int64_t cx,
                                          std::int64_t cy, FillRule rule = FillRule::TopLeft) {
    const std::int64_t area =
        (v[1].x - v[0].x) * (v[2].y - v[0].y) - (v[1].y - v[0].y) * (v[2].x - v[0].x);
    if (area == 0) {
        return false;
    }
    const std::int64_t sign = area > 0 ? 1 : -1;
    for (int i = 0; i < 3; ++i) {
        const FixedVertex& a = v[i];
        const FixedVertex& b = v[(i + 1) % 3];
        // Orientation of (a, b, p) and its derivatives along x and y, made positive inside.
        const std::int64_t e = sign * ((b.x - a.x) * (cy - a.y) - (b.y - a.y) * (cx - a.x));
        const std::int64_t dEdx = sign * (-(b.y - a.y));
        const std::int64_t dEdy = sign * (b.x - a.x);
        const std::int64_t dEdyPerturbed = rule == FillRule::TopLeft ? dEdy : -dEdy;
        if (e > 0)
            continue;
        if (e < 0)
            return false;
        if (dEdx > 0)
            continue;
        if (dEdx < 0)
            return false;
        if (dEdyPerturbed > 0)
            continue;
        return false;
    }
    return true;
}

// Per-pixel count of how many triangles of `scene` cover it, rasterizing each triangle alone
// (the visibility buffer keeps one writer, so overlaps are only visible this way).
[[nodiscard]] inline std::vector<int>
coverageCounts(const Scene& scene, FillRule rule = FillRule::TopLeft, int tileSize = 32) {
    std::vector<int> count(static_cast<std::size_t>(scene.width) * scene.height, 0);
    for (std::uint32_t t = 0; t < scene.triangleCount(); ++t) {
        Scene one;
        one.width = scene.width;
        one.height = scene.height;
        one.clip = scene.clip;
        one.indices.assign(scene.indices.begin() + 3 * t, scene.indices.begin() + 3 * t + 3);
        one.singleDraw(CullMode::None);
        const RasterResult r = rasterize(one.input(tileSize, rule));
        for (std::size_t i = 0; i < count.size(); ++i) {
            count[i] += r.vis.triangle[i] != kNoTriangle ? 1 : 0;
        }
    }
    return count;
}

} // namespace sandref::raster::test
