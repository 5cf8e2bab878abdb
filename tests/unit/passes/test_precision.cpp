// The double pipeline (render.precision = "double", docs/accuracy.md): a frame is the double
// evaluation of the same code rounded once, its texture lookups agree with float's, and the
// truth preset and the EXR header say what was computed. Its determinism for any thread count
// and tile size is tested with supersampling's (test_supersample.cpp).
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <variant>
#include <vector>

#include <catch2/catch.hpp>

#include "sandref/passes/frame.h"
#include "sandref/passes/frame_output.h"
#include "sandref/passes/lighting.h"
#include "sandref/passes/memory.h"
#include "sandref/scene/needs.h"
#include "sandref/scene/scene_loader.h"
#include "sandref/shading/detail/shade_pixel.h"
#include "src/passes/light_culling.h"
#include "src/texture/sampler_lookups.h"
#include "support/bits.h"
#include "support/errors.h"
#include "support/scenes.h"

using namespace sandref;

namespace {

// A flat plane from above under a tilted coloured sun, diffuse layer only: every covered pixel
// has N = +Y and the same light, so its value is one shadePixel evaluation.
std::string diffusePlane(const std::string& precision) {
    test::FlatPlane p;
    p.renderExtra = R"(, "layers": { "ocean": false, "glint": false, "sparkle": false, )"
                    R"("rim": false }, "precision": ")" +
                    precision + R"(")";
    p.lights = R"([ { "type": "directional", "direction": [0.3, 0.8, 0.2], )"
               R"("color": [1, 0.9, 0.7], "intensity": 1.7 } ])";
    p.material = R"("albedoLinear": [0.5, 0.25, 1], "glitter": { "enabled": false })";
    return test::flatPlaneScene(p);
}

std::string attribute(const std::vector<ExrAttribute>& attrs, const std::string& name) {
    for (const ExrAttribute& a : attrs) {
        if (a.name == name) {
            return std::get<std::string>(a.value);
        }
    }
    return "";
}

} // namespace

TEST_CASE("precision: a double frame is the double evaluation rounded once",
          "[render][precision]") {
    const Scene dbl = parseScene(diffusePlane("double"), "plane.json");
    const Scene flt = parseScene(diffusePlane("float"), "plane.json");
    REQUIRE(dbl.render.precision == Precision::Double);
    const FrameNeeds needs = analyseNeeds(dbl);
    // The oracle: shadePixel in double on the scene's (float) inputs, widened.
    ShadeInput<double> in;
    in.N = DVec3(0.0, 1.0, 0.0);
    in.V = DVec3(0.0, 1.0, 0.0); // no view-dependent layer is on
    in.albedo = DVec3(dbl.materials[0].albedo);
    in.roughness = static_cast<double>(dbl.materials[0].roughness);
    const Light& sun = dbl.lights[0];
    const LightSample<double> light{DVec3(sun.direction),
                                    DVec3(sun.color) * static_cast<double>(sun.intensity)};
    const ShadeResult<double> want =
        shadePixel<double>(in, materialTerms<double>(needs.shading[0]), DVec3(dbl.ambient),
                           std::span<const LightSample<double>>(&light, 1));
    const Vec3 expected(want.total);
    REQUIRE(expected.x > 0.1f);

    const Frame fd = render(dbl);
    const Frame ff = render(flt);
    const std::size_t n = static_cast<std::size_t>(fd.layers.width * fd.layers.height);
    std::size_t covered = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (fd.layers.beauty[4 * i + 3] == 0.0f) {
            continue;
        }
        ++covered;
        for (std::size_t c = 0; c < 3; ++c) {
            CAPTURE(i, c);
            // Bit for bit the oracle's value ...
            CHECK(test::sameBits(fd.layers.beauty[4 * i + c], expected[static_cast<int>(c)]));
            // ... and float's within a few of its own roundings.
            const float f = ff.layers.beauty[4 * i + c];
            CHECK(std::abs(f - expected[static_cast<int>(c)]) <= 8.0f * 6e-8f * expected[c]);
        }
    }
    CHECK(covered == 33u * 33u);
    CHECK(fd.stats.precision == Precision::Double);
}

TEST_CASE("precision: the double lighting frame forms C I from the widened C and I",
          "[lighting][precision]") {
    const Scene scene = parseScene(diffusePlane("double"), "plane.json");
    const FrameNeeds needs = analyseNeeds(scene);
    const Light& sun = scene.lights[0]; // color (1, 0.9, 0.7), intensity 1.7
    const LightingFrameD lfd = makeLightingFrame<double>(scene, needs, CameraSetup{});
    const LightingFrame lff = makeLightingFrame<float>(scene, needs, CameraSetup{});
    REQUIRE(lfd.lights.size() == 1u);
    REQUIRE(lff.lights.size() == 1u);
    const DVec3 wide = DVec3(sun.color) * static_cast<double>(sun.intensity);
    const Vec3 narrow = sun.color * sun.intensity;
    for (int c = 0; c < 3; ++c) {
        CAPTURE(c);
        CHECK(std::bit_cast<std::uint64_t>(lfd.lights[0].CI[c]) ==
              std::bit_cast<std::uint64_t>(wide[c]));
        CHECK(test::sameBits(lff.lights[0].CI[c], narrow[c]));
    }
    // 0.9 * 1.7 and 0.7 * 1.7 round in float: the float product widened is another value.
    CHECK(static_cast<double>(narrow.y) != wide.y);
    CHECK(static_cast<double>(narrow.z) != wide.z);
    REQUIRE(lfd.materials.size() == needs.shading.size());
    CHECK(lfd.materials[0].sand == needs.shading[0].sand);
}

TEST_CASE("precision: both pipelines cull a tile's lights alike", "[lighting][precision]") {
    // One covered pixel near the origin; a point light far beyond its range of it.
    const std::uint16_t material = 0;
    const double depthD = 0.5;
    const float depthF = 0.5f;
    GBufferViewT<double> vd;
    GBufferView vf;
    vd.width = vd.height = vf.width = vf.height = 1;
    vd.material = vf.material = &material;
    vd.windowDepth = {&depthD, 1};
    vf.windowDepth = {&depthF, 1};
    CameraSetup cam;
    cam.width = cam.height = 1;
    Light far;
    far.type = LightType::Point;
    far.position = Vec3{0.0f, 500.0f, 0.0f};
    far.range = 1.0f;
    const auto culled = [&](const Light& light) {
        LightingFrameD lfd;
        LightingFrame lff;
        lfd.camera = lff.camera = cam;
        lfd.invViewProj = inverseViewProj<double>(cam);
        lff.invViewProj = inverseViewProj<float>(cam);
        lfd.lights.push_back(FrameLightD{light, lightCI<double>(light)});
        lff.lights.push_back(FrameLight{light, lightCI<float>(light)});
        std::vector<FrameLightD> keptD;
        std::vector<FrameLight> keptF;
        const std::uint64_t d = detail::cullTileLights(lfd, vd, Rect{0, 0, 1, 1}, keptD);
        const std::uint64_t f = detail::cullTileLights(lff, vf, Rect{0, 0, 1, 1}, keptF);
        CHECK(d + keptD.size() == 1u);
        CHECK(f + keptF.size() == 1u);
        CHECK(d == f);
        return d;
    };
    CHECK(culled(far) == 1u);
    // C I = 1e-30 * 1e-20 is 0 in float but not in double: zero irradiance is the float C I's at
    // either precision, so neither pipeline culls the light (the per-pixel skip takes it).
    Light faint = far;
    faint.color = Vec3{1e-30f};
    faint.intensity = 1e-20f;
    REQUIRE(lightCI<double>(faint).x > 0.0);
    REQUIRE(lightCI<float>(faint).x == 0.0f);
    CHECK(culled(faint) == 0u);
}

TEST_CASE("precision: the double frame's G-buffer outputs are the double values rounded",
          "[render][precision]") {
    const std::string path = std::string(SANDREF_SOURCE_DIR) + "/scenes/dunes.json";
    const std::vector<Override> size{{"render.width", "96"}, {"render.height", "54"}};
    auto ov = size;
    ov.push_back({"render.precision", "double"});
    const Frame ff = render(loadScene(path, size));
    const Frame fd = render(loadScene(path, ov));
    // Coverage and ids do not depend on the precision; the window depth is the same plane
    // evaluated in double, so it rounds to the float frame's value; normals move by float's
    // rounding of the normal pipeline (or more where a glitter texel flips).
    CHECK(fd.gbuffer.material == ff.gbuffer.material);
    CHECK(test::sameBits(fd.gbuffer.depth, ff.gbuffer.depth));
    std::size_t close = 0, covered = 0, moved = 0;
    for (std::size_t i = 0; i < ff.gbuffer.material.size(); ++i) {
        if (!ff.gbuffer.covered(i)) {
            continue;
        }
        ++covered;
        float d = 0.0f;
        for (std::size_t c = 0; c < 3; ++c) {
            d = std::max(d, std::abs(fd.gbuffer.normal[3 * i + c] - ff.gbuffer.normal[3 * i + c]));
        }
        close += d <= 1e-5f ? 1 : 0;
        moved += d > 0.0f ? 1 : 0;
    }
    REQUIRE(covered > 0);
    CHECK(close >= covered * 95 / 100);
    CHECK(moved > covered / 10); // the pipeline did run in double
}

TEST_CASE("precision: double texture lookups agree with float's and are exact at texel centres",
          "[texture][precision]") {
    // A 16x16 RGBA8 map with every texel distinct, mipmapped.
    Texture tex;
    tex.format = TexelFormat::RGBA8;
    tex.colorSpace = ColorSpace::Linear;
    TextureLevel l0;
    l0.width = l0.height = 16;
    l0.bytes.resize(16 * 16 * 4);
    for (std::size_t i = 0; i < l0.bytes.size(); ++i) {
        l0.bytes[i] = static_cast<std::uint8_t>((i * 37u + i / 64u * 11u) & 0xffu);
    }
    tex.levels.push_back(l0);
    buildBoxMips(tex);
    SamplerDesc s;
    s.filter = Filter::Trilinear;
    s.maxAniso = 1;
    std::vector<Vec2> uv, dx, dy;
    std::vector<DVec2> uvD, dxD, dyD;
    for (int k = 0; k < 200; ++k) {
        const float u = 0.013f * static_cast<float>(k) - 0.6f, v = 0.0071f * static_cast<float>(k);
        const float f = 0.002f * static_cast<float>(k % 40);
        uv.emplace_back(u, v);
        dx.emplace_back(f, 0.3f * f);
        dy.emplace_back(-0.2f * f, 0.7f * f);
        uvD.emplace_back(uv.back());
        dxD.emplace_back(dx.back());
        dyD.emplace_back(dy.back());
    }
    std::vector<Vec4> outF(uv.size());
    std::vector<DVec4> outD(uv.size());
    sampleBatch(tex, s, uv.size(), uv.data(), dx.data(), dy.data(), outF.data());
    sampleBatch(tex, s, uv.size(), uvD.data(), dxD.data(), dyD.data(), outD.data());
    for (std::size_t k = 0; k < uv.size(); ++k) {
        CAPTURE(k);
        for (int c = 0; c < 4; ++c) {
            CHECK(std::abs(static_cast<double>(outF[k][c]) - outD[k][c]) <= 2e-6);
        }
    }
    // Bilinear at texel centres: the stored texel itself, in both precisions.
    s.filter = Filter::Bilinear;
    for (int j = 0; j < 16; j += 5) {
        for (int i = 0; i < 16; i += 3) {
            const DVec2 c((i + 0.5) / 16.0, (j + 0.5) / 16.0);
            DVec4 got;
            const DVec2 zero(0.0);
            sampleBatch(tex, s, 1, &c, &zero, &zero, &got);
            const std::size_t t = 4u * static_cast<std::size_t>(j * 16 + i);
            CHECK(got.x == static_cast<double>(static_cast<float>(l0.bytes[t]) / 255.0f));
            CHECK(got.w == static_cast<double>(static_cast<float>(l0.bytes[t + 3]) / 255.0f));
        }
    }
}

TEST_CASE("precision: the truth preset, the header and the memory estimate", "[precision][scene]") {
    const std::string path = std::string(SANDREF_SOURCE_DIR) + "/scenes/dunes.json";
    const Scene truth = loadScene(path, {{"render.precision", "double", "--truth"},
                                         {"render.samplesPerPixel", "256", "--truth"},
                                         {"render.width", "8"},
                                         {"render.height", "8"}});
    CHECK(truth.render.precision == Precision::Double);
    Frame f;
    CHECK(attribute(exrAttributes(truth, f), "sandref:precision") == "double");
    CHECK(attribute(exrAttributes(truth, f), "sandref:mode") == "truth");
    const Scene match = loadScene(path, {{"render.width", "8"}, {"render.height", "8"}});
    CHECK(attribute(exrAttributes(match, f), "sandref:precision") == "float");
    CHECK(attribute(exrAttributes(match, f), "sandref:mode") == "match");
    const Scene dbl1 = loadScene(path, {{"render.precision", "double"}});
    CHECK(attribute(exrAttributes(dbl1, f), "sandref:mode") == "custom");
    CHECK(test::errorOf([&] {
              (void)loadScene(path, {{"render.precision", "half"}});
          }).find("render.precision") != std::string::npos);

    // 1080p: the double frame at one sample holds the double sums (no second visibility
    // buffer); the truth frame stays below twice the float one-sample frame.
    const std::vector<Override> hd{{"render.width", "1920"}, {"render.height", "1080"}};
    const Scene one = loadScene(path, hd);
    auto ov = hd;
    ov.push_back({"render.precision", "double"});
    const Scene d1 = loadScene(path, ov);
    ov.push_back({"render.samplesPerPixel", "256"});
    const Scene t = loadScene(path, ov);
    const MemoryEstimate a = estimateMemory(one, analyseNeeds(one));
    const MemoryEstimate b = estimateMemory(d1, analyseNeeds(d1));
    const MemoryEstimate c = estimateMemory(t, analyseNeeds(t));
    CHECK(a.accumulation == 0);
    CHECK(b.accumulation + b.raster == c.accumulation);
    CHECK(c.total() < 2 * a.total());
}
