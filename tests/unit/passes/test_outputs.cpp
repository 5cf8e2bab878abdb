// The G-buffer outputs of the replay schema (docs/gpu-porting.md §2, docs/relight.md):
// windowDepth, P.*, materialId, sparkleValue, sandMask and compose.* hold the documented values,
// and an output that is off allocates nothing.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "sandref/passes/frame.h"
#include "sandref/passes/frame_output.h"
#include "sandref/passes/lighting.h"
#include "sandref/scene/scene_loader.h"
#include "support/scenes.h"

using namespace sandref;

namespace {

// The flat plane seen from low down: the upper rows see only sky (nothing drawn).
Scene horizonScene(const std::string& extraRender = "") {
    test::FlatPlane p;
    p.renderExtra = extraRender;
    p.camera = R"("eye": [0, 1, 9], "target": [0, 1, 0], "up": [0, 1, 0])";
    return parseScene(test::flatPlaneScene(p), "horizon.json");
}

bool sameBits(float a, float b) {
    return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b);
}

} // namespace

TEST_CASE("outputs: the replay planes hold the documented values", "[render][outputs]") {
    const Scene scene = horizonScene();
    const Frame f = render(scene);
    const GBuffer& gb = f.gbuffer;
    const std::size_t n = static_cast<std::size_t>(gb.width) * static_cast<std::size_t>(gb.height);
    REQUIRE(gb.materialId.size() == n);
    REQUIRE(gb.sandMask.size() == n);
    REQUIRE(gb.sparkle.size() == n); // kept for the output although sparkles are off
    REQUIRE(f.layers.position.size() == 3 * n);
    std::size_t covered = 0, empty = 0, positionsMatch = 0;
    for (int y = 0; y < gb.height; ++y) {
        for (int x = 0; x < gb.width; ++x) {
            const std::size_t i = gb.index(x, y);
            if (gb.covered(i)) {
                ++covered;
                CHECK(gb.materialId[i] == 0.0f);
                CHECK(gb.sandMask[i] == 1.0f);
                CHECK(gb.sparkle[i] == 0.0f); // the sparkle layer is off: not sampled
                CHECK(gb.depth[i] < 1.0f);
                const Vec3 P = reconstructPosition(f.camera, x, y, gb.depth[i]);
                positionsMatch += sameBits(P.x, f.layers.position[3 * i]) &&
                                          sameBits(P.y, f.layers.position[3 * i + 1]) &&
                                          sameBits(P.z, f.layers.position[3 * i + 2])
                                      ? 1u
                                      : 0u;
            } else {
                ++empty;
                CHECK(gb.materialId[i] == -1.0f);
                CHECK(gb.sandMask[i] == 0.0f);
                CHECK(gb.depth[i] == 1.0f);
                CHECK(f.layers.position[3 * i] == 0.0f);
                CHECK(f.layers.position[3 * i + 2] == 0.0f);
            }
        }
    }
    CHECK(covered > 0u);
    CHECK(empty > 0u);
    CHECK(positionsMatch == covered);
    // The channels and where they come from; compose.* is the display image the PNG encodes.
    std::vector<std::string> names;
    const float* compose = nullptr;
    for (const ExrChannel& c : exrChannels(scene, f)) {
        names.push_back(c.name);
        if (c.name == "compose.R") {
            compose = c.plane;
            CHECK(c.stride == 3);
        }
        if (c.name == "windowDepth") {
            CHECK(c.plane == gb.depth.data());
        }
    }
    for (const char* c : {"windowDepth", "P.X", "P.Y", "P.Z", "materialId", "sparkleValue",
                          "sandMask", "compose.R", "compose.G", "compose.B"}) {
        INFO(c);
        CHECK(std::find(names.begin(), names.end(), c) != names.end());
    }
    CHECK(compose == f.display.data());
}

TEST_CASE("outputs: an output that is off allocates nothing", "[render][outputs]") {
    const Scene scene = horizonScene(R"(, "outputs": ["beauty"])");
    const Frame f = render(scene);
    CHECK(f.gbuffer.materialId.empty());
    CHECK(f.gbuffer.sandMask.empty());
    CHECK(f.gbuffer.sparkle.empty()); // no sparkle layer and no sparkleValue output
    CHECK(f.layers.position.empty());
    std::vector<std::string> names;
    for (const ExrChannel& c : exrChannels(scene, f)) {
        names.push_back(c.name);
    }
    CHECK(names == std::vector<std::string>{"R", "G", "B", "A"});
}
