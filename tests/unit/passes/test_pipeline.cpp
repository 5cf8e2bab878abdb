// Whole-pipeline tests: analytic pixels, layer bookkeeping, skipping of unneeded work,
// determinism across threads and tile sizes.
#include <cmath>
#include <cstring>
#include <string>

#include <catch2/catch.hpp>

#include "sandref/passes/frame.h"
#include "sandref/scene/scene_loader.h"
#include "support/scenes.h"

using namespace sandref;

namespace {

// A flat 20 m x 20 m sand plane seen from straight above, 33x33 pixels so that the centre
// pixel's ray is exactly the view axis; one light straight overhead. `extraMaterial` and
// `extraRender` are members (each starting with ", ") added to the material and "render".
std::string flatScene(const std::string& extraMaterial = "", const std::string& extraRender = "",
                      const std::string& camera = test::kTopDownCamera) {
    test::FlatPlane p;
    p.material += extraMaterial;
    p.renderExtra = extraRender;
    p.camera = camera;
    return test::flatPlaneScene(p);
}

constexpr float kPipelineTol = 2e-4f; // float reconstruction of P and V, e = 512 lobe

std::size_t centre(const Frame& f) {
    return static_cast<std::size_t>(16 * f.layers.width + 16);
}

} // namespace

TEST_CASE("pipeline: N = L = V gives the spec 12.1 case 1 value", "[render][analytic]") {
    // Glitter off (k_g = 0 path: no map), so N is the plane normal; defaults otherwise.
    const Scene scene = parseScene(flatScene(R"(, "glitter": { "enabled": false })"), "flat.json");
    const Frame f = render(scene);
    const std::size_t i = centre(f);
    // diffuse 1 + ocean 0.6 + glint 2.0 + rim 0 = 3.6 per channel.
    CHECK(f.layers.beauty[4 * i] == Approx(3.6f).epsilon(kPipelineTol));
    CHECK(f.layers.beauty[4 * i + 1] == Approx(3.6f).epsilon(kPipelineTol));
    CHECK(f.layers.beauty[4 * i + 3] == 1.0f);
    const auto layer = [&](Layer l) { return f.layers.layer[static_cast<std::size_t>(l)][3 * i]; };
    CHECK(layer(Layer::Diffuse) == Approx(1.0f).epsilon(kPipelineTol));
    CHECK(layer(Layer::Ocean) == Approx(0.6f).epsilon(kPipelineTol));
    CHECK(layer(Layer::Glint) == Approx(2.0f).epsilon(kPipelineTol));
    CHECK(layer(Layer::Rim) == Approx(0.0f).margin(1e-6f));
    CHECK(f.layers.layer[static_cast<std::size_t>(Layer::Sparkle)].empty()); // off by default
    // Every pixel sees the plane: the whole image is covered and shaded.
    CHECK(f.stats.pixelsShaded == 33u * 33u);
    CHECK(f.stats.texturesGenerated == 0);
}

TEST_CASE("pipeline: light below the surface leaves ambient and rim only", "[render][analytic]") {
    std::string s = flatScene(R"(, "glitter": { "enabled": false })");
    s.replace(s.find("\"direction\": [0, 1, 0]"), 22, "\"direction\": [0, -1, 0]");
    s.replace(s.find("\"format\""), 8, "\"ambient\": [0.25, 0.5, 1], \"format\"");
    const Frame f = render(parseScene(s, "below.json"));
    const std::size_t i = centre(f);
    // A = 1, so ambient = C_amb; rim = 0.5 * (1 - N.V)^5 * C_rim = 0 at N.V = 1.
    CHECK(f.layers.beauty[4 * i] == Approx(0.25f).margin(1e-6f));
    CHECK(f.layers.beauty[4 * i + 1] == Approx(0.5f).margin(1e-6f));
    CHECK(f.layers.beauty[4 * i + 2] == Approx(1.0f).margin(1e-6f));
}

TEST_CASE("pipeline: a disabled layer allocates nothing and generates no texture",
          "[render][skip]") {
    const Scene all = parseScene(flatScene(), "all.json");
    const Frame fa = render(all);
    CHECK(fa.stats.texturesGenerated == 1); // the glitter map
    const Scene noGlint =
        parseScene(flatScene(R"(, "glitter": { "enabled": false })",
                             R"(, "layers": { "glint": false, "ocean": false, "rim": false })"),
                   "diffuse-only.json");
    const Frame fd = render(noGlint);
    CHECK(fd.stats.texturesGenerated == 0);
    CHECK(fd.layers.layer[static_cast<std::size_t>(Layer::Glint)].empty());
    CHECK(fd.layers.layer[static_cast<std::size_t>(Layer::Ocean)].empty());
    CHECK(fd.layers.layer[static_cast<std::size_t>(Layer::Rim)].empty());
    CHECK_FALSE(fd.layers.layer[static_cast<std::size_t>(Layer::Diffuse)].empty());
    CHECK(fd.stats.layerBufferBytes < fa.stats.layerBufferBytes);
    // Diffuse only: beauty equals the diffuse layer exactly (no ambient, no other term).
    const std::size_t i = centre(fd);
    CHECK(fd.layers.beauty[4 * i] ==
          fd.layers.layer[static_cast<std::size_t>(Layer::Diffuse)][3 * i]);
}

TEST_CASE("pipeline: tiles without geometry are not shaded", "[render][skip]") {
    // Camera looking at the horizon from low down: the upper half of the image is sky.
    const std::string s =
        flatScene("", "", R"("eye": [0, 1, 9], "target": [0, 1, 0], "up": [0, 1, 0])");
    const Frame f = render(parseScene(s, "horizon.json"));
    // 33x33 with 16-pixel tiles: 3x3 tiles; the top row sees only sky.
    CHECK(f.stats.tilesShaded < 9u);
    CHECK(f.stats.pixelsShaded < 33u * 33u);
    CHECK(f.stats.pixelsShaded == f.stats.raster.pixelsCovered);
    std::size_t covered = 0;
    for (std::size_t i = 0; i < f.gbuffer.material.size(); ++i) {
        covered += f.gbuffer.covered(i) ? 1u : 0u;
        if (!f.gbuffer.covered(i)) {
            REQUIRE(f.layers.beauty[4 * i + 3] == 0.0f); // background, alpha 0
        }
    }
    CHECK(covered == f.stats.pixelsShaded);
}

TEST_CASE("pipeline: default scene is bit-identical for 1 vs 2 threads and tiles 16/64/128",
          "[render][determinism]") {
    const std::string path = std::string(SANDREF_SOURCE_DIR) + "/scenes/dunes.json";
    auto renderWith = [&](int threads, int tile) {
        Scene scene = loadScene(path, {{"render.width", "384"},
                                       {"render.height", "216"},
                                       {"render.tileSize", std::to_string(tile)}});
        RenderOptions o;
        o.threads = threads;
        return render(scene, o);
    };
    const Frame ref = renderWith(1, 64);
    REQUIRE(ref.stats.pixelsShaded > 0);
    for (auto [threads, tile] :
         {std::pair{2, 64}, std::pair{2, 16}, std::pair{1, 128}, std::pair{2, 128}}) {
        CAPTURE(threads, tile);
        const Frame f = renderWith(threads, tile);
        REQUIRE(f.layers.beauty.size() == ref.layers.beauty.size());
        CHECK(std::memcmp(f.layers.beauty.data(), ref.layers.beauty.data(),
                          ref.layers.beauty.size() * sizeof(float)) == 0);
        CHECK(std::memcmp(f.gbuffer.normal.data(), ref.gbuffer.normal.data(),
                          ref.gbuffer.normal.size() * sizeof(float)) == 0);
        CHECK(f.srgb8 == ref.srgb8);
        for (std::size_t l = 0; l < ref.layers.layer.size(); ++l) {
            CHECK(f.layers.layer[l] == ref.layers.layer[l]);
        }
    }
}

TEST_CASE("pipeline: data maps can come from image files", "[render][textures]") {
    // A 2x2 PNG fixture used as the glitter normal map (linear) of a flat plane: the generated
    // map is not made, the file is loaded once, and the shading normal follows its texels.
    const std::string scenePath = std::string(SANDREF_SOURCE_DIR) + "/tests/data/scene/inline.json";
    const Scene s = parseScene(
        flatScene(R"(, "glitter": { "file": { "path": "textures/stone.png" } })"), scenePath);
    REQUIRE(s.materials[0].glitter.file.has_value());
    CHECK(s.materials[0].glitter.file->colorSpace == ColorSpace::Linear);
    const Frame f = render(s);
    CHECK(f.stats.texturesGenerated == 1);
    // The fixture's texels are not (0.5, 0.5, 1): the shading normal leaves the plane normal.
    std::size_t tilted = 0;
    for (std::size_t i = 0; i < f.gbuffer.material.size(); ++i) {
        tilted += f.gbuffer.normal[3 * i + 1] < 0.9999f ? 1u : 0u;
    }
    CHECK(tilted > 0u);
    // A missing file is bad input naming the JSON path.
    CHECK_THROWS_WITH(
        parseScene(flatScene(R"(, "glitter": { "file": { "path": "textures/none.png" } })"),
                   scenePath),
        Catch::Contains("materials.sand.glitter.file.path"));
}

TEST_CASE("pipeline: lights culled per tile leave every bit as it was", "[render][skip]") {
    // night: 24 point lights of range 45 m over a wide field; pillar: one point light and a
    // mesh; a plane lit from below: the directional light is culled in every tile.
    std::string below = flatScene();
    below.replace(below.find("\"direction\": [0, 1, 0]"), 22, "\"direction\": [0, -1, 0]");
    for (const std::string name : {"night", "pillar", "below"}) {
        CAPTURE(name);
        const Scene scene =
            name == "below"
                ? parseScene(below, "below.json")
                : loadScene(std::string(SANDREF_SOURCE_DIR) + "/scenes/" + name + ".json",
                            {{"render.width", "320"}, {"render.height", "180"}});
        RenderOptions off;
        off.cullLightsPerTile = false;
        const Frame a = render(scene);
        const Frame b = render(scene, off);
        // pillar's light reaches every tile at this size; night's lights miss most tiles, and
        // the light from below misses all of them.
        CHECK((a.stats.tileLightsCulled > 0) == (name != "pillar"));
        CHECK(b.stats.tileLightsCulled == 0);
        // An out-of-range point light was skipped per pixel before; now per tile. The light
        // from below was evaluated (to +0) in every pixel before; now it is not.
        if (name == "below") {
            CHECK(a.stats.lightEvaluations == 0);
            CHECK(b.stats.lightEvaluations == b.stats.pixelsShaded);
        } else {
            CHECK(a.stats.lightEvaluations == b.stats.lightEvaluations);
        }
        // Every (pixel, light) pair is either shaded or skipped, culled or not.
        CHECK(a.stats.lightEvaluations + a.stats.lightsSkipped ==
              b.stats.lightEvaluations + b.stats.lightsSkipped);
        CHECK(a.stats.pixelsShaded == b.stats.pixelsShaded);
        CHECK(std::memcmp(a.layers.beauty.data(), b.layers.beauty.data(),
                          a.layers.beauty.size() * sizeof(float)) == 0);
        for (std::size_t l = 0; l < a.layers.layer.size(); ++l) {
            CHECK(a.layers.layer[l] == b.layers.layer[l]);
        }
        CHECK(a.srgb8 == b.srgb8);
    }
    // A plane lit from straight below culls the one light in every tile.
    const Frame f = render(parseScene(below, "below.json"));
    CHECK(f.stats.tileLightsCulled == f.stats.tilesShaded);
    CHECK(f.stats.lightsSkipped == f.stats.pixelsShaded);
}

TEST_CASE("pipeline: a pixel whose sand mask is 0 never runs the sand terms", "[render][skip]") {
    // pillar has a stone pillar (not sand: plain Lambert) on the sand.
    const Scene scene = loadScene(std::string(SANDREF_SOURCE_DIR) + "/scenes/pillar.json",
                                  {{"render.width", "320"}, {"render.height", "180"}});
    const Frame f = render(scene);
    REQUIRE(f.gbuffer.sandMask.size() == f.gbuffer.material.size());
    std::uint64_t sand = 0, covered = 0;
    for (std::size_t i = 0; i < f.gbuffer.material.size(); ++i) {
        if (f.gbuffer.material[i] != GBuffer::kNoMaterial) {
            ++covered;
            sand += f.gbuffer.sandMask[i] >= 0.5f ? 1 : 0;
        }
    }
    CHECK(covered == f.stats.pixelsShaded);
    CHECK(f.stats.sandPixelsShaded == sand);
    CHECK(sand > 0);
    CHECK(sand < covered);
}
