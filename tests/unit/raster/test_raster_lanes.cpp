// The tile rasterizer's per-pixel work on SIMD lanes (src/raster/tile_raster.cpp): every SIMD
// target this machine runs writes the same visibility and depth bits, and those equal a
// per-pixel reference built from the public pieces (the snapped vertices with the symbolic
// fill rule of raster_test_util.h, and evalPixel's depth), on overlapping random triangles of
// every size and depth (32-bit and 64-bit edges), with tile sizes that cut blocks to every
// width from 1 to 8.
#include <cstdint>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "raster_test_util.h"
#include "support/bits.h"
#include "support/simd.h"

using namespace sandref;
using namespace sandref::raster;
using namespace sandref::raster::test;

namespace {

// Random overlapping triangles: sub-pixel slivers to half-image ones, random depths, both
// windings (no culling), some vertices on pixel centres; and a few huge ones.
Scene randomScene(std::uint32_t seed) {
    std::mt19937 rng(seed);
    Scene s;
    s.width = 97; // odd: partial blocks at the right edge of every tile row
    s.height = 61;
    std::uniform_int_distribution<std::int64_t> px(-8 * 256, 105 * 256), py(-8 * 256, 69 * 256);
    std::uniform_int_distribution<std::int64_t> near(-6 * 256, 6 * 256), big(-40 * 256, 40 * 256);
    std::uniform_real_distribution<float> depth(0.05f, 0.95f);
    std::uniform_int_distribution<int> kind(0, 9);
    for (int t = 0; t < 300; ++t) {
        const std::int64_t cx = px(rng), cy = py(rng);
        const bool large = kind(rng) == 0;
        std::uint32_t v[3];
        for (std::uint32_t& k : v) {
            std::int64_t x = cx + (large ? big(rng) : near(rng));
            std::int64_t y = cy + (large ? big(rng) : near(rng));
            if (kind(rng) == 1) { // onto a pixel centre: samples exactly on edges
                x = ((x >> 8) << 8) + 128;
                y = ((y >> 8) << 8) + 128;
            }
            k = s.addVertex(x, y, depth(rng));
        }
        s.addTriangle(v[0], v[1], v[2]);
    }
    // Triangles spanning more than 1024 px (2^18 in 24.8): the tile stage's 64-bit edges, which
    // keep the scalar loop. Their vertices lie far outside the 97x61 image, so each covers
    // much of it, at random depths among the others.
    std::uniform_int_distribution<std::int64_t> far(1100 * 256, 2500 * 256);
    std::uniform_int_distribution<int> sign(0, 1);
    for (int t = 0; t < 12; ++t) {
        std::uint32_t v[3];
        for (std::uint32_t& k : v) {
            const std::int64_t x = 48 * 256 + (sign(rng) ? far(rng) : -far(rng));
            const std::int64_t y = 30 * 256 + (sign(rng) ? far(rng) : -far(rng));
            k = s.addVertex(x, y, depth(rng));
        }
        s.addTriangle(v[0], v[1], v[2]);
    }
    s.singleDraw(CullMode::None);
    return s;
}

} // namespace

TEST_CASE("tile raster: every SIMD target writes the per-pixel reference's bits",
          "[raster][simd]") {
    const std::uint32_t seed = GENERATE(1u, 2u, 3u);
    const int tileSize = GENERATE(13, 24, 64);
    INFO("seed " << seed << " tile " << tileSize);
    const Scene s = randomScene(seed);
    for (const FillRule rule : {FillRule::TopLeft, FillRule::BottomLeft}) {
        INFO("rule " << (rule == FillRule::TopLeft ? "topLeft" : "bottomLeft"));
        const RasterResult ref = rasterize(s.input(tileSize, rule));
        // The reference: every set-up triangle in submission order at every pixel centre, the
        // fill rule by symbolic perturbation, evalPixel's depth, the LESS test from the far plane.
        std::vector<std::uint32_t> tri(static_cast<std::size_t>(s.width) * s.height, kNoTriangle);
        std::vector<float> depth(tri.size(), 1.0f);
        for (std::uint32_t id = 0; id < ref.triangles.size(); ++id) {
            const SetupTriangle& t = ref.triangles[id];
            const FixedVertex v[3] = {{t.x[0], t.y[0]}, {t.x[1], t.y[1]}, {t.x[2], t.y[2]}};
            for (int y = t.pixelBounds.y0; y < t.pixelBounds.y1; ++y) {
                for (int x = t.pixelBounds.x0; x < t.pixelBounds.x1; ++x) {
                    if (!referenceCovers(v, centre(x), centre(y), rule)) {
                        continue;
                    }
                    const std::size_t i = static_cast<std::size_t>(y) * s.width + x;
                    const float d = evalPixel(t, x, y).depth;
                    if (d < depth[i]) {
                        depth[i] = d;
                        tri[i] = id;
                    }
                }
            }
        }
        std::size_t covered = 0;
        for (const std::uint32_t t : tri) {
            covered += t != kNoTriangle ? 1u : 0u;
        }
        CHECK(covered > tri.size() / 2);
        CHECK(ref.triangles.size() > 200);
        sandref::test::forEachSimdTarget([&](const SimdTarget&) {
            const RasterResult r = rasterize(s.input(tileSize, rule));
            CHECK(std::vector<std::uint32_t>(r.vis.triangle.begin(), r.vis.triangle.end()) == tri);
            CHECK(sandref::test::sameBits(r.vis.depth, depth));
        });
    }
}
