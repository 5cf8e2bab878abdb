// The tile rasterizer's per-pixel work on SIMD lanes (src/raster/tile_raster.cpp): every SIMD
// target this machine runs writes the same visibility and depth bits, and those equal a
// per-pixel reference built from the public pieces (the snapped vertices with the symbolic
// fill rule of raster_test_util.h, and evalPixel's depth), on overlapping random triangles of
// every size and depth (32-bit and 64-bit edges), with tile sizes that cut blocks to every
// width from 1 to 8.
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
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

namespace {

// Every field of two set-up triangles, floats by their bits.
bool sameTriangle(const SetupTriangle& a, const SetupTriangle& b) {
    bool same = a.sourceTriangle == b.sourceTriangle && a.area2 == b.area2 &&
                a.frontFacing == b.frontFacing && a.pixelBounds.x0 == b.pixelBounds.x0 &&
                a.pixelBounds.y0 == b.pixelBounds.y0 && a.pixelBounds.x1 == b.pixelBounds.x1 &&
                a.pixelBounds.y1 == b.pixelBounds.y1 &&
                std::bit_cast<std::uint64_t>(a.zdx) == std::bit_cast<std::uint64_t>(b.zdx) &&
                std::bit_cast<std::uint64_t>(a.zdy) == std::bit_cast<std::uint64_t>(b.zdy);
    for (int k = 0; k < 3; ++k) {
        same = same && a.x[k] == b.x[k] && a.y[k] == b.y[k] &&
               sandref::test::sameBits(a.z[k], b.z[k]) &&
               sandref::test::sameBits(a.invW[k], b.invW[k]);
        for (int c = 0; c < 3; ++c) {
            same = same && sandref::test::sameBits(a.srcWeights[k][c], b.srcWeights[k][c]);
        }
        same = same &&
               std::bit_cast<std::uint64_t>(a.lc[k]) == std::bit_cast<std::uint64_t>(b.lc[k]) &&
               std::bit_cast<std::uint64_t>(a.la[k]) == std::bit_cast<std::uint64_t>(b.la[k]) &&
               std::bit_cast<std::uint64_t>(a.lb[k]) == std::bit_cast<std::uint64_t>(b.lb[k]);
    }
    return same;
}

// Clip-space vertices of every kind the vertex stage tells apart: inside the view, beyond a
// view plane but inside the guard band, beyond a guard-band plane or near/far (clipped), w <= 0,
// the clip-space origin, NaN and infinities, huge values, and positions on the half-subpixel
// ties of the snap.
std::vector<Vec4> vertexKinds(std::mt19937& rng, int width, int height, std::size_t count) {
    const float kNaN = std::numeric_limits<float>::quiet_NaN();
    const float kInf = std::numeric_limits<float>::infinity();
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f), wide(-3.0f, 3.0f);
    std::uniform_real_distribution<float> wPos(0.05f, 20.0f);
    std::uniform_int_distribution<int> kind(0, 11), px(-40, width + 40), py(-40, height + 40);
    std::vector<Vec4> v;
    for (std::size_t i = 0; i < count; ++i) {
        const float w = wPos(rng);
        switch (kind(rng)) {
        case 0:
        case 1:
        case 2: v.emplace_back(unit(rng) * w, unit(rng) * w, unit(rng) * w, w); break;
        case 3: v.emplace_back(wide(rng) * w, wide(rng) * w, unit(rng) * w, w); break;
        case 4: v.emplace_back(unit(rng) * w * 4000.0f, unit(rng) * w, unit(rng) * w, w); break;
        case 5: v.emplace_back(unit(rng) * w, unit(rng) * w, wide(rng) * w, w); break;
        case 6: v.emplace_back(unit(rng), unit(rng), unit(rng), -w); break;
        case 7: v.emplace_back(0.0f, 0.0f, 0.0f, i % 2 == 0 ? 0.0f : -0.0f); break;
        case 8: {
            const float bad[] = {kNaN, kInf, -kInf};
            Vec4 p(unit(rng), unit(rng), unit(rng), 1.0f);
            p[static_cast<int>(i % 4)] = bad[i % 3];
            v.push_back(p);
            break;
        }
        case 9: v.emplace_back(1e30f * unit(rng), -1e30f, unit(rng), 1.0f); break;
        default: {
            // window x, y on a tie (k + 1/2) / 256 px at w = 1 (exact in float for these sizes)
            const double x =
                px(rng) + (2 * std::uniform_int_distribution<int>(0, 255)(rng) + 1) / 512.0;
            const double y =
                py(rng) + (2 * std::uniform_int_distribution<int>(0, 255)(rng) + 1) / 512.0;
            v.emplace_back(static_cast<float>(x / width * 2.0 - 1.0),
                           static_cast<float>(1.0 - y / height * 2.0), 0.25f * unit(rng), 1.0f);
            break;
        }
        }
    }
    return v;
}

} // namespace

TEST_CASE("setup: every SIMD target sets up the same triangles and counts alike",
          "[raster][simd][setup]") {
    const std::uint32_t seed = GENERATE(11u, 12u, 13u);
    const auto interp = GENERATE(Interpolation::Snapped, Interpolation::Unsnapped);
    INFO("seed " << seed);
    std::mt19937 rng(seed);
    Scene s;
    s.width = 256; // powers of two: the tie positions above are exact
    s.height = 128;
    s.clip = vertexKinds(rng, s.width, s.height, 301); // not a multiple of any lane count
    std::uniform_int_distribution<std::uint32_t> pick(0, 300);
    for (int t = 0; t < 997; ++t) {
        s.addTriangle(pick(rng), pick(rng), pick(rng));
    }
    s.draws = {DrawRange{0, 600, CullMode::None}, DrawRange{600, 397, CullMode::Back}};
    DrawInput in = s.input(32);
    in.interpolation = interp;
    std::vector<RasterResult> results;
    std::vector<std::string> names;
    sandref::test::forEachSimdTarget([&](const SimdTarget& target) {
        results.push_back(rasterize(in));
        names.push_back(target.name);
    });
    const RasterResult& ref = results.front();
    // Every kind of verdict occurs, so each path of the vertex stage and the triage runs.
    CHECK(ref.stats.dropped > 0);
    CHECK(ref.stats.outside > 0);
    CHECK(ref.stats.clipped > 0);
    CHECK(ref.stats.culled > 0);
    CHECK(ref.stats.degenerate > 0);
    CHECK(ref.stats.setup > 100);
    for (std::size_t r = 1; r < results.size(); ++r) {
        INFO("target " << names[r] << " against " << names[0]);
        const RasterResult& got = results[r];
        CHECK(got.stats.dropped == ref.stats.dropped);
        CHECK(got.stats.outside == ref.stats.outside);
        CHECK(got.stats.clipped == ref.stats.clipped);
        CHECK(got.stats.culled == ref.stats.culled);
        CHECK(got.stats.degenerate == ref.stats.degenerate);
        REQUIRE(got.triangles.size() == ref.triangles.size());
        std::size_t differ = 0;
        for (std::size_t t = 0; t < ref.triangles.size(); ++t) {
            differ += sameTriangle(got.triangles[t], ref.triangles[t]) ? 0 : 1;
        }
        CHECK(differ == 0);
        CHECK(got.vis.triangle == ref.vis.triangle);
    }
}

TEST_CASE("setup: a vertex projects to the same bits on the unclipped and the clipped path",
          "[raster][simd][setup][clip]") {
    // Triangle A = (v, a, b) needs no clipping: v's screen values come from the vertex stage.
    // Triangle B = (v, c, d) has c behind the near plane: the clipper keeps v as the polygon's
    // first vertex (weights exactly (1, 0, 0)) and projects it itself. Both must hold the same
    // snapped position, depth and 1/w for v, on every target.
    // Every other v lies on a tie of the snap, (k + 1/2) / 256 px along x and y (exact: w is
    // a power of two and so are the image sizes).
    std::mt19937 rng(21);
    std::uniform_real_distribution<float> unit(-0.9f, 0.9f), wPos(0.2f, 8.0f);
    std::uniform_int_distribution<int> px(10, 240), py(10, 110), sub(0, 255), wExp(-1, 3);
    Scene s;
    s.width = 256;
    s.height = 128;
    for (int i = 0; i < 150; ++i) {
        float w = wPos(rng);
        const std::uint32_t v = static_cast<std::uint32_t>(s.clip.size());
        if (i % 2 == 0) {
            w = std::ldexp(1.0f, wExp(rng));
            const double x = px(rng) + (2 * sub(rng) + 1) / 512.0;
            const double y = py(rng) + (2 * sub(rng) + 1) / 512.0;
            const double wd = w;
            s.clip.emplace_back(static_cast<float>((x / s.width * 2.0 - 1.0) * wd),
                                static_cast<float>((1.0 - y / s.height * 2.0) * wd), unit(rng) * w,
                                w);
        } else {
            s.clip.emplace_back(unit(rng) * w, unit(rng) * w, unit(rng) * w, w);
        }
        // a and b: a large triangle with v (both windings are kept: no culling)
        s.clip.emplace_back(s.clip[v].x + 0.3f * w, s.clip[v].y, s.clip[v].z, w);
        s.clip.emplace_back(s.clip[v].x, s.clip[v].y + 0.3f * w, s.clip[v].z, w);
        // c behind the near plane, d in front of it
        s.clip.emplace_back(s.clip[v].x + 0.2f * w, s.clip[v].y - 0.2f * w, -2.0f * w, w);
        s.clip.emplace_back(s.clip[v].x - 0.3f * w, s.clip[v].y, s.clip[v].z, w);
        s.addTriangle(v, v + 1, v + 2);
        s.addTriangle(v, v + 3, v + 4);
    }
    s.singleDraw(CullMode::None);
    sandref::test::forEachSimdTarget([&](const SimdTarget&) {
        const RasterResult r = rasterize(s.input());
        CHECK(r.stats.clipped == 150);
        // v's values per source triangle: the set-up vertex with weights (1, 0, 0)
        struct Seen {
            bool found = false;
            std::int32_t x = 0, y = 0;
            float z = 0.0f, invW = 0.0f;
        };
        std::vector<Seen> seen(300);
        std::size_t mismatches = 0, compared = 0;
        for (const SetupTriangle& t : r.triangles) {
            for (int k = 0; k < 3; ++k) {
                if (t.srcWeights[k] != Vec3(1.0f, 0.0f, 0.0f)) {
                    continue;
                }
                Seen& e = seen[t.sourceTriangle];
                e = Seen{true, t.x[k], t.y[k], t.z[k], t.invW[k]};
            }
        }
        for (std::size_t i = 0; i < 150; ++i) {
            const Seen& a = seen[2 * i];
            const Seen& b = seen[2 * i + 1];
            if (!a.found || !b.found) {
                continue; // a piece outside the viewport was not set up
            }
            ++compared;
            mismatches += a.x == b.x && a.y == b.y && sandref::test::sameBits(a.z, b.z) &&
                                  sandref::test::sameBits(a.invW, b.invW)
                              ? 0
                              : 1;
        }
        CHECK(compared > 120);
        CHECK(mismatches == 0);
    });
}
