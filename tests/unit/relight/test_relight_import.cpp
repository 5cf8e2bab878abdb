// The relight module's entry points called directly (sandref/relight/gbuffer_import.h,
// docs/relight.md): the depth and normal conventions, the schema, the import of a G-buffer
// built in memory into the lighting pass's view, and the reading of a G-buffer file. The
// command line's relight tests (tests/unit/cli) run the same code through `sandref relight`.
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "sandref/core/error.h"
#include "sandref/image/image_files.h"
#include "sandref/passes/camera.h"
#include "sandref/relight/gbuffer_conventions.h"
#include "sandref/relight/gbuffer_import.h"
#include "sandref/relight/gbuffer_schema.h"
#include "sandref/scene/needs.h"
#include "sandref/scene/scene_loader.h"
#include "support/cli.h"
#include "support/scenes.h"

namespace fs = std::filesystem;
using namespace sandref;
using namespace sandref::relight;
using Catch::Matchers::Contains;
using Catch::Matchers::Equals;

namespace {

// The one-material scene at 4 x 2 (camera near 0.1, far 1000: the scene defaults).
Scene smallScene() {
    return parseScene(test::minimalScene(), "small.json",
                      {{"render.width", "4"}, {"render.height", "2"}});
}

// A 4 x 2 G-buffer named g.exr holding `channels`, each plane given pixel by pixel.
GBufferImage image(const std::vector<std::pair<std::string, std::vector<float>>>& channels) {
    GBufferImage img;
    img.file = "g.exr";
    img.width = 4;
    img.height = 2;
    for (const auto& [name, plane] : channels) {
        img.channels.push_back(name);
    }
    img.fileChannels = img.channels;
    const std::size_t nc = channels.size();
    resizeForOverwrite(img.values, 8 * nc);
    for (std::size_t c = 0; c < nc; ++c) {
        REQUIRE(channels[c].second.size() == 8);
        for (std::size_t p = 0; p < 8; ++p) {
            img.values[p * nc + c] = channels[c].second[p];
        }
    }
    return img;
}

std::vector<float> all(float v) {
    return std::vector<float>(8, v);
}

} // namespace

TEST_CASE("each depth convention's near and far planes give the camera's near and far",
          "[relight]") {
    const double n = 0.5, f = 100.0;
    const auto Z = [&](DepthConvention c, double d) { return viewDepth(c, d, n, f); };
    CHECK(Z(DepthConvention::Window, 0.0) == Approx(n).epsilon(1e-12));
    CHECK(Z(DepthConvention::Window, 1.0) == Approx(f).epsilon(1e-12));
    CHECK(Z(DepthConvention::Window01, 0.0) == Approx(n).epsilon(1e-12));
    CHECK(Z(DepthConvention::Window01, 1.0) == Approx(f).epsilon(1e-12));
    CHECK(Z(DepthConvention::Reversed, 1.0) == Approx(n).epsilon(1e-12));
    CHECK(Z(DepthConvention::Reversed, 0.0) == Approx(f).epsilon(1e-12));
    CHECK(Z(DepthConvention::Ndc, -1.0) == Approx(n).epsilon(1e-12));
    CHECK(Z(DepthConvention::Ndc, 1.0) == Approx(f).epsilon(1e-12));
    CHECK(Z(DepthConvention::ReversedInfinite, 0.25) == 4.0 * n); // d = near / Z
    CHECK(Z(DepthConvention::View, 7.25) == 7.25);
    // The cleared values mark nothing drawn; NaN is never drawn.
    CHECK_FALSE(depthCovered(DepthConvention::Window, 1.0f));
    CHECK(depthCovered(DepthConvention::Window, 0.5f));
    CHECK_FALSE(depthCovered(DepthConvention::Reversed, 0.0f));
    CHECK_FALSE(depthCovered(DepthConvention::View, 0.0f));
    CHECK(depthCovered(DepthConvention::View, 3.0f));
    CHECK_FALSE(depthCovered(DepthConvention::Ndc, std::nanf("")));
    // Every name reads back as its convention; a wrong one is an InputError naming the option.
    for (const DepthConvention c : kDepthConventions) {
        CHECK(depthConvention(name(c)) == c);
    }
    CHECK_THROWS_WITH(depthConvention("zbuffer"), Contains("--depth"));
}

TEST_CASE("normal encodings decode to the stored direction", "[relight]") {
    const auto same = [](Vec3 v, float x, float y, float z) {
        return v.x == x && v.y == y && v.z == z;
    };
    CHECK(same(decodeNormal(NormalEncoding::Signed, 0.6f, 0.0f, 0.8f), 0.6f, 0.0f, 0.8f));
    CHECK(same(decodeNormal(NormalEncoding::Unorm, 1.0f, 0.5f, 0.5f), 1.0f, 0.0f, 0.0f));
    CHECK(same(decodeNormal(NormalEncoding::Octahedral, 0.0f, 0.0f, 0.0f), 0.0f, 0.0f, 1.0f));
    CHECK(same(decodeNormal(NormalEncoding::Octahedral, 1.0f, 0.0f, 0.0f), 1.0f, 0.0f, 0.0f));
    CHECK(same(decodeNormal(NormalEncoding::Octahedral, 1.0f, 1.0f, 0.0f), 0.0f, 0.0f, -1.0f));
    CHECK(same(decodeNormal(NormalEncoding::OctahedralUnorm, 0.5f, 0.5f, 0.0f), 0.0f, 0.0f, 1.0f));
    CHECK(twoChannels(NormalEncoding::Octahedral));
    CHECK_FALSE(twoChannels(NormalEncoding::Unorm));
}

TEST_CASE("the schema's table has a line per row and names every channel once", "[relight]") {
    const std::vector<std::string> names = schemaChannels();
    std::size_t listed = 0;
    for (const SchemaRow& r : gbufferSchema()) {
        listed += r.channels.size();
    }
    CHECK(names.size() == listed);
    CHECK(isSchemaChannel("windowDepth"));
    CHECK(isSchemaChannel("Nshade.Z"));
    CHECK_FALSE(isSchemaChannel("beauty.R"));
    const std::string table = schemaTable();
    CHECK(static_cast<std::size_t>(std::count(table.begin(), table.end(), '\n')) ==
          gbufferSchema().size() + 1);
}

TEST_CASE("importGBuffer lists every missing channel in one message", "[relight]") {
    const Scene scene = smallScene();
    const FrameNeeds needs = analyseNeeds(scene);
    GBufferImage img = image({{"albedo.R", all(0.5f)},
                              {"albedo.G", all(0.5f)},
                              {"albedo.B", all(0.5f)},
                              {"Nshade.X", all(0.0f)}});
    CHECK_THROWS_WITH(importGBuffer(std::move(img), scene, needs, {}),
                      Contains("g.exr: 4 channels missing: 'windowDepth': the depth (--depth "
                               "window), needed to reconstruct the position") &&
                          Contains("; 'Nshade.Y': the shading normal; 'Nshade.Z': the shading "
                                   "normal; 'A': coverage (no materialId and no depth channel; "
                                   "A >= 0.5 marks a drawn pixel)\nthe file's channels: "
                                   "albedo.R, albedo.G, albedo.B, Nshade.X\n"));
}

TEST_CASE("importGBuffer: coverage from the window depth, unorm normals decoded in place",
          "[relight]") {
    const Scene scene = smallScene();
    const FrameNeeds needs = analyseNeeds(scene);
    std::vector<float> depth = all(0.5f);
    depth[0] = 1.0f; // pixel (0, 0): cleared, nothing drawn
    GBufferImportOptions opt;
    opt.normalEncoding = "unorm";
    const ImportedGBuffer g = importGBuffer(image({{"windowDepth", depth},
                                                   {"Nshade.X", all(0.75f)},
                                                   {"Nshade.Y", all(0.5f)},
                                                   {"Nshade.Z", all(1.0f)},
                                                   {"albedo.R", all(0.25f)},
                                                   {"albedo.G", all(0.5f)},
                                                   {"albedo.B", all(1.0f)}}),
                                            scene, needs, opt);
    CHECK(g.material[0] == GBuffer::kNoMaterial);
    for (std::size_t i = 1; i < 8; ++i) {
        CHECK(g.material[i] == 0);
    }
    CHECK(g.positionSource() == "reconstructed");
    CHECK_FALSE(g.storedPosition);
    CHECK(g.view.windowDepth.at(3) == 0.5f); // the lighting pass reconstructs P from it
    CHECK_FALSE(g.view.hasPosition());
    CHECK(g.view.normal[0].at(5) == 0.5f); // 2 * 0.75 - 1
    CHECK(g.view.normal[1].at(5) == 0.0f);
    CHECK(g.view.normal[2].at(5) == 1.0f);
    CHECK(g.view.albedo[0].at(2) == 0.25f);
    CHECK_THAT(g.read,
               Equals(std::vector<std::string>{"windowDepth", "albedo.R", "albedo.G", "albedo.B",
                                               "Nshade.X", "Nshade.Y", "Nshade.Z"}));
}

TEST_CASE("importGBuffer: a view depth gives the double position of the pixel's ray", "[relight]") {
    const Scene scene = smallScene();
    const FrameNeeds needs = analyseNeeds(scene);
    std::vector<float> Z = all(5.0f);
    Z[6] = 0.0f; // pixel (2, 1): nothing drawn
    GBufferImportOptions opt;
    opt.depth = "view";
    const ImportedGBuffer g = importGBuffer(image({{"Z", Z},
                                                   {"Nshade.X", all(0.0f)},
                                                   {"Nshade.Y", all(1.0f)},
                                                   {"Nshade.Z", all(0.0f)},
                                                   {"albedo.R", all(0.5f)},
                                                   {"albedo.G", all(0.5f)},
                                                   {"albedo.B", all(0.5f)}}),
                                            scene, needs, opt);
    CHECK(g.positionSource() == "reconstructed (--depth view)");
    const CameraSetup cam = makeCameraSetup(scene.camera, 4, 2);
    REQUIRE(g.view.hasPosition());
    for (int y = 0; y < 2; ++y) {
        for (int x = 0; x < 4; ++x) {
            const std::size_t i = g.view.index(x, y);
            const Vec3 want = i == 6 ? Vec3{0.0f} : Vec3(pointAtViewDepth(cam, x, y, 5.0));
            INFO("pixel " << x << ", " << y);
            CHECK(g.view.position[0].at(i) == want.x);
            CHECK(g.view.position[1].at(i) == want.y);
            CHECK(g.view.position[2].at(i) == want.z);
        }
    }
    CHECK(g.material[6] == GBuffer::kNoMaterial);
}

TEST_CASE("importGBuffer names the file, channel and pixel of a bad material index", "[relight]") {
    const Scene scene = smallScene();
    const FrameNeeds needs = analyseNeeds(scene);
    std::vector<float> id = all(0.0f);
    id[1] = 3.0f;
    CHECK_THROWS_WITH(importGBuffer(image({{"windowDepth", all(0.5f)},
                                           {"materialId", id},
                                           {"Nshade.X", all(0.0f)},
                                           {"Nshade.Y", all(1.0f)},
                                           {"Nshade.Z", all(0.0f)},
                                           {"albedo.R", all(0.5f)},
                                           {"albedo.G", all(0.5f)},
                                           {"albedo.B", all(0.5f)}}),
                                    scene, needs, {}),
                      Equals("g.exr: channel 'materialId', pixel (1, 0): 3.000000 is not -1 or "
                             "a material index 0..0"));
}

TEST_CASE("readGBufferFile decodes only the schema's channels and flips rows on request",
          "[relight]") {
    const fs::path dir = test::tempDir("relight-read");
    const std::string file = (dir / "g.exr").string();
    // Two planes of 4 x 2: windowDepth = pixel index, beauty.R (not in the schema) = -1.
    std::vector<float> depth(8), other(8, -1.0f);
    for (std::size_t i = 0; i < 8; ++i) {
        depth[i] = static_cast<float>(i);
    }
    const std::vector<ExrChannel> channels{{"beauty.R", other.data(), 1},
                                           {"windowDepth", depth.data(), 1}};
    writeExrFile(file, file, 4, 2, channels, {}, 1);
    const GBufferImage img = readGBufferFile(file, {});
    CHECK(img.width == 4);
    CHECK(img.height == 2);
    CHECK_THAT(img.channels, Equals(std::vector<std::string>{"windowDepth"}));
    CHECK_THAT(img.fileChannels, Equals(std::vector<std::string>{"beauty.R", "windowDepth"}));
    CHECK(img.values[0] == 0.0f);
    CHECK(img.values[7] == 7.0f);
    GBufferImportOptions flip;
    flip.flipY = true;
    const GBufferImage flipped = readGBufferFile(file, flip);
    CHECK(flipped.values[0] == 4.0f); // row 1 first
    CHECK(flipped.values[7] == 3.0f);
    // A region of a larger frame is not a G-buffer.
    const std::string region = (dir / "region.exr").string();
    writeExrFile(region, region, 4, 2, channels, {}, 1, ExrCompression::Rle, Rect{1, 0, 3, 2});
    CHECK_THROWS_WITH(readGBufferFile(region, {}),
                      Equals(region + ": holds pixels (1, 0)-(3, 2) of a 4x2 frame; a G-buffer "
                                      "must be the whole frame (sandref merge joins regions, "
                                      "docs/regions.md)"));
    fs::remove_all(dir);
}
