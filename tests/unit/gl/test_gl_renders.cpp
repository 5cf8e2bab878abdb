// The GL port's full renders against the reference: the project's rule for nearestLod0 lookups
// and its failure on a deliberate bug, the per-scene statistics of filtered lookups, Compose and
// Copy, and the shipped profiles judging sandref-gl's frames (docs/gpu-agreement.md).
//
// Every test needs an OpenGL 4.5 core context through EGL's surfaceless platform. Where none
// can be started, the test prints "SANDREF_GL_SKIP: <reason>" and returns; ctest reports it as
// skipped through the SKIP_REGULAR_EXPRESSION property set in CMakeLists.txt.
#include <cmath>
#include <cstdio>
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
#include "sandref/passes/frame.h"
#include "sandref/passes/frame_output.h"
#include "sandref/passes/post.h"
#include "sandref/scene/scene_loader.h"
#include "sandref/texture/texture_io.h"
#include "support/cli.h"

using namespace sandref;
using namespace sandref::test::glfiles;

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
