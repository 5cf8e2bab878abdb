// Region renders (docs/regions.md): the pixels of RenderOptions::region, computed inside
// regionWindow, have the same bits as the same pixels of the whole frame, in every channel the
// EXR holds, in the display image and in the 8-bit PNG pixels, for one and four samples, float
// and double, bloom on and off, two sampling modes, odd and even region edges, a region at the
// frame's edge and a one-pixel region; and the truth preset at a tiny size.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "sandref/passes/frame.h"
#include "sandref/passes/frame_output.h"
#include "sandref/passes/post.h"
#include "sandref/scene/scene_loader.h"
#include "support/bits.h"

using namespace sandref;

namespace {

const std::string kEveryOutput =
    R"(["beauty","depth","normal","albedo","roughness","metalness","uv","layers",)"
    R"("shadingNormal","windowDepth","position","material","sparkleValue","sandMask","compose"])";

// The all-layers scene (every layer, bloom of sigma 6 px: an 18 px halo) at w x h in 16 px tiles,
// with every output.
Scene regionScene(int w, int h, int spp, const std::string& precision, bool bloom,
                  const std::string& sampling, const std::string& filter = "gaussian") {
    return loadScene(std::string(SANDREF_SOURCE_DIR) + "/scenes/all-layers.json",
                     {{"render.width", std::to_string(w)},
                      {"render.height", std::to_string(h)},
                      {"render.tileSize", "16"},
                      {"render.outputs", kEveryOutput},
                      {"render.samplesPerPixel", std::to_string(spp)},
                      {"render.precision", "\"" + precision + "\""},
                      {"render.sampling", "\"" + sampling + "\""},
                      {"render.pixelFilter.type", "\"" + filter + "\""},
                      {"render.compose.bloom.enabled", bloom ? "true" : "false"}});
}

Frame renderRegion(const Scene& scene, const PreparedFrame& pf, const Rect& region) {
    RenderOptions o;
    o.window = regionWindow(scene, region);
    o.region = region;
    o.keepDisplay = true;
    return renderPrepared(scene, pf, o, RenderStats{});
}

// The values of `part` inside `region` that differ (by their bits) from `full`'s: every EXR
// channel, the display image and the 8-bit image. Counts the values compared into `compared`.
std::size_t differences(const Scene& scene, const Frame& full, const Frame& part,
                        const Rect& region, std::size_t& compared) {
    const std::vector<ExrChannel> a = exrChannels(scene, full), b = exrChannels(scene, part);
    REQUIRE(a.size() == b.size());
    const std::size_t W = static_cast<std::size_t>(scene.render.width);
    std::size_t diff = 0;
    for (int y = region.y0; y < region.y1; ++y) {
        for (int x = region.x0; x < region.x1; ++x) {
            const std::size_t p = static_cast<std::size_t>(y) * W + static_cast<std::size_t>(x);
            for (std::size_t c = 0; c < a.size(); ++c) {
                REQUIRE(a[c].name == b[c].name);
                const std::size_t i = p * static_cast<std::size_t>(a[c].stride);
                diff += test::sameBits(a[c].plane[i], b[c].plane[i]) ? 0 : 1;
                ++compared;
            }
            for (std::size_t c = 0; c < 3; ++c) {
                diff += test::sameBits(full.display[3 * p + c], part.display[3 * p + c]) ? 0 : 1;
                diff += full.srgb8[3 * p + c] == part.srgb8[3 * p + c] ? 0 : 1;
                compared += 2;
            }
        }
    }
    return diff;
}

// Every region of `regions` against the whole frame of `scene`.
void checkRegions(const Scene& scene, const std::vector<Rect>& regions) {
    RenderStats stats;
    const PreparedFrame pf = prepareFrame(scene, stats);
    RenderOptions o;
    o.keepDisplay = true;
    const Frame full = renderPrepared(scene, pf, o, stats);
    for (const Rect& r : regions) {
        INFO("region " << regionText(r));
        const Frame part = renderRegion(scene, pf, r);
        std::size_t compared = 0;
        CHECK(differences(scene, full, part, r, compared) == 0);
        // Every EXR channel: R, G, B, A, Z, N 3, albedo 3, roughness, metalness, uv 2, the five
        // layers 15, Nshade 3, windowDepth, P 3, materialId, sparkleValue, sandMask, compose 3
        // (43), plus display and 8-bit RGB.
        CHECK(compared == static_cast<std::size_t>(r.width() * r.height()) * (43 + 6));
    }
}

} // namespace

TEST_CASE("regions: the window holds the region, bloom's halo and whole tiles", "[regions]") {
    const Scene on = regionScene(96, 54, 1, "float", true, "trilinear");
    CHECK(bloomHalo(on.render.compose.bloom) == 18); // ceil(3 * 6)
    const Rect w = regionWindow(on, Rect{37, 21, 41, 22});
    CHECK((w.x0 == 16 && w.y0 == 0 && w.x1 == 64 && w.y1 == 48));
    const Rect edge = regionWindow(on, Rect{90, 50, 96, 54}); // clamped at the frame's edge
    CHECK((edge.x0 == 64 && edge.y0 == 32 && edge.x1 == 96 && edge.y1 == 54));
    const Scene off = regionScene(96, 54, 1, "float", false, "trilinear");
    CHECK(bloomHalo(off.render.compose.bloom) == 0);
    const Rect tight = regionWindow(off, Rect{17, 17, 18, 18});
    CHECK((tight.x0 == 16 && tight.y0 == 16 && tight.x1 == 32 && tight.y1 == 32));
}

TEST_CASE("regions: region pixels are the whole frame's, bit for bit", "[regions]") {
    // Odd edges, even edges, the frame's bottom-right corner, one pixel, a full-width strip.
    const std::vector<Rect> regions = {
        {7, 5, 41, 33}, {16, 16, 48, 32}, {61, 37, 96, 54}, {33, 17, 34, 18}, {0, 31, 96, 37}};
    for (const int spp : {1, 4}) {
        for (const char* precision : {"float", "double"}) {
            for (const bool bloom : {false, true}) {
                for (const char* sampling : {"nearestLod0", "trilinear"}) {
                    INFO("spp " << spp << ", " << precision << ", bloom " << bloom << ", "
                                << sampling);
                    checkRegions(regionScene(96, 54, spp, precision, bloom, sampling), regions);
                }
            }
        }
    }
}

TEST_CASE("regions: the truth preset's region pixels are the whole frame's", "[regions]") {
    // Double, 256 samples, box filter (--truth), with bloom, at 40x24 in 16 px tiles.
    checkRegions(regionScene(40, 24, 256, "double", true, "aniso16", "box"),
                 {{3, 5, 21, 19}, {39, 0, 40, 1}});
}
