// The GL port against the reference: uploaded texture levels, coverage, analytic shading
// values, the G-buffer replay, and full-render agreement (docs/gl-port.md,
// docs/gpu-agreement.md).
//
// Every test needs an OpenGL 4.5 core context through EGL's surfaceless platform. Where none
// can be started, the test prints "SANDREF_GL_SKIP: <reason>" and returns; ctest reports it as
// skipped through the SKIP_REGULAR_EXPRESSION property set in CMakeLists.txt.
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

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

namespace {

// The process's context, started once; null with the reason when EGL or GL 4.5 is missing.
gl::Context* context(std::string& why) {
    static std::unique_ptr<gl::Context> ctx;
    static std::string reason;
    static bool tried = false;
    if (!tried) {
        tried = true;
        try {
            ctx = std::make_unique<gl::Context>();
        } catch (const gl::GlUnavailable& e) {
            reason = e.what();
        }
    }
    why = reason;
    return ctx.get();
}

#define SANDREF_REQUIRE_GL(ctx)                                                                    \
    std::string glWhy;                                                                             \
    gl::Context* ctx = context(glWhy);                                                             \
    if (ctx == nullptr) {                                                                          \
        std::cout << "SANDREF_GL_SKIP: " << glWhy << std::endl;                                    \
        return;                                                                                    \
    }

const std::array<const char*, 5> kScenes = {"dunes", "snow", "night", "all-layers", "pillar"};

std::string scenePath(const std::string& name) {
    return test::kSource + "/scenes/" + name + ".json";
}

// Small frames for CI: 160x90 (an even height, so quads pair the same rows either way).
std::vector<Override> smallSize() {
    return {{"render.width", "160", ""}, {"render.height", "90", ""}};
}

// The full-render convention of spec §12.3: llvmpipe builds its attribute planes from the
// unsnapped vertices, so the reference renders with render.interpolation = unsnapped.
std::vector<Override> withSampling(const std::string& sampling) {
    std::vector<Override> ov = smallSize();
    ov.push_back({"render.sampling", sampling, ""});
    return ov;
}

Image toImage(const std::string& name, int w, int h, const std::vector<ExrChannel>& channels) {
    Image img;
    img.file = name;
    img.width = w;
    img.height = h;
    for (const ExrChannel& c : channels) {
        img.channels.push_back(c.name);
    }
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    img.values.resize(n * channels.size());
    for (std::size_t p = 0; p < n; ++p) {
        for (std::size_t c = 0; c < channels.size(); ++c) {
            img.values[p * channels.size() + c] =
                channels[c].plane[p * static_cast<std::size_t>(channels[c].stride)];
        }
    }
    return img;
}

Image frameImage(const std::string& name, const Scene& scene, const Frame& f) {
    return toImage(name, scene.render.width, scene.render.height, exrChannels(scene, f));
}

// Whether a sand material of the scene has an ocean or sparkle lobe exponent above 64 (spec
// §12.3: those layers then take the loose row).
bool highOceanSparkle(const Scene& scene) {
    bool high = false;
    for (const ShadingParams& sp : analyseNeeds(scene).shading) {
        high |= sp.sand && ((sp.ocean.enabled && sp.ocean.exponent > 64.0f) ||
                            (sp.sparkle.enabled && sp.sparkle.exponent > 64.0f));
    }
    return high;
}

void printAgreement(const std::string& what, const compare::Agreement& a) {
    std::printf("%s: coverage differs in %zu of %zu pixels\n", what.c_str(), a.coverageDiffers,
                a.pixels);
    for (const compare::LayerAgreement& l : a.layers) {
        std::printf("  %-8s %.4f %% beyond tolerance, max |d| %.3g, mean |d| %.3g, over the rest "
                    "%.3g\n",
                    l.name.c_str(), 100.0 * l.outlierFraction(), l.maxAbs, l.meanAbs,
                    l.meanAbsInliers);
    }
}

// Runs `sandref-gl <args>` (or, with `cpu`, `sandref <args>`) through the shell in `dir`;
// returns the exit status.
int runTool(bool cpu, const std::string& args, const std::filesystem::path& dir) {
    const std::string cmd = "cd " + dir.string() + " && " +
                            std::string(cpu ? SANDREF_CLI : SANDREF_GL_CLI) + " " + args +
                            " >out.txt 2>err.txt </dev/null";
    const int raw = std::system(cmd.c_str());
    const int status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    if (status != 0) {
        std::cout << args << ": status " << status << "\n" << test::slurp(dir / "err.txt");
    }
    return status;
}

} // namespace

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

namespace {

// The full-render criterion the project enforces for nearestLod0 lookups on matched
// conventions (spec §12.3, "Geometry pass"; docs/gpu-agreement.md): coverage identical; per
// layer at most kMaxOutlierFraction of the covered values beyond the per-pixel tolerance (the
// texel flips of float world-coordinate interpolation), and a mean absolute error below 1e-4
// over the values within it.
constexpr double kMaxOutlierFraction = 0.01;
constexpr double kMaxInlierMeanError = 1e-4;

bool meetsFullRenderRule(const compare::Agreement& a) {
    bool ok = a.coverageDiffers == 0;
    for (const compare::LayerAgreement& l : a.layers) {
        ok = ok && l.outlierFraction() <= kMaxOutlierFraction &&
             l.meanAbsInliers < kMaxInlierMeanError;
    }
    return ok;
}

// Both sides on one scene: the reference with render.interpolation = unsnapped (llvmpipe's
// convention), sandref-gl as it is; `glOnly` overrides apply to the GL side alone.
compare::Agreement fullRender(gl::Context& ctx, const std::string& name,
                              const std::string& sampling,
                              const std::vector<Override>& glOnly = {}) {
    std::vector<Override> ov = withSampling(sampling);
    ov.push_back({"render.interpolation", "unsnapped", ""});
    const Scene scene = loadScene(scenePath(name), ov);
    std::vector<Override> glOv = ov;
    glOv.insert(glOv.end(), glOnly.begin(), glOnly.end());
    const Scene glScene = loadScene(scenePath(name), glOv);
    const Frame ref = render(scene);
    const gl::GlFrame g = gl::renderGl(ctx, glScene);
    const Image ri = frameImage(name + " (reference)", scene, ref);
    const Image ti = frameImage(name + " (gl)", scene, g.frame);
    std::vector<compare::LayerRule> rules = compare::layerRules(ri, highOceanSparkle(scene));
    // Under point lights each side reconstructs P from its own window depth (an ulp apart, a few
    // 1e-4 m at night's 50 m with near = 0.5 m), which the strict row does not absorb under
    // night's 24 lanterns (spec §12.3): such scenes are judged by the loose row throughout.
    bool pointLights = false;
    for (const Light& l : scene.lights) {
        pointLights |= l.type == LightType::Point && l.intensity > 0.0f;
    }
    if (pointLights) {
        for (compare::LayerRule& r : rules) {
            r.tolerance = compare::kLooseTolerance;
        }
    }
    compare::Agreement a = compare::measureAgreement(ri, ti, rules);
    if (sampling != "nearestLod0") {
        // FLIP (LDR) of Compose's display values, pixels both cover.
        compare::CompareOptions opt;
        opt.layers = {"compose"};
        opt.flip.mode = compare::FlipMode::Ldr;
        const compare::CoveredReport r = compare::compareCovered(ri, ti, opt);
        REQUIRE(r.report.layers.size() == 1);
        REQUIRE(r.report.layers[0].flip);
        compare::LayerAgreement flip;
        flip.name = "flip";
        flip.meanAbs = r.report.layers[0].flip->pooled.mean;
        a.layers.push_back(flip);
    }
    printAgreement(name + " " + sampling, a);
    return a;
}

} // namespace

TEST_CASE("full renders with nearestLod0 lookups meet the project's rule of spec 12.3",
          "[gl][compare]") {
    SANDREF_REQUIRE_GL(ctx);
    for (const char* name : kScenes) {
        INFO(name);
        const compare::Agreement a = fullRender(*ctx, name, "nearestLod0");
        CHECK(a.coverageDiffers == 0);
        for (const compare::LayerAgreement& l : a.layers) {
            INFO(l.name << ": " << 100.0 * l.outlierFraction() << " % beyond tolerance, mean |d| "
                        << l.meanAbs << ", over the rest " << l.meanAbsInliers);
            CHECK(l.values > 0);
            CHECK(l.outlierFraction() <= kMaxOutlierFraction);
            CHECK(l.meanAbsInliers < kMaxInlierMeanError);
        }
    }
}

TEST_CASE("the full-render rule fails on a deliberate bug on the GL side", "[gl][compare]") {
    SANDREF_REQUIRE_GL(ctx);
    // One term changed on the GL side only: a test that cannot fail is a defect. Rim power 5 ->
    // 5.5, and the ocean exponent 32 -> 33, each on dunes.
    CHECK(meetsFullRenderRule(fullRender(*ctx, "dunes", "nearestLod0")));
    CHECK_FALSE(meetsFullRenderRule(
        fullRender(*ctx, "dunes", "nearestLod0", {{"materials.sand.rim.power", "5.5", ""}})));
    CHECK_FALSE(meetsFullRenderRule(
        fullRender(*ctx, "dunes", "nearestLod0", {{"materials.sand.ocean.exponent", "33", ""}})));
}

TEST_CASE("full renders with filtered lookups stay within the per-scene statistics",
          "[gl][compare]") {
    SANDREF_REQUIRE_GL(ctx);
    // Trilinear and anisotropic lookups: per-pixel limits do not apply (spec §12.3; llvmpipe's
    // anisotropic filter is an EWA filter). Bounds per scene and sampling, measured at 160x90
    // (docs/gpu-agreement.md) with a margin: the FLIP mean of Compose's display values and the
    // fraction of beauty values beyond the per-pixel tolerance.
    struct Limit {
        const char* scene;
        const char* sampling;
        double flipMean, beautyOutliers;
    };
    const Limit limits[] = {
#include "filtered_limits.inc"
    };
    for (const Limit& lim : limits) {
        INFO(lim.scene << " " << lim.sampling);
        const compare::Agreement a = fullRender(*ctx, lim.scene, lim.sampling);
        CHECK(a.coverageDiffers == 0);
        CHECK(a.layers.front().name == "beauty");
        CHECK(a.layers.front().outlierFraction() <= lim.beautyOutliers);
        CHECK(a.layers.back().name == "flip");
        CHECK(a.layers.back().meanAbs <= lim.flipMean);
    }
}

TEST_CASE("Compose and Copy on the same accumulation buffer agree with the reference's",
          "[gl][compose]") {
    SANDREF_REQUIRE_GL(ctx);
    // Spec §12.3, Compose: both implementations on the *same* accumulation buffer (the GL
    // beauty), float results compared before quantisation; the 8-bit codes may differ by one
    // near a code boundary. dunes: Compose with exposure, contrast and saturation; all-layers:
    // with bloom; snow with --no-post: Copy.
    const std::pair<const char*, bool> cases[] = {
        {"dunes", true}, {"all-layers", true}, {"snow", false}};
    for (const auto& [name, post] : cases) {
        INFO(name);
        std::vector<Override> ov = smallSize();
        if (!post) {
            ov.push_back({"render.compose.enabled", "false", ""});
        }
        const Scene scene = loadScene(scenePath(name), ov);
        const gl::GlFrame g = gl::renderGl(*ctx, scene);
        const int W = scene.render.width, H = scene.render.height;
        const std::size_t n = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
        std::vector<float> rgb(3 * n), cpu(3 * n);
        for (std::size_t i = 0; i < n; ++i) {
            for (std::size_t c = 0; c < 3; ++c) {
                rgb[3 * i + c] = g.frame.layers.beauty[4 * i + c];
            }
        }
        postProcess(scene.render.compose, W, H, rgb.data(), cpu.data());
        std::vector<std::uint8_t> cpu8(3 * n);
        encodeSrgb8(cpu.data(), n, cpu8.data());
        std::size_t beyond = 0, codesOff = 0;
        int maxCodeDiff = 0;
        double maxErr = 0.0;
        for (std::size_t k = 0; k < 3 * n; ++k) {
            const double ref = static_cast<double>(cpu[k]);
            const double d = std::fabs(static_cast<double>(g.frame.display[k]) - ref);
            maxErr = std::max(maxErr, d);
            beyond += d > 1e-5 + 1e-4 * std::fabs(ref) ? 1u : 0u;
            const int dc = static_cast<int>(cpu8[k]) - static_cast<int>(g.frame.srgb8[k]);
            codesOff += dc != 0 ? 1u : 0u;
            maxCodeDiff = std::max(maxCodeDiff, std::abs(dc));
        }
        std::printf("%s Compose: %zu of %zu values beyond the strict tolerance, max |d| %.3g, "
                    "%zu 8-bit codes differ by one\n",
                    name, beyond, 3 * n, maxErr, codesOff);
        CHECK(beyond == 0);
        CHECK(maxCodeDiff <= 1);
    }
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

TEST_CASE("the shipped profiles judge sandref-gl's frames: README step 4, the replay and the "
          "filtered pair",
          "[gl][profile][cli]") {
    SANDREF_REQUIRE_GL(ctx);
    // docs/compare.md, "Profiles": `sandref diff --profile NAME` exits 0 on the agreeing port
    // and 1 on a deliberate one-term bug on the GL side only (rim power 5 -> 5.5). pillar and
    // night have point lights, so their full renders are judged by the loose row throughout
    // (without that switch night fails: 9.4 % of its diffuse values beyond the strict row).
    const auto dir = test::tempDir("gl-profiles");
    const std::string size = " --width 160 --height 90 -q";
    for (const char* name : {"dunes", "pillar", "night"}) {
        INFO(name);
        const std::string scene = scenePath(name);
        REQUIRE(runTool(true,
                        "render " + scene + size +
                            " --sampling nearestLod0 --set render.interpolation=unsnapped -o "
                            "ref.exr",
                        dir) == 0);
        REQUIRE(runTool(false, "render " + scene + size + " --sampling nearestLod0 -o gpu.exr",
                        dir) == 0);
        REQUIRE(runTool(false,
                        "render " + scene + size +
                            " --sampling nearestLod0 -o gpu-rim.exr "
                            "--set materials.sand.rim.power=5.5",
                        dir) == 0);
        CHECK(runTool(true, "diff ref.exr gpu.exr --profile full", dir) == 0);
        CHECK(runTool(true, "diff ref.exr gpu-rim.exr --profile full -q", dir) == 1);
    }
    // The replay: the GL G-buffer dump relit by sandref against the GL lighting output.
    const std::string dunes = scenePath("dunes");
    REQUIRE(runTool(false, "render " + dunes + size + " -o gl.exr --dump-gbuffer gb.exr", dir) ==
            0);
    REQUIRE(runTool(false,
                    "render " + dunes + size + " -o gl-rim.exr --set materials.sand.rim.power=5.5",
                    dir) == 0);
    REQUIRE(runTool(true, "relight gb.exr " + dunes + " -o relit.exr -q", dir) == 0);
    CHECK(runTool(true, "diff relit.exr gl.exr --profile replay", dir) == 0);
    CHECK(runTool(true, "diff relit.exr gl-rim.exr --profile replay -q", dir) == 1);
    // Filtered lookups: the generic bounds pass the aniso16 pair and fail a gross term bug (rim
    // power 5 -> 2.5: FLIP mean 0.185 against 0.061); rim 5.5 (0.073) is within them, which is
    // why term bugs are looked for with nearestLod0 and the full profile.
    REQUIRE(runTool(true,
                    "render " + dunes + size +
                        " --sampling aniso16 --set render.interpolation=unsnapped -o aref.exr",
                    dir) == 0);
    REQUIRE(runTool(false, "render " + dunes + size + " --sampling aniso16 -o agpu.exr", dir) == 0);
    REQUIRE(runTool(false,
                    "render " + dunes + size +
                        " --sampling aniso16 -o agpu-rim.exr --set materials.sand.rim.power=2.5",
                    dir) == 0);
    CHECK(runTool(true, "diff aref.exr agpu.exr --profile filtered", dir) == 0);
    CHECK(runTool(true, "diff aref.exr agpu-rim.exr --profile filtered -q", dir) == 1);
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
