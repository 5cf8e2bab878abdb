// Supersampling (render.samplesPerPixel, docs/sampling.md): the sample pattern's stratification,
// the filter weights, the jittered camera, exact coverage fractions at a known edge, uniform
// regions that stay bit-identical, the pixel-centre G-buffer outputs, the texture footprint of a
// sample, and determinism for any thread count and tile size.
#include <cmath>
#include <cstring>
#include <set>
#include <string>
#include <utility>

#include <catch2/catch.hpp>

#include "sandref/passes/camera.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/memory.h"
#include "sandref/passes/samples.h"
#include "sandref/scene/needs.h"
#include "sandref/scene/scene_loader.h"
#include "sandref/surface/surface.h"
#include "support/bits.h"
#include "support/errors.h"
#include "support/frames.h"
#include "support/scenes.h"

using namespace sandref;

namespace {

// A flat plane seen straight from above, lit by one overhead light, diffuse layer only: every
// sample that hits the plane shades to the same value (no view-dependent term, no map).
// `size` metres per side; `extraRender` members start with ", ".
std::string uniformPlane(double size, const std::string& extraRender) {
    test::FlatPlane p;
    p.size = size;
    p.renderExtra = R"(, "layers": { "ocean": false, "glint": false, "sparkle": false, )"
                    R"("rim": false })" +
                    extraRender;
    p.material = R"("albedoLinear": [0.5, 0.25, 1], "glitter": { "enabled": false })";
    return test::flatPlaneScene(p);
}

std::string withSpp(int n, const std::string& more = "") {
    return R"(, "samplesPerPixel": )" + std::to_string(n) + more;
}

std::size_t at(const Frame& f, int x, int y) {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(f.layers.width) +
           static_cast<std::size_t>(x);
}

} // namespace

TEST_CASE("samples: 1 is the centre, 4 the rotated grid", "[samples]") {
    const auto one = unitSamplePositions(1);
    REQUIRE(one.size() == 1);
    CHECK(one[0] == DVec2{0.5, 0.5});
    const auto four = unitSamplePositions(4);
    REQUIRE(four.size() == 4);
    CHECK(four[0] == DVec2{0.375, 0.125});
    CHECK(four[1] == DVec2{0.875, 0.375});
    CHECK(four[2] == DVec2{0.125, 0.625});
    CHECK(four[3] == DVec2{0.625, 0.875});
    const auto box = pixelSamples(4, PixelFilter{});
    REQUIRE(box.size() == 4);
    CHECK(box[0].dx == -0.125);
    CHECK(box[0].dy == -0.375);
    CHECK(box[3].weight == 1.0);
}

TEST_CASE("samples: every other count is a (0, m, 2)-net", "[samples]") {
    // Each elementary interval [a / 2^j, (a + 1) / 2^j) x [b / 2^k, (b + 1) / 2^k) with
    // j + k = m holds exactly one of the 2^m points.
    for (int m : {1, 3, 4, 5, 6, 7, 8, 10}) {
        const int n = 1 << m;
        CAPTURE(n);
        const auto p = unitSamplePositions(n);
        REQUIRE(p.size() == static_cast<std::size_t>(n));
        for (const DVec2& q : p) {
            REQUIRE(q.x > 0.0);
            REQUIRE(q.x < 1.0);
            REQUIRE(q.y > 0.0);
            REQUIRE(q.y < 1.0);
        }
        for (int j = 0; j <= m; ++j) {
            const int k = m - j;
            std::set<std::pair<long, long>> cells;
            for (const DVec2& q : p) {
                cells.insert({static_cast<long>(std::floor(q.x * (1 << j))),
                              static_cast<long>(std::floor(q.y * (1 << k)))});
            }
            CAPTURE(j, k);
            CHECK(cells.size() == static_cast<std::size_t>(n));
        }
    }
}

TEST_CASE("samples: gaussian offsets cover [-r, r]^2 with the truncated weights", "[samples]") {
    const PixelFilter f{PixelFilterType::Gaussian, 1.5};
    const auto s = pixelSamples(64, f);
    const auto unit = unitSamplePositions(64);
    REQUIRE(s.size() == 64);
    const double sigma = 0.75, k = 1.0 / (2.0 * sigma * sigma);
    for (std::size_t i = 0; i < s.size(); ++i) {
        CHECK(s[i].dx == (2.0 * unit[i].x - 1.0) * 1.5);
        CHECK(s[i].dy == (2.0 * unit[i].y - 1.0) * 1.5);
        const double gx = std::exp(-s[i].dx * s[i].dx * k) - std::exp(-2.25 * k);
        const double gy = std::exp(-s[i].dy * s[i].dy * k) - std::exp(-2.25 * k);
        CHECK(s[i].weight == Approx(gx * gy).epsilon(1e-15));
        CHECK(s[i].weight > 0.0);
    }
    // The footprint follows the spacing of the samples, never wider than a pixel.
    CHECK(sampleDerivativeScale(1, PixelFilter{}) == 1.0f);
    CHECK(sampleDerivativeScale(4, PixelFilter{}) == 0.5f);
    CHECK(sampleDerivativeScale(256, PixelFilter{}) == 0.0625f);
    CHECK(sampleDerivativeScale(64, f) == 0.375f);
    CHECK(sampleDerivativeScale(4, f) == 1.0f);
}

TEST_CASE("samples: a jittered camera moves every window position by the jitter",
          "[samples][camera]") {
    Camera cam;
    cam.eye = DVec3{1.0, 3.0, 5.0};
    cam.target = DVec3{0.0, 0.0, 0.0};
    const int W = 160, H = 90;
    const CameraSetup a = makeCameraSetup(cam, W, H);
    const CameraSetup b = makeCameraSetup(cam, W, H, DVec2{0.25, -0.375});
    for (const DVec3 p : {DVec3{0.0}, DVec3{0.5, -0.2, 1.0}, DVec3{-2.0, 0.3, -1.5}}) {
        const DVec4 ca = a.viewProj * DVec4(p, 1.0), cb = b.viewProj * DVec4(p, 1.0);
        const double xa = (ca.x / ca.w * 0.5 + 0.5) * W, ya = (0.5 - ca.y / ca.w * 0.5) * H;
        const double xb = (cb.x / cb.w * 0.5 + 0.5) * W, yb = (0.5 - cb.y / cb.w * 0.5) * H;
        CHECK(xb == Approx(xa - 0.25).margin(1e-9));
        CHECK(yb == Approx(ya + 0.375).margin(1e-9));
        CHECK(cb.z == ca.z);
        CHECK(cb.w == ca.w);
    }
}

TEST_CASE("supersampling: a uniform region keeps the 1-sample value bit for bit",
          "[render][samples]") {
    const Frame one = render(parseScene(uniformPlane(20.0, ""), "plane.json"));
    for (int n : {4, 16, 64}) {
        CAPTURE(n);
        const Frame f = render(parseScene(uniformPlane(20.0, withSpp(n)), "plane.json"));
        CHECK(f.stats.samplesPerPixel == n);
        CHECK(test::sameBits(f.layers.beauty, one.layers.beauty));
        CHECK(test::sameBits(f.layers.layer[static_cast<std::size_t>(Layer::Diffuse)],
                             one.layers.layer[static_cast<std::size_t>(Layer::Diffuse)]));
    }
}

TEST_CASE("supersampling: the coverage of an edge pixel is the fraction of its samples inside",
          "[render][samples]") {
    // The plane's edges, seen from 10 m with a 30 degree field of view over 33 pixels, fall at
    // window x (and y) = 16.5 +- 16.5 * (size / 2) / (10 tan 15 deg): about 12.67 and 20.33,
    // a place that none of the patterns tested puts a sample near.
    const double size = 1.243934;
    const double edge = 16.5 + 16.5 * (size / 2.0) / (10.0 * std::tan(glm::radians(15.0)));
    REQUIRE(edge > 20.3295);
    REQUIRE(edge < 20.3305);
    const double frac = edge - 20.0; // of pixel column 20 (and row 20)
    const Frame ref = render(parseScene(uniformPlane(size, ""), "plane.json"));
    const float inside = ref.layers.beauty[4 * at(ref, 16, 16)];
    REQUIRE(ref.layers.beauty[4 * at(ref, 16, 16) + 3] == 1.0f);

    for (const auto& [n, filter] :
         {std::pair{4, std::string("")}, std::pair{16, std::string("")},
          std::pair{64, std::string("")},
          std::pair{16, std::string(R"(, "pixelFilter": { "type": "gaussian", "radius": 1 })")}}) {
        CAPTURE(n, filter);
        Scene scene = parseScene(uniformPlane(size, withSpp(n, filter)), "plane.json");
        const std::vector<PixelSample> s = pixelSamples(n, scene.render.pixelFilter);
        // Sample i of pixel (px, py) looks at (px + 0.5 + dx, py + 0.5 + dy): inside the plane
        // where that is between 33 - edge and edge on both axes. Each sample lies at least
        // 0.005 px from the edge, farther than vertex snapping moves it (1/512 px).
        const auto expected = [&](int px, int py) {
            double covered = 0.0, total = 0.0;
            for (const PixelSample& q : s) {
                const double x = px + 0.5 + q.dx, y = py + 0.5 + q.dy;
                REQUIRE(std::abs(x - edge) > 0.005);
                REQUIRE(std::abs(x - (33.0 - edge)) > 0.005);
                REQUIRE(std::abs(y - edge) > 0.005);
                REQUIRE(std::abs(y - (33.0 - edge)) > 0.005);
                const bool in = x > 33.0 - edge && x < edge && y > 33.0 - edge && y < edge;
                covered += in ? q.weight : 0.0;
                total += q.weight;
            }
            return covered / total;
        };
        const Frame f = render(scene);
        int partial = 0;
        for (const auto& [px, py] :
             {std::pair{20, 16}, std::pair{12, 16}, std::pair{16, 20}, std::pair{20, 20},
              std::pair{12, 12}, std::pair{21, 16}, std::pair{16, 16}}) {
            CAPTURE(px, py, frac);
            const double a = expected(px, py);
            const std::size_t i = at(f, px, py);
            CHECK(f.layers.beauty[4 * i + 3] == static_cast<float>(a));
            // Light from the covered samples, none (black background) from the others.
            CHECK(f.layers.beauty[4 * i] == static_cast<float>(static_cast<double>(inside) * a));
            partial += a > 0.0 && a < 1.0 ? 1 : 0;
        }
        CHECK(partial >= 3); // the edge pixels are partly covered
    }
}

TEST_CASE("supersampling: the G-buffer outputs come from the pixel centres", "[render][samples]") {
    const std::string path = std::string(SANDREF_SOURCE_DIR) + "/scenes/dunes.json";
    const std::vector<Override> small{{"render.width", "96"}, {"render.height", "54"}};
    const Frame one = render(loadScene(path, small));
    auto ov = small;
    ov.push_back({"render.samplesPerPixel", "4"});
    const Frame four = render(loadScene(path, ov));
    CHECK(four.stats.viewsRendered == 5);
    CHECK(test::sameBits(four.gbuffer.normal, one.gbuffer.normal));
    CHECK(test::sameBits(four.gbuffer.depth, one.gbuffer.depth));
    CHECK(test::sameBits(four.layers.position, one.layers.position));
    CHECK(four.gbuffer.materialId == one.gbuffer.materialId);
    // Light is filtered: the beauty differs from the centre sample's.
    CHECK_FALSE(test::sameBits(four.layers.beauty, one.layers.beauty));

    ov.push_back({"render.outputs", R"(["beauty", "layers"])"});
    const Frame lightOnly = render(loadScene(path, ov));
    CHECK(lightOnly.stats.viewsRendered == 4); // no centre view
    CHECK(test::sameBits(lightOnly.layers.beauty, four.layers.beauty));
}

TEST_CASE("supersampling: a sample's texture footprint is the sample spacing",
          "[render][samples][textures]") {
    const std::string path = std::string(SANDREF_SOURCE_DIR) + "/scenes/dunes.json";
    const Scene scene = loadScene(path, {{"render.width", "64"}, {"render.height", "36"}});
    RenderStats stats;
    const PreparedFrame pf = prepareFrame(scene, stats);
    ResolveContext full = pf.resolveContext(scene);
    ResolveContext quarter = full;
    quarter.derivativeScale = 0.25f;
    int checked = 0, finer = 0;
    test::forEachCoveredPixel(pf, [&](int x, int y, std::uint32_t tri) {
        const QuadDerivatives a = quadDerivatives(full, tri, x, y);
        const QuadDerivatives b = quadDerivatives(quarter, tri, x, y);
        CHECK(b.dx == a.dx * 0.25f);
        CHECK(b.dy == a.dy * 0.25f);
        if (checked++ % 97 == 0) {
            ResolveTrace ta, tb;
            (void)resolvePixel(full, tri, x, y, a, &ta);
            (void)resolvePixel(quarter, tri, x, y, b, &tb);
            // A quarter of the footprint: a quarter of the texels per pixel on both axes, the
            // same number of anisotropic probes, two mip levels finer (down to level 0).
            CHECK(tb.glitterLod.rhoMax == Approx(ta.glitterLod.rhoMax * 0.25f).epsilon(1e-6));
            CHECK(tb.glitterLod.rhoMin == Approx(ta.glitterLod.rhoMin * 0.25f).epsilon(1e-6));
            CHECK(tb.glitterLod.probes == ta.glitterLod.probes);
            // (The 1024-texel map's last level is 10: a clamped lambda says nothing.)
            if (ta.glitterLod.lambda > 2.0f && ta.glitterLod.lambda < 9.0f) {
                ++finer;
                CHECK(tb.glitterLod.lambda == Approx(ta.glitterLod.lambda - 2.0f).margin(1e-5));
            }
        }
    });
    CHECK(checked > 1000);
    CHECK(finer > 5);
}

TEST_CASE("supersampling: bit-identical for 1 vs 2 threads and tiles 16/64",
          "[render][samples][determinism][precision]") {
    const std::string path = std::string(SANDREF_SOURCE_DIR) + "/scenes/dunes.json";
    // Float at 4 (box) and 16 (Gaussian) samples; the double pipeline at 1 and 4.
    const std::pair<const char*, const char*> runs[] = {
        {"float", "4"}, {"float", "16"}, {"double", "1"}, {"double", "4"}};
    for (const auto& [precision, spp] : runs) {
        auto renderWith = [&](int threads, int tile) {
            const Scene scene = loadScene(
                path, {{"render.width", "160"},
                       {"render.height", "90"},
                       {"render.samplesPerPixel", spp},
                       {"render.precision", precision},
                       {"render.tileSize", std::to_string(tile)},
                       {"render.pixelFilter.type", std::string(spp) == "16" ? "gaussian" : "box"}});
            RenderOptions o;
            o.threads = threads;
            o.keepDisplay = true;
            return render(scene, o);
        };
        CAPTURE(precision, spp);
        const Frame ref = renderWith(1, 64);
        for (auto [threads, tile] : {std::pair{2, 64}, std::pair{2, 16}}) {
            CAPTURE(threads, tile);
            const Frame f = renderWith(threads, tile);
            CHECK(test::sameBits(f.layers.beauty, ref.layers.beauty));
            for (std::size_t l = 0; l < ref.layers.layer.size(); ++l) {
                CHECK(test::sameBits(f.layers.layer[l], ref.layers.layer[l]));
            }
            CHECK(test::sameBits(f.gbuffer.normal, ref.gbuffer.normal));
            CHECK(test::sameBits(f.gbuffer.depth, ref.gbuffer.depth));
            CHECK(test::sameBits(f.display, ref.display));
            CHECK(f.srgb8 == ref.srgb8);
        }
    }
}

TEST_CASE("supersampling: the scene keys are checked", "[samples][scene]") {
    const auto err = [](const std::string& render) {
        return test::errorOf([&] { (void)parseScene(uniformPlane(20.0, render), "s.json"); });
    };
    CHECK(err(withSpp(3)) == "s.json:1: render.samplesPerPixel: must be a power of two (got 3)");
    CHECK(err(withSpp(2048)).rfind("s.json:1: render.samplesPerPixel: ", 0) == 0);
    CHECK(err(withSpp(0)).rfind("s.json:1: render.samplesPerPixel: ", 0) == 0);
    CHECK(err(R"(, "pixelFilter": { "radius": 0.25 })")
              .rfind("s.json:1: render.pixelFilter.radius: ", 0) == 0);
    CHECK(err(R"(, "pixelFilter": { "type": "tent" })")
              .rfind("s.json:1: render.pixelFilter.type: ", 0) == 0);
    CHECK(err(withSpp(1024)).empty());
}

TEST_CASE("supersampling: 256 samples need less than twice the memory of one",
          "[samples][memory]") {
    const std::string path = std::string(SANDREF_SOURCE_DIR) + "/scenes/dunes.json";
    const std::vector<Override> hd{{"render.width", "1920"}, {"render.height", "1080"}};
    const Scene one = loadScene(path, hd);
    auto ov = hd;
    ov.push_back({"render.samplesPerPixel", "256"});
    const Scene many = loadScene(path, ov);
    const MemoryEstimate a = estimateMemory(one, analyseNeeds(one));
    const MemoryEstimate b = estimateMemory(many, analyseNeeds(many));
    CHECK(a.accumulation == 0);
    // Beauty (4) and the enabled layers' planes (3 each) as doubles, and a second visibility
    // buffer (depth and triangle id).
    const FrameNeeds needs = analyseNeeds(many);
    std::uint64_t summed = 4;
    for (bool on : needs.layer) {
        summed += on ? 3 : 0;
    }
    CHECK(b.accumulation == 1920ull * 1080 * (summed * 8 + 8));
    CHECK(b.total() < 2 * a.total());
}

TEST_CASE("supersampling: a tile that does not change is shaded once, with the same bits",
          "[render][samples]") {
    // A plane larger than the view: every tile is covered in every sample, with N = +Y, one
    // albedo, and only the diffuse layer under a directional light, so no term reads P or V.
    test::FlatPlane p;
    p.width = p.height = 64;
    p.size = 200.0;
    p.lights = R"([ { "type": "directional", "direction": [0.3, 0.8, 0.2], "color": [1, 1, 1], )"
               R"("intensity": 1 } ])";
    p.material = R"("albedoLinear": [0.5, 0.25, 1], "glitter": { "enabled": false })";
    const std::string layers =
        R"(, "layers": { "ocean": false, "glint": false, "sparkle": false, "rim": false })";
    const std::string point =
        R"([ { "type": "point", "position": [0, 3, 0], "color": [1, 1, 1], "intensity": 9 } ])";
    for (const char* precision : {"float", "double"}) {
        for (const bool withPoint : {false, true}) {
            CAPTURE(precision, withPoint);
            test::FlatPlane q = p;
            q.renderExtra = layers + withSpp(16) + R"(, "precision": ")" + precision + "\"";
            if (withPoint) {
                q.lights = point; // the light's direction and distance change with P
            }
            const Scene scene = parseScene(test::flatPlaneScene(q), "plane.json");
            RenderOptions off;
            off.reuseConstantTiles = false;
            const Frame a = render(scene);
            const Frame b = render(scene, off);
            // 16 tiles of 16x16, each reused in the 15 views after the first.
            CHECK(a.stats.tileViewsReused == (withPoint ? 0u : 16u * 15u));
            CHECK(b.stats.tileViewsReused == 0u);
            CHECK(test::sameBits(a.layers.beauty, b.layers.beauty));
            CHECK(test::sameBits(a.layers.layer[0], b.layers.layer[0]));
            CHECK(a.srgb8 == b.srgb8);
        }
    }
    // The default scene's glints read V: nothing is reused.
    const Scene dunes = loadScene(
        std::string(SANDREF_SOURCE_DIR) + "/scenes/dunes.json",
        {{"render.width", "64"}, {"render.height", "36"}, {"render.samplesPerPixel", "4"}});
    CHECK(render(dunes).stats.tileViewsReused == 0u);
}
