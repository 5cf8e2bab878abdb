// Pipeline: robustness counters, culling, binning, tile callbacks, determinism, validation.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <random>
#include <set>
#include <utility>

#include <catch2/catch.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <tbb/global_control.h>

#include "raster_test_util.h"
#include "sandref/core/error.h"

using namespace sandref;
using namespace sandref::raster;
using namespace sandref::raster::test;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// A triangle given directly in clip space (w = 1 unless stated).
void addClipTriangle(Scene& s, Vec4 a, Vec4 b, Vec4 c) {
    s.clip.insert(s.clip.end(), {a, b, c});
    const auto n = static_cast<std::uint32_t>(s.clip.size());
    s.addTriangle(n - 3, n - 2, n - 1);
}

// Separating-axis test of the closed triangle against the square |p - c| <= h (fixed units):
// the box axes compare bounding boxes, each triangle edge needs one square corner inside it.
bool triangleMeetsSquare(const FixedVertex (&v)[3], std::int64_t cx, std::int64_t cy,
                         std::int64_t h) {
    const std::int64_t minX = std::min({v[0].x, v[1].x, v[2].x}),
                       maxX = std::max({v[0].x, v[1].x, v[2].x});
    const std::int64_t minY = std::min({v[0].y, v[1].y, v[2].y}),
                       maxY = std::max({v[0].y, v[1].y, v[2].y});
    if (maxX < cx - h || minX > cx + h || maxY < cy - h || minY > cy + h)
        return false;
    const std::int64_t area =
        (v[1].x - v[0].x) * (v[2].y - v[0].y) - (v[1].y - v[0].y) * (v[2].x - v[0].x);
    const std::int64_t sign = area > 0 ? 1 : -1;
    for (int i = 0; i < 3; ++i) {
        const FixedVertex& a = v[i];
        const FixedVertex& b = v[(i + 1) % 3];
        bool anyInside = false;
        for (const std::int64_t qx : {cx - h, cx + h})
            for (const std::int64_t qy : {cy - h, cy + h})
                anyInside |= sign * ((b.x - a.x) * (qy - a.y) - (b.y - a.y) * (qx - a.x)) >= 0;
        if (!anyInside)
            return false;
    }
    return true;
}

std::uint64_t countCovered(const RasterResult& r) {
    return static_cast<std::uint64_t>(
        std::count_if(r.vis.triangle.begin(), r.vis.triangle.end(),
                      [](std::uint32_t t) { return t != kNoTriangle; }));
}

} // namespace

TEST_CASE("robustness: degenerate, collapsed and sliver triangles", "[raster][robust]") {
    Scene s;
    std::vector<FixedVertex> fv;
    auto tri = [&](FixedVertex a, FixedVertex b, FixedVertex c) {
        fv.insert(fv.end(), {a, b, c});
        s.addTriangle(s.addVertex(a.x, a.y), s.addVertex(b.x, b.y), s.addVertex(c.x, c.y));
    };
    tri({centre(10), centre(10)}, {centre(20), centre(20)}, {centre(30), centre(30)}); // collinear
    // Three points within 1/1024 px of each other all snap to one 24.8 position: zero area.
    Scene collapsed;
    collapsed.clip.emplace_back(static_cast<float>(10.5 / 64.0 - 1.0), 0.5f, 0.0f, 1.0f);
    collapsed.clip.emplace_back(static_cast<float>((10.5 + 0.1 / 256.0) / 64.0 - 1.0), 0.5f, 0.0f,
                                1.0f);
    collapsed.clip.emplace_back(static_cast<float>(10.5 / 64.0 - 1.0), 0.5f + 0.2f / 256.0f / 64.0f,
                                0.0f, 1.0f);
    collapsed.addTriangle(0, 1, 2);
    collapsed.singleDraw();
    const RasterResult rc = rasterize(collapsed.input());
    CHECK(rc.stats.degenerate == 1);
    CHECK(rc.stats.setup == 0);
    CHECK(rc.stats.binned == 0);
    CHECK(rc.stats.tilesNonEmpty == 0);

    // A sliver 90 px long and 1/256 px high, through a row of pixel centres.
    tri({centre(10), centre(40)}, {centre(100), centre(40) + 1}, {centre(55), centre(40) + 1});
    s.singleDraw();
    const RasterResult r = rasterize(s.input());
    CHECK(r.stats.degenerate == 1);
    CHECK(r.stats.setup == 1);
    const FixedVertex sliver[3] = {fv[3], fv[4], fv[5]};
    std::uint64_t expected = 0;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            const bool ref = referenceCovers(sliver, centre(x), centre(y));
            expected += ref ? 1 : 0;
            REQUIRE((r.vis.triangle[static_cast<std::size_t>(y) * s.width + x] != kNoTriangle) ==
                    ref);
        }
    CHECK(r.stats.pixelsCovered == expected);
    for (std::size_t i = 0; i < r.vis.triangle.size(); ++i) {
        if (r.vis.triangle[i] == kNoTriangle)
            continue;
        const PixelEval e = evalPixel(r.triangles[0], int(i % 128), int(i / 128));
        REQUIRE(std::isfinite(e.weights.x));
        REQUIRE(std::isfinite(e.weights.y));
        REQUIRE(std::isfinite(e.depth));
    }
}

TEST_CASE("robustness: NaN/Inf vertices are dropped, outside triangles counted",
          "[raster][robust]") {
    Scene s;
    const Vec4 a(-0.5f, -0.5f, 0.0f, 1.0f), b(0.5f, -0.5f, 0.0f, 1.0f), c(0.0f, 0.5f, 0.0f, 1.0f);
    addClipTriangle(s, a, b, c);                                                          // visible
    addClipTriangle(s, Vec4(kNaN, 0.0f, 0.0f, 1.0f), b, c);                               // dropped
    addClipTriangle(s, a, Vec4(0.0f, 0.0f, 0.0f, kInf), c);                               // dropped
    addClipTriangle(s, a, b, Vec4(0.0f, 0.0f, -kInf, 1.0f));                              // dropped
    addClipTriangle(s, a + Vec4(3, 0, 0, 0), b + Vec4(3, 0, 0, 0), c + Vec4(3, 0, 0, 0)); // x > w
    addClipTriangle(s, Vec4(0, 0, 2, 1), Vec4(1, 0, 3, 1), Vec4(0, 1, 2, 1)); // beyond far
    // Behind the camera: w < 0 and z < -w for every vertex.
    addClipTriangle(s, Vec4(0, 0, 0.5f, -1), Vec4(0.5f, 0, 0.5f, -1), Vec4(0, 0.5f, 0.5f, -1));
    // Starts 0.4 px left of the right viewport border, so no plane rejects it, but its snapped
    // bounds contain no pixel centre of the viewport (the last one is at x = 127.5).
    s.addTriangle(s.addVertex(32666, centre(10)), s.addVertex(130 * 256, centre(10)),
                  s.addVertex(129 * 256, centre(30)));
    // A vertex at the clip-space origin (on every plane at once) has no projection.
    addClipTriangle(s, Vec4(0, 0, 0, 0), b, c);
    s.singleDraw();
    const RasterResult r = rasterize(s.input());
    CHECK(r.stats.trianglesIn == 9);
    CHECK(r.stats.dropped == 3);
    CHECK(r.stats.outside == 4);
    CHECK(r.stats.degenerate == 1);
    CHECK(r.stats.setup == 1);
    CHECK(r.stats.clipped == 0);
    CHECK(r.triangles[0].sourceTriangle == 0);
}

TEST_CASE("robustness: huge coordinates beyond the guard band are clipped, not overflowed",
          "[raster][robust][clip]") {
    for (const float big : {1e30f, std::numeric_limits<float>::max(), 3e5f}) {
        Scene s;
        s.width = 96;
        s.height = 64;
        // A triangle that contains the whole viewport.
        addClipTriangle(s, Vec4(-big, -big, 0, 1), Vec4(big, -big, 0, 1), Vec4(0, big, 0, 1));
        s.singleDraw();
        const RasterResult r = rasterize(s.input(16));
        INFO("coordinate " << big);
        CHECK(r.stats.clipped == 1);
        CHECK(r.stats.dropped == 0);
        CHECK(r.stats.degenerate == 0); // fan pieces of the clipped polygon are proper
        CHECK(r.stats.culled == 0);
        CHECK(r.stats.setup >= 1);
        CHECK(r.stats.pixelsCovered == 96u * 64u);
        REQUIRE(countCovered(r) == 96u * 64u);
        CHECK(r.stats.tilesNonEmpty == 6u * 4u);
        for (const SetupTriangle& t : r.triangles) {
            for (int k = 0; k < 3; ++k) {
                // Snapped positions stay inside the guard band (plus the rounding margin).
                REQUIRE(std::abs(t.x[k]) <= (kGuardBandPx + 96 + 64) * kSubpixelScale);
                REQUIRE(std::abs(t.y[k]) <= (kGuardBandPx + 64 + 64) * kSubpixelScale);
            }
        }
        const PixelEval e = evalPixel(r.triangles[r.vis.triangle[0]], 0, 0);
        CHECK(std::isfinite(e.weights.x));
        CHECK_THAT(double(e.weights.x + e.weights.y + e.weights.z), Catch::WithinAbs(1.0, 1e-5));
    }
}

TEST_CASE("culling: back faces are counted and never binned", "[raster][cull]") {
    Scene s;
    s.width = s.height = 64;
    auto tri = [&](int x, int y, bool front) {
        // Small triangles inside one 16x16 tile each; (v, below, right) winds CCW in NDC.
        const std::uint32_t v = s.addVertex(centre(x), centre(y));
        const std::uint32_t below = s.addVertex(centre(x), centre(y + 6));
        const std::uint32_t right = s.addVertex(centre(x + 6), centre(y));
        if (front)
            s.addTriangle(v, below, right);
        else
            s.addTriangle(v, right, below);
    };
    tri(1, 1, true);
    tri(17, 1, false);
    tri(33, 1, true);
    tri(49, 1, false);
    tri(1, 17, true);
    tri(17, 17, false); // in the CullMode::None draw below
    s.draws = {DrawRange{0, 5, CullMode::Back}, DrawRange{5, 1, CullMode::None}};
    const RasterResult r = rasterize(s.input(16));
    CHECK(r.stats.culled == 2);
    CHECK(r.stats.setup == 4);
    CHECK(r.stats.binned == 4);
    CHECK(r.stats.tilesNonEmpty == 4);
    REQUIRE(r.triangles.size() == 4);
    const bool facing[4] = {true, true, true, false};
    const std::uint32_t source[4] = {0, 2, 4, 5};
    for (int k = 0; k < 4; ++k) {
        CHECK(r.triangles[k].frontFacing == facing[k]);
        CHECK(r.triangles[k].sourceTriangle == source[k]);
        CHECK(r.triangles[k].area2 > 0);
    }
    // The unculled back face covers what its front-facing twin covers (21 pixels: the
    // half-open staircase of a 6x6 right triangle: 6 + 5 + 4 + 3 + 2 + 1).
    std::uint64_t backPixels = 0, frontPixels = 0;
    for (int y = 17; y < 24; ++y)
        for (int x = 17; x < 24; ++x)
            backPixels += r.vis.triangle[y * 64 + x] != kNoTriangle;
    for (int y = 1; y < 8; ++y)
        for (int x = 1; x < 8; ++x)
            frontPixels += r.vis.triangle[y * 64 + x] != kNoTriangle;
    CHECK(backPixels == 21);
    CHECK(frontPixels == 21);
}

TEST_CASE("binning: a triangle lands in every tile it covers and only near ones",
          "[raster][binning]") {
    std::mt19937 rng(777);
    constexpr int kW = 200, kH = 150, kTile = 16;
    std::uniform_int_distribution<std::int64_t> px(-20 * 256, (kW + 20) * 256);
    std::uniform_int_distribution<std::int64_t> py(-20 * 256, (kH + 20) * 256);
    std::uniform_int_distribution<std::int64_t> small(-12 * 256, 12 * 256);
    int trials = 0;
    for (int iter = 0; iter < 60; ++iter) {
        FixedVertex v[3];
        v[0] = {px(rng), py(rng)};
        const bool tiny = iter % 2 == 0;
        for (int k = 1; k < 3; ++k) {
            v[k] = tiny ? FixedVertex{v[0].x + small(rng), v[0].y + small(rng)}
                        : FixedVertex{px(rng), py(rng)};
        }
        Scene s;
        s.width = kW;
        s.height = kH;
        s.addTriangle(s.addVertex(v[0].x, v[0].y), s.addVertex(v[1].x, v[1].y),
                      s.addVertex(v[2].x, v[2].y));
        s.singleDraw();
        std::mutex m;
        std::set<std::pair<int, int>> done;
        bool repeated = false; // Catch2 assertions are not thread-safe: check after the call
        const RasterResult r = rasterize(s.input(kTile), [&](const Rect& rect) {
            std::lock_guard<std::mutex> lock(m);
            repeated |= !done.insert({rect.x0 / kTile, rect.y0 / kTile}).second;
        });
        CHECK_FALSE(repeated); // each tile reported once
        if (r.stats.setup == 0)
            continue;
        ++trials;
        // Reference: tiles with a covered pixel (exact) and tiles with a pixel whose square of
        // half-width 1 px around the centre meets the closed triangle (conservative).
        std::set<std::pair<int, int>> covered, near;
        for (int y = 0; y < kH; ++y) {
            for (int x = 0; x < kW; ++x) {
                if (referenceCovers(v, centre(x), centre(y)))
                    covered.insert({x / kTile, y / kTile});
                if (triangleMeetsSquare(v, centre(x), centre(y), 256))
                    near.insert({x / kTile, y / kTile});
            }
        }
        INFO("iteration " << iter);
        CHECK(std::includes(done.begin(), done.end(), covered.begin(), covered.end()));
        CHECK(std::includes(near.begin(), near.end(), done.begin(), done.end()));
        CHECK(r.stats.binned == done.size());
        CHECK(r.stats.tilesNonEmpty == done.size());
    }
    CHECK(trials > 30);
}

TEST_CASE("binning: a tile inside the bounding box but beyond the hypotenuse is skipped",
          "[raster][binning]") {
    Scene s;
    s.width = s.height = 64;
    // Right triangle with legs 29 px: its box covers tiles (0..1, 0..1) of 16 px, but the
    // hypotenuse x + y = 32 stays short of tile (1, 1) whose first centre has x + y = 33.
    s.addTriangle(s.addVertex(centre(1), centre(1)), s.addVertex(centre(1), centre(30)),
                  s.addVertex(centre(30), centre(1)));
    s.singleDraw();
    std::vector<Rect> rects;
    std::mutex m;
    const RasterResult r = rasterize(s.input(16), [&](const Rect& rect) {
        std::lock_guard<std::mutex> lock(m);
        rects.push_back(rect);
    });
    CHECK(r.stats.binned == 3);
    CHECK(r.stats.tilesNonEmpty == 3);
    REQUIRE(rects.size() == 3);
    for (const Rect& rect : rects)
        CHECK_FALSE((rect.x0 == 16 && rect.y0 == 16));
}

TEST_CASE("tiles: onTileDone sees the tile's final visibility, empty tiles are not reported",
          "[raster][tiles]") {
    Scene s;
    s.width = 100;
    s.height = 70; // partial tiles at the right and bottom
    std::mt19937 rng(99);
    std::uniform_int_distribution<std::int64_t> px(0, 60 * 256), py(0, 70 * 256);
    for (int k = 0; k < 40; ++k) {
        s.addTriangle(s.addVertex(px(rng), py(rng), 0.1f + 0.02f * float(k % 17)),
                      s.addVertex(px(rng), py(rng), 0.5f), s.addVertex(px(rng), py(rng), 0.3f));
    }
    s.singleDraw();
    std::mutex m;
    std::vector<std::pair<Rect, std::vector<std::uint32_t>>> seen;
    RasterResult r;
    rasterizeInto(s.input(32), r, [&](const Rect& rect) {
        std::vector<std::uint32_t> ids;
        for (int y = rect.y0; y < rect.y1; ++y)
            for (int x = rect.x0; x < rect.x1; ++x)
                ids.push_back(r.vis.triangle[y * 100 + x]);
        std::lock_guard<std::mutex> lock(m);
        seen.emplace_back(rect, std::move(ids));
    });
    CHECK(seen.size() == r.stats.tilesNonEmpty);
    std::set<std::pair<int, int>> reported;
    for (const auto& [rect, ids] : seen) {
        reported.insert({rect.x0, rect.y0});
        CHECK(rect.x1 == std::min(100, rect.x0 + 32));
        CHECK(rect.y1 == std::min(70, rect.y0 + 32));
        std::size_t k = 0;
        for (int y = rect.y0; y < rect.y1; ++y)
            for (int x = rect.x0; x < rect.x1; ++x)
                REQUIRE(ids[k++] == r.vis.triangle[y * 100 + x]);
    }
    // Triangles only reach x < 61, so tile column x0 = 64 is empty: cleared and unreported.
    for (int y = 0; y < 70; ++y)
        for (int x = 64; x < 100; ++x) {
            REQUIRE(r.vis.triangle[y * 100 + x] == kNoTriangle);
            REQUIRE(r.vis.depth[y * 100 + x] == 1.0f);
        }
    for (const auto& [x0, y0] : reported)
        CHECK(x0 < 64);
}

TEST_CASE("determinism: identical output for every tile size and thread count",
          "[raster][determinism]") {
    // A perspective terrain with overlapping layers, a near-clipped and a guard-band triangle.
    Scene s;
    s.width = 240;
    s.height = 160;
    constexpr int kCells = 40;
    const glm::mat4 mvp = glm::perspective(glm::radians(60.0f), 1.5f, 0.1f, 100.0f) *
                          glm::lookAt(glm::vec3(0, 4, 14), glm::vec3(0, 0, 0), glm::vec3(0, 1, 0));
    for (int j = 0; j <= kCells; ++j)
        for (int i = 0; i <= kCells; ++i) {
            const float x = float(i) - kCells / 2.0f, z = float(j) - kCells / 2.0f;
            s.clip.push_back(mvp * Vec4(x, std::sin(0.7f * x) * std::cos(0.5f * z), z, 1.0f));
        }
    for (int j = 0; j < kCells; ++j)
        for (int i = 0; i < kCells; ++i) {
            const auto v = static_cast<std::uint32_t>(j * (kCells + 1) + i);
            s.addTriangle(v, v + kCells + 1, v + 1);
            s.addTriangle(v + 1, v + kCells + 1, v + kCells + 2);
        }
    const auto layer = static_cast<std::uint32_t>(s.clip.size());
    for (const Vec3 p : {Vec3(-3, 0.2f, 16), Vec3(3, 0.2f, 2), Vec3(-3, 0.2f, 2), Vec3(40, 3, -30)})
        s.clip.push_back(mvp * Vec4(p, 1.0f));
    s.addTriangle(layer, layer + 1, layer + 2); // crosses the near plane
    s.addTriangle(layer, layer + 3, layer + 1);
    s.draws = {DrawRange{0, 2 * kCells * kCells, CullMode::Back},
               DrawRange{2 * kCells * kCells, 2, CullMode::None}};

    const RasterResult ref = [&] {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        return rasterize(s.input(64));
    }();
    REQUIRE(ref.stats.clipped >= 1);
    REQUIRE(ref.stats.culled > 0);
    REQUIRE(ref.stats.pixelsCovered > 20000);
    for (const std::size_t threads : {std::size_t{1}, std::size_t{2}}) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        for (const int tile : {8, 16, 64, 128, 256}) {
            const RasterResult r = rasterize(s.input(tile));
            INFO("threads " << threads << " tile " << tile);
            REQUIRE(r.vis.depth.size() == ref.vis.depth.size());
            CHECK(std::memcmp(r.vis.depth.data(), ref.vis.depth.data(),
                              ref.vis.depth.size() * sizeof(float)) == 0);
            CHECK(std::memcmp(r.vis.triangle.data(), ref.vis.triangle.data(),
                              ref.vis.triangle.size() * sizeof(std::uint32_t)) == 0);
            CHECK(r.stats.pixelsCovered == ref.stats.pixelsCovered);
            CHECK(r.stats.setup == ref.stats.setup);
            REQUIRE(r.triangles.size() == ref.triangles.size());
            for (std::size_t k = 0; k < r.triangles.size(); ++k) {
                const SetupTriangle& a = r.triangles[k];
                const SetupTriangle& b = ref.triangles[k];
                REQUIRE(a.sourceTriangle == b.sourceTriangle);
                REQUIRE(std::equal(a.x, a.x + 3, b.x));
                REQUIRE(std::equal(a.y, a.y + 3, b.y));
                REQUIRE(std::memcmp(a.z, b.z, sizeof a.z) == 0);
                REQUIRE(std::memcmp(&a.srcWeights[0], &b.srcWeights[0], sizeof a.srcWeights) == 0);
            }
        }
    }
    // The stored depth is evalPixel's depth bit for bit, and the pixel is inside its triangle.
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * s.width + x;
            if (ref.vis.triangle[i] == kNoTriangle)
                continue;
            const PixelEval e = evalPixel(ref.triangles[ref.vis.triangle[i]], x, y);
            REQUIRE(std::memcmp(&e.depth, &ref.vis.depth[i], sizeof(float)) == 0);
        }
}

TEST_CASE("validation: bad sizes, tile sizes, draw lists and indices throw", "[raster][errors]") {
    Scene s;
    s.addTriangle(s.addVertex(centre(1), centre(1)), s.addVertex(centre(9), centre(1)),
                  s.addVertex(centre(1), centre(9)));
    s.singleDraw();
    DrawInput in = s.input();
    in.tileSize = 4;
    CHECK_THROWS_AS(rasterize(in), RenderError);
    in.tileSize = 512;
    CHECK_THROWS_AS(rasterize(in), RenderError);
    in = s.input();
    in.width = 0;
    CHECK_THROWS_AS(rasterize(in), RenderError);
    in.width = kMaxViewportPx + 1;
    CHECK_THROWS_AS(rasterize(in), RenderError);
    const std::vector<DrawRange> gap = {DrawRange{1, 0, CullMode::Back}};
    in = s.input();
    in.draws = gap;
    CHECK_THROWS_AS(rasterize(in), RenderError);
    const std::vector<DrawRange> twice = {DrawRange{0, 1, CullMode::Back},
                                          DrawRange{0, 1, CullMode::Back}};
    in.draws = twice;
    CHECK_THROWS_AS(rasterize(in), RenderError);
    const std::vector<std::uint32_t> badIndex = {0, 1, 7};
    in = s.input();
    in.indices = badIndex;
    CHECK_THROWS_AS(rasterize(in), InputError);
    in = s.input();
    CHECK_NOTHROW(rasterize(in));
}

TEST_CASE("rasterizeInto: a reused result equals a fresh one", "[raster][tiles]") {
    Scene big, small;
    big.width = small.width = 96;
    big.height = small.height = 80;
    // First frame fills everything, the second only a corner: stale pixels must be cleared.
    big.addTriangle(big.addVertex(centre(-50), centre(-50), 0.3f),
                    big.addVertex(centre(300), centre(-50), 0.3f),
                    big.addVertex(centre(-50), centre(300), 0.3f));
    big.singleDraw();
    small.addTriangle(small.addVertex(centre(2), centre(2), 0.6f),
                      small.addVertex(centre(2), centre(12), 0.6f),
                      small.addVertex(centre(12), centre(2), 0.6f));
    small.singleDraw();
    RasterResult reused;
    rasterizeInto(big.input(16), reused);
    REQUIRE(reused.stats.pixelsCovered == 96u * 80u);
    rasterizeInto(small.input(16), reused);
    const RasterResult fresh = rasterize(small.input(16));
    CHECK(reused.stats.pixelsCovered == fresh.stats.pixelsCovered);
    CHECK(reused.stats.setup == 1);
    CHECK(reused.triangles.size() == 1);
    CHECK(reused.vis.depth == fresh.vis.depth);
    CHECK(reused.vis.triangle == fresh.vis.triangle);
    CHECK(fresh.stats.pixelsCovered == 55); // 10 + 9 + ... + 1 below the half-open hypotenuse
}
