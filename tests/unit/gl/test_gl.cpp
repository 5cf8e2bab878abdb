// The GL port against the reference: uploaded texture levels (from the scene and from an
// export), coverage, analytic shading values and the G-buffer replay (docs/gl-port.md,
// docs/gpu-agreement.md). Full renders are test_gl_renders.cpp.
//
// Every test needs an OpenGL 4.5 core context through EGL's surfaceless platform. Where none
// can be started, the test prints "SANDREF_GL_SKIP: <reason>" and returns; ctest reports it as
// skipped through the SKIP_REGULAR_EXPRESSION property set in CMakeLists.txt.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "gl_support.h"
#include "sandref/compare/agreement.h"
#include "sandref/compare/compare.h"
#include "sandref/core/error.h"
#include "sandref/core/srgb.h"
#include "sandref/gl/context.h"
#include "sandref/gl/renderer.h"
#include "sandref/gl/textures.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/frame_output.h"
#include "sandref/passes/lighting.h"
#include "sandref/passes/post.h"
#include "sandref/scene/scene_loader.h"
#include "sandref/texture/texture_io.h"
#include "support/cli.h"
#include "support/scenes.h"

using namespace sandref;
using namespace sandref::test::glfiles;

TEST_CASE("every uploaded texture level has the checksum of the export manifest",
          "[gl][textures]") {
    SANDREF_REQUIRE_GL(ctx);
    // all-layers uses every generated map (glitter RGBA8, sparkle R8, both detail maps); a
    // glitter sigma below 0.1 gives the RGBA16 glitter map.
    for (const std::string sigma : {"0.25", "0.05"}) {
        const Scene scene =
            loadScene(scenePath("all-layers"), {{"materials.sand.glitter.sigma", sigma, ""}});
        const TextureSet set = prepareTextures(scene, analyseNeeds(scene));
        std::vector<const Texture*> list;
        for (const auto& t : set.owned) {
            list.push_back(t.get());
        }
        const auto dir = test::tempDir("gl-textures");
        exportTextures(list, dir.string());
        const nlohmann::json manifest = nlohmann::json::parse(test::slurp(dir / "manifest.json"));
        gl::GpuTextureSet gpu;
        gpu.upload(set);
        REQUIRE(gpu.textures().size() == 4);
        std::size_t levelsChecked = 0;
        for (const gl::GpuTexture& g : gpu.textures()) {
            const nlohmann::json* entry = nullptr;
            for (const auto& t : manifest.at("textures")) {
                if (t.at("name") == g.source->name) {
                    entry = &t;
                }
            }
            REQUIRE(entry != nullptr);
            const auto& levels = entry->at("levels");
            REQUIRE(static_cast<int>(levels.size()) == g.levels);
            for (int l = 0; l < g.levels; ++l) {
                char hex[32];
                std::snprintf(hex, sizeof hex, "0x%016llx",
                              static_cast<unsigned long long>(fnv1a64(gl::readBackLevel(g, l))));
                CHECK(levels.at(static_cast<std::size_t>(l)).at("checksum").get<std::string>() ==
                      hex);
                ++levelsChecked;
            }
        }
        // glitter 1024 (11 levels) + sparkle, wavy, small 512 (10 levels each).
        CHECK(levelsChecked == 11u + 3u * 10u);
        if (sigma == "0.05") {
            CHECK(manifest.at("textures").at(0).at("format") == "RGBA16");
        }
        std::filesystem::remove_all(dir);
    }
}

TEST_CASE("coverage equals the reference's on every shipped scene", "[gl][coverage]") {
    SANDREF_REQUIRE_GL(ctx);
    for (const char* name : kScenes) {
        INFO(name);
        const Scene scene = loadScene(scenePath(name), smallSize());
        const Frame ref = render(scene);
        const gl::GlFrame g = gl::renderGl(*ctx, scene);
        const std::size_t n = 160u * 90u;
        std::size_t covered = 0, differ = 0;
        for (std::size_t i = 0; i < n; ++i) {
            const float a = ref.layers.beauty[4 * i + 3];
            covered += a == 1.0f ? 1u : 0u;
            differ += a != g.frame.layers.beauty[4 * i + 3] ? 1u : 0u;
        }
        CHECK(covered > 0);
        CHECK(differ == 0);
    }
}

TEST_CASE("flat plane gives the analytic values of spec 12.1", "[gl][analytic]") {
    SANDREF_REQUIRE_GL(ctx);
    // 33x33 pixels looking straight down: the centre pixel's ray is the view axis, so N = V = up.
    test::FlatPlane p;
    p.material += R"(, "glitter": { "enabled": false })";
    const auto strict = [](double ref) { return 1e-5 + 1e-4 * std::fabs(ref); };
    struct Case {
        const char* lights;
        double diffuse, ocean, glint, beauty;
    };
    const Case cases[] = {
        // Case 1: N = L = V = up: diffuse 1, ocean 0.6, glint 2.0, rim 0, Lo = 3.6.
        {test::kOverheadLight, 1.0, 0.6, 2.0, 3.6},
        // Case 2: L at 30 degrees elevation in the x-y plane: D = 0.6, ocean 0.6 * 0.75^16,
        // glint 2 * 0.75^256 (about 2.1e-32), Lo = 0.60601356.
        {R"([ { "type": "directional", "direction": [0.8660254, 0.5, 0], "color": [1, 1, 1], )"
         R"("intensity": 1 } ])",
         0.6, 0.00601356, 0.0, 0.60601356},
    };
    for (const Case& c : cases) {
        p.lights = c.lights;
        const Scene scene = parseScene(test::flatPlaneScene(p), "flat.json");
        const gl::GlFrame g = gl::renderGl(*ctx, scene);
        const Frame& f = g.frame;
        const std::size_t i = 16u * 33u + 16u;
        const auto layer = [&](Layer l, int ch) {
            return static_cast<double>(
                f.layers.layer[static_cast<std::size_t>(l)][3 * i + static_cast<std::size_t>(ch)]);
        };
        for (int ch = 0; ch < 3; ++ch) {
            INFO("channel " << ch);
            CHECK(std::fabs(layer(Layer::Diffuse, ch) - c.diffuse) <= strict(c.diffuse));
            CHECK(std::fabs(layer(Layer::Ocean, ch) - c.ocean) <= strict(c.ocean));
            CHECK(std::fabs(layer(Layer::Glint, ch) - c.glint) <= strict(c.glint));
            CHECK(std::fabs(layer(Layer::Rim, ch)) <= strict(0.0));
            CHECK(std::fabs(
                      static_cast<double>(f.layers.beauty[4 * i + static_cast<std::size_t>(ch)]) -
                      c.beauty) <= strict(c.beauty));
        }
        CHECK(f.layers.beauty[4 * i + 3] == 1.0f);
        CHECK(f.gbuffer.materialId[i] == 0.0f);
        CHECK(f.gbuffer.sandMask[i] == 1.0f);
        CHECK(f.gbuffer.depth[i] < 1.0f);
        // The position the lighting pass used is the plane's centre point, to float rounding.
        CHECK(std::fabs(f.layers.position[3 * i]) < 1e-5f);
        CHECK(std::fabs(f.layers.position[3 * i + 1]) < 1e-5f);
        CHECK(std::fabs(f.layers.position[3 * i + 2]) < 1e-5f);
    }
}

TEST_CASE("lighting replay: the reference's lighting pass on the GL G-buffer agrees within "
          "spec 12.3",
          "[gl][replay]") {
    SANDREF_REQUIRE_GL(ctx);
    // Spec §12.3's primary test: the GL geometry pass's G-buffer, with the world position the GL
    // lighting pass used (P.*, stored, so both sides shade the same point), shaded by the
    // reference's lighting pass and post (shadeFrame, what `sandref relight` runs) and compared
    // with the GL lighting pass per layer. Diffuse, rim, ocean and sparkle (exponents <= 64 in
    // the shipped scenes) must meet the strict row on every covered value; glint and the beauty
    // of sand pixels the loose row: a lobe x^e turns an input error d into e d / x, and the glint
    // exponent (512, snow 1024) multiplies the ulp differences of pow/exp2 between the driver and
    // libm past the strict row (spec §12.3).
    for (const char* name : kScenes) {
        const Scene scene = loadScene(scenePath(name), smallSize());
        const gl::GlFrame g = gl::renderGl(*ctx, scene);
        const FrameNeeds needs = analyseNeeds(scene);
        const GBuffer& gb = g.frame.gbuffer;
        GBufferView v;
        v.width = gb.width;
        v.height = gb.height;
        v.material = gb.material.data();
        v.windowDepth = {gb.depth.data(), 1};
        for (std::size_t c = 0; c < 3; ++c) {
            v.position[c] = {g.frame.layers.position.data() + c, 3};
            v.normal[c] = {gb.normal.data() + c, 3};
            v.albedo[c] = {gb.albedo.data() + c, 3};
        }
        v.roughness = {gb.roughness.data(), 1};
        v.sparkle = {gb.sparkle.data(), 1};
        v.sandMask = {gb.sandMask.data(), 1};
        Frame cpu;
        cpu.camera = g.frame.camera;
        shadeFrame(scene, needs, v, RenderOptions{}, cpu);
        REQUIRE(cpu.stats.pixelsShaded > 0);
        std::vector<ExrChannel> refCh = exrChannels(scene, cpu);
        refCh.push_back({"sandMask", gb.sandMask.data(), 1});
        const Image ref =
            toImage(std::string(name) + " (relit)", scene.render.width, scene.render.height, refCh);
        const Image test = frameImage(std::string(name) + " (gl)", scene, g.frame);
        const compare::Agreement a =
            compare::measureAgreement(ref, test, compare::layerRules(ref, highOceanSparkle(scene)));
        printAgreement(std::string(name) + " replay", a);
        CHECK(a.coverageDiffers == 0);
        for (const compare::LayerAgreement& l : a.layers) {
            INFO(name << " " << l.name << ": " << l.outliers << " of " << l.values
                      << " values beyond tolerance, max |d| " << l.maxAbs);
            CHECK(l.values > 0);
            CHECK(l.outliers == 0);
        }
        // The stored position is used as is.
        CHECK(std::memcmp(cpu.layers.position.data(), g.frame.layers.position.data(),
                          cpu.layers.position.size() * sizeof(float)) == 0);
    }
}

TEST_CASE("the porter's replay workflow: sandref-gl --dump-gbuffer, sandref relight, sandref diff",
          "[gl][replay][cli]") {
    SANDREF_REQUIRE_GL(ctx);
    // docs/gpu-porting.md §6 end to end, on the command line: the dump is relit by the
    // `sandref relight` binary and the GL lighting output diffed with `sandref diff`, whose
    // exit status decides (its value rule fails |d| > abs and |d| > rel |ref|, at most 2x
    // stricter than spec §12.3's abs + rel |ref|). Strict row for diffuse, rim, ocean, sparkle
    // and Compose's float output; loose for glint and the beauty (glint exponent 512).
    const auto dir = test::tempDir("gl-relight-cli");
    const std::string scene = scenePath("all-layers");
    REQUIRE(
        runTool(false,
                "render " + scene + " --width 160 --height 90 -o gl.exr --dump-gbuffer gb.exr -q",
                dir) == 0);
    REQUIRE(runTool(true, "relight gb.exr " + scene + " -o relit.exr -q", dir) == 0);
    CHECK(runTool(true,
                  "diff relit.exr gl.exr --layers diffuse,rim,ocean,sparkle,compose "
                  "--fail 1e-5 --failrelative 1e-4",
                  dir) == 0);
    CHECK(runTool(true,
                  "diff relit.exr gl.exr --layers beauty,glint --fail 1e-4 --failrelative 2e-3",
                  dir) == 0);
    // The same diff fails when the GL side renders one term differently (rim power 5 -> 5.5).
    REQUIRE(
        runTool(false,
                "render " + scene +
                    " --width 160 --height 90 -o gl-bug.exr -q --set materials.sand.rim.power=5.5",
                dir) == 0);
    CHECK(runTool(true, "diff relit.exr gl-bug.exr --layers rim --fail 1e-5 --failrelative 1e-4",
                  dir) == 1);
    std::filesystem::remove_all(dir);
}

TEST_CASE("textures read from a `sandref textures` export render the same frame",
          "[gl][textures]") {
    SANDREF_REQUIRE_GL(ctx);
    // GlOptions::textureDir uploads the export's files (rows reversed, checksums checked) in
    // place of the texture module's memory: the frame is bit for bit the same. An export made
    // for other generator parameters is refused.
    const Scene scene = loadScene(scenePath("all-layers"), smallSize());
    const TextureSet set = prepareTextures(scene, analyseNeeds(scene));
    std::vector<const Texture*> list;
    for (const auto& t : set.owned) {
        list.push_back(t.get());
    }
    const auto dir = test::tempDir("gl-export");
    exportTextures(list, dir.string());
    const gl::GlFrame a = gl::renderGl(*ctx, scene);
    gl::GlOptions fromFiles;
    fromFiles.textureDir = dir.string();
    const gl::GlFrame b = gl::renderGl(*ctx, scene, fromFiles);
    const std::vector<ExrChannel> ca = exrChannels(scene, a.frame);
    const std::vector<ExrChannel> cb = exrChannels(scene, b.frame);
    REQUIRE(ca.size() == cb.size());
    const std::size_t n = 160u * 90u;
    std::size_t differ = 0;
    for (std::size_t c = 0; c < ca.size(); ++c) {
        for (std::size_t p = 0; p < n; ++p) {
            const float va = ca[c].plane[p * static_cast<std::size_t>(ca[c].stride)];
            const float vb = cb[c].plane[p * static_cast<std::size_t>(cb[c].stride)];
            differ += std::memcmp(&va, &vb, sizeof va) != 0 ? 1u : 0u;
        }
    }
    CHECK(differ == 0);
    const Scene other =
        loadScene(scenePath("all-layers"), {{"render.width", "160", ""},
                                            {"render.height", "90", ""},
                                            {"materials.sand.glitter.seed", "5", ""}});
    CHECK_THROWS_WITH(gl::renderGl(*ctx, other, fromFiles),
                      Catch::Matchers::Contains("texture \"glitter\" was exported with another"));
    std::filesystem::remove_all(dir);
}

TEST_CASE("an export with two textures of one name uploads each where it belongs",
          "[gl][textures]") {
    SANDREF_REQUIRE_GL(ctx);
    // A second material with its own glitter map: two textures named "glitter", exported as
    // glitter and glitter-2, each found by its parameters.
    const Scene scene =
        loadScene(scenePath("all-layers"), {{"render.width", "160", ""},
                                            {"render.height", "90", ""},
                                            {"materials.other.glitter.seed", "5", ""}});
    const TextureSet set = prepareTextures(scene, analyseNeeds(scene));
    std::vector<const Texture*> list;
    int glitters = 0;
    for (const auto& t : set.owned) {
        list.push_back(t.get());
        glitters += t->name == "glitter" ? 1 : 0;
    }
    REQUIRE(glitters == 2);
    const auto dir = test::tempDir("gl-export-two");
    exportTextures(list, dir.string());
    CHECK(std::filesystem::exists(dir / "glitter-2_mip0.png"));
    gl::GlOptions fromFiles;
    fromFiles.textureDir = dir.string();
    CHECK_NOTHROW(gl::renderGl(*ctx, scene, fromFiles));
    std::filesystem::remove_all(dir);
}
