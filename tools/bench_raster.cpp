// Rasterizer benchmark: a 256x256-cell wavy terrain (131072 triangles) seen by a perspective
// camera at 1920x1080; prints the median of 7 runs of each stage. Built with the project:
//   cmake --build --preset release --target bench_raster && build/release/bench_raster
// Options: bench_raster [tileSize] [threads]  (defaults 64 and all cores).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "sandref/core/parallel.h"
#include "sandref/raster/raster.h"

using namespace sandref;

namespace {

constexpr int kCells = 256;
constexpr int kWidth = 1920, kHeight = 1080;
constexpr int kRuns = 7;

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

} // namespace

int main(int argc, char** argv) {
    const int tileSize = argc > 1 ? std::atoi(argv[1]) : 64;
    const ThreadLimit limit(argc > 2 ? std::atoi(argv[2]) : 0);
    // Terrain over [-64, 64]^2 metres, heights from a few sine waves.
    const float extent = 128.0f;
    std::vector<Vec3> world;
    world.reserve((kCells + 1) * (kCells + 1));
    for (int j = 0; j <= kCells; ++j) {
        for (int i = 0; i <= kCells; ++i) {
            const float x = (static_cast<float>(i) / kCells - 0.5f) * extent;
            const float z = (static_cast<float>(j) / kCells - 0.5f) * extent;
            const float h = 2.0f * std::sin(0.11f * x) * std::cos(0.07f * z) +
                            0.6f * std::sin(0.37f * x + 0.23f * z) + 0.25f * std::cos(0.9f * z);
            world.emplace_back(x, h, z);
        }
    }
    std::vector<std::uint32_t> indices;
    for (int j = 0; j < kCells; ++j) {
        for (int i = 0; i < kCells; ++i) {
            const auto v = static_cast<std::uint32_t>(j * (kCells + 1) + i);
            const std::uint32_t r = v + 1, d = v + kCells + 1, dr = d + 1;
            // Counter-clockwise seen from above (+y) with the camera looking down.
            indices.insert(indices.end(), {v, d, r, r, d, dr});
        }
    }
    const glm::mat4 proj =
        glm::perspective(glm::radians(60.0f), float(kWidth) / kHeight, 0.1f, 500.0f);
    const glm::mat4 view = glm::lookAt(glm::vec3(0.0f, 18.0f, 70.0f), glm::vec3(0.0f, 0.0f, 10.0f),
                                       glm::vec3(0.0f, 1.0f, 0.0f));
    const glm::mat4 mvp = proj * view;
    std::vector<Vec4> clip;
    clip.reserve(world.size());
    for (const Vec3& p : world) {
        clip.push_back(mvp * Vec4(p, 1.0f));
    }
    const raster::DrawRange draw{0, static_cast<std::uint32_t>(indices.size() / 3),
                                 raster::CullMode::Back};
    raster::DrawInput in;
    in.width = kWidth;
    in.height = kHeight;
    in.tileSize = tileSize;
    in.clipPositions = clip;
    in.indices = indices;
    in.draws = std::span<const raster::DrawRange>(&draw, 1);

    // Fresh results: every call allocates (and page-faults) its output buffers, as a one-frame
    // render does. Reused results: rasterizeInto keeps the capacity, as an animation would.
    std::vector<double> fresh, setup, binning, rast, total;
    raster::RasterStats st;
    for (int r = 0; r < kRuns + 1; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        const raster::RasterResult res = raster::rasterize(in);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
        if (r > 0)
            fresh.push_back(ms); // run 0 warms up TBB's threads
    }
    raster::RasterResult res;
    for (int r = 0; r < kRuns + 1; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        raster::rasterizeInto(in, res);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
        if (r == 0) {
            continue; // run 0 allocates the reused buffers
        }
        setup.push_back(res.stats.setupMs);
        binning.push_back(res.stats.binningMs);
        rast.push_back(res.stats.rasterMs);
        total.push_back(ms);
        st = res.stats;
    }
    std::printf(
        "triangles in %llu, setup %llu, culled %llu, clipped %llu, outside %llu, "
        "degenerate %llu, binned %llu, tiles %llu, pixels covered %llu\n",
        static_cast<unsigned long long>(st.trianglesIn), static_cast<unsigned long long>(st.setup),
        static_cast<unsigned long long>(st.culled), static_cast<unsigned long long>(st.clipped),
        static_cast<unsigned long long>(st.outside), static_cast<unsigned long long>(st.degenerate),
        static_cast<unsigned long long>(st.binned),
        static_cast<unsigned long long>(st.tilesNonEmpty),
        static_cast<unsigned long long>(st.pixelsCovered));
    std::printf("tile %d, median of %d runs: rasterize() with fresh buffers %.2f ms; "
                "rasterizeInto(): setup %.2f ms, binning %.2f ms, raster %.2f ms, total %.2f ms\n",
                tileSize, kRuns, median(fresh), median(setup), median(binning), median(rast),
                median(total));
    return 0;
}
