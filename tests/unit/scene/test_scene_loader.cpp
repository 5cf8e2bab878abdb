// Scene file parsing, validation messages and --set overrides (docs/scene-format.md).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sandref/core/error.h"
#include "sandref/mesh/geometry.h"
#include "sandref/scene/scene_loader.h"
#include "support/errors.h"
#include "support/scenes.h"

using namespace sandref;

using sandref::test::errorOf;

namespace {

using sandref::test::minimalScene;

const std::string kDataDir = std::string(SANDREF_SOURCE_DIR) + "/tests/data/scene/";
constexpr double kFloatTol = 1e-6; // float fields parsed from short decimals

double srgbEotf(double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

} // namespace

TEST_CASE("parseScene: a complete scene sets every field", "[scene]") {
    const Scene s = loadScene(kDataDir + "complete.json");
    CHECK(s.version == 1);
    CHECK(s.file == kDataDir + "complete.json");
    // render
    CHECK(s.render.width == 640);
    CHECK(s.render.height == 360);
    CHECK(s.render.tileSize == 32);
    CHECK(s.layerEnabled(Layer::Diffuse));
    CHECK_FALSE(s.layerEnabled(Layer::Ocean));
    CHECK_FALSE(s.layerEnabled(Layer::Rim));
    CHECK(s.outputWanted(Output::Beauty));
    CHECK(s.outputWanted(Output::Depth));
    CHECK(s.outputWanted(Output::ShadingNormal));
    CHECK_FALSE(s.outputWanted(Output::Normal));
    CHECK_FALSE(s.outputWanted(Output::UV));
    CHECK(s.render.derivatives == Derivatives::Fine);
    CHECK(s.render.background.z == Approx(0.3).margin(kFloatTol));
    CHECK_FALSE(s.render.compose.enabled);
    CHECK(s.render.compose.exposure == 2.5f);
    CHECK(s.render.compose.hueShift == -0.25f);
    CHECK(s.render.compose.filter.y == Approx(0.9).margin(kFloatTol));
    CHECK(s.render.compose.bloom.enabled);
    CHECK(s.render.compose.bloom.radius == 12.0f);
    // camera
    CHECK(s.camera.eye == DVec3(10.0, 4.0, 20.0));
    CHECK(s.camera.target == DVec3(0.0, 1.0, 0.0));
    CHECK(s.camera.fovYDeg == 35.0);
    CHECK(s.camera.near == 0.5);
    CHECK(s.camera.far == 2000.0);
    CHECK(s.ambient.x == Approx(0.05).margin(kFloatTol));
    // lights: (3, 4, -12) has length 13
    REQUIRE(s.lights.size() == 2);
    CHECK(s.lights[0].type == LightType::Directional);
    CHECK(s.lights[0].direction.x == Approx(3.0 / 13.0).margin(kFloatTol));
    CHECK(s.lights[0].direction.y == Approx(4.0 / 13.0).margin(kFloatTol));
    CHECK(s.lights[0].direction.z == Approx(-12.0 / 13.0).margin(kFloatTol));
    CHECK(s.lights[0].intensity == 2.0f);
    CHECK(s.lights[1].type == LightType::Point);
    CHECK(s.lights[1].position == Vec3(1.0f, 2.0f, 3.0f));
    CHECK(s.lights[1].falloff == Falloff::None);
    CHECK(s.lights[1].range == 25.0f);
    CHECK(s.lights[1].intensity == 40.0f);
    // materials keep file order: sand, stone, unused
    REQUIRE(s.materials.size() == 3);
    const Material& sand = s.materials[0];
    CHECK(sand.name == "sand");
    CHECK(s.materials[2].name == "unused");
    // sRGB decode: 0.04045 is the linear segment's end (0.04045 / 12.92), 1 stays 1
    CHECK(sand.albedo.x == static_cast<float>(srgbEotf(0.5)));
    CHECK(sand.albedo.x == Approx(0.21404114).margin(kFloatTol)); // published value of sRGB 0.5
    CHECK(sand.albedo.y == static_cast<float>(0.04045 / 12.92));
    CHECK(sand.albedo.z == 1.0f);
    CHECK(sand.roughness == 0.8f);
    CHECK(sand.metalness == 0.1f);
    CHECK(sand.twoSided);
    CHECK(sand.shading.sand);
    CHECK(sand.uvScale == 2.0f);
    CHECK_FALSE(sand.shading.diffuse.enabled);
    CHECK(sand.shading.diffuse.model == DiffuseModel::OrenNayarContrast);
    CHECK(sand.shading.diffuse.gain == 3.0f);
    CHECK(sand.shading.glint.exponent == 1024.0f);
    CHECK(sand.shading.glint.strength == 5.0f);
    CHECK(sand.shading.rim.power == 4.0f);
    CHECK_FALSE(sand.shading.ocean.enabled);
    CHECK(sand.shading.sparkle.enabled);
    CHECK(sand.shading.sparkle.color.z == 0.5f);
    CHECK_FALSE(sand.shading.maskSpecByNdotL);
    CHECK(sand.glitter.strength == 0.75f);
    CHECK(sand.glitter.map.size == 256);
    CHECK(sand.glitter.map.seed == 0xBEEFu);
    CHECK(sand.glitter.map.sigma == 0.3f);
    CHECK_FALSE(sand.glitter.map.sharpMips);
    CHECK(sand.glitter.sampler.wrapU == Wrap::MirroredRepeat);
    CHECK(sand.glitter.sampler.wrapV == Wrap::ClampToEdge);
    CHECK(sand.glitter.sampler.filter == Filter::NearestLod0);
    CHECK(sand.glitter.sampler.maxAniso == 4);
    CHECK(sand.glitter.sampler.lodBias == -0.5f);
    CHECK(sand.glitter.sampler.subTexelBits == 8);
    CHECK(sand.glitter.sampler.mipFractionBits == 6);
    CHECK(sand.sparkleMap.sampler.subTexelBits == 0); // default: unquantised
    CHECK(sand.sparkleMap.map.seed == 77u);
    CHECK(sand.sparkleMap.map.density == 0.01f);
    CHECK(sand.sparkleMap.sampler.filter == Filter::Bilinear);
    CHECK(sand.detail.enabled);
    CHECK(sand.detail.steepnessPower == 2.0f);
    CHECK(sand.detail.wavy.kind == DetailKind::Wavy);
    CHECK(sand.detail.wavy.seed == 0x1234u);
    CHECK(sand.detail.small.kind == DetailKind::Small);
    CHECK(sand.detail.small.tile == 0.5f);
    CHECK(sand.detail.sampler.maxAniso == 1);
    const Material& stone = s.materials[1];
    CHECK(stone.albedo == Vec3(0.2f, 0.25f, 0.3f)); // albedoLinear is taken as is
    REQUIRE(stone.albedoTexture.has_value());
    CHECK(std::filesystem::path(stone.albedoTexture->path) ==
          std::filesystem::path(kDataDir + "textures/stone.png").lexically_normal());
    CHECK(stone.albedoTexture->colorSpace == ColorSpace::Linear);
    CHECK(stone.albedoTexture->sampler.wrapU == Wrap::ClampToEdge);
    CHECK(stone.mapping == Mapping::MeshUV);
    CHECK_FALSE(stone.shading.sand);
    // meshes
    REQUIRE(s.meshes.size() == 2);
    CHECK(s.meshes[0].name == "dunes");
    CHECK(s.meshes[0].kind == MeshKind::HeightField);
    CHECK(s.meshes[0].material == 0);
    CHECK(s.meshes[0].heightField.sizeX == 100.0);
    CHECK(s.meshes[0].heightField.resZ == 32);
    CHECK(s.meshes[0].heightField.seed == 0x6C17u);
    CHECK(s.meshes[0].heightField.wind == DVec2(0.0, 1.0));
    CHECK(s.meshes[0].heightField.ripple == 0.02);
    CHECK(s.meshes[1].kind == MeshKind::Obj);
    CHECK(s.meshes[1].material == 1);
    CHECK(std::filesystem::path(s.meshes[1].objPath) ==
          (std::filesystem::path(SANDREF_SOURCE_DIR) / "scenes/meshes/pillar.obj")
              .lexically_normal());
    CHECK(s.meshes[1].transform.rotateDeg == DVec3(0.0, 45.0, 0.0));
    CHECK(s.meshes[1].transform.scale == DVec3(1.0, 1.5, 1.0));
}

TEST_CASE("parseScene: absent keys take the documented defaults", "[scene]") {
    const Scene s = parseScene(minimalScene(), "mem.json");
    const Camera cam;
    CHECK(s.camera.eye == cam.eye);
    CHECK(s.camera.fovYDeg == 45.0);
    CHECK(s.render.width == 1280);
    CHECK(s.render.height == 720);
    CHECK(s.render.tileSize == 64);
    for (int o = 0; o < static_cast<int>(Output::Count); ++o) {
        CHECK(s.outputWanted(static_cast<Output>(o)));
    }
    // No "lights" key: the spec's default sun, 25 degrees up towards -z.
    REQUIRE(s.lights.size() == 1);
    CHECK(s.lights[0].direction.y ==
          Approx(std::sin(25.0 * 3.14159265358979 / 180.0)).margin(kFloatTol));
    CHECK(s.lights[0].color == Vec3(1.0f, 0.95f, 0.85f));
    const Material& m = s.materials[0];
    CHECK(m.albedo == Material{}.albedo);
    CHECK(m.shading.glint.exponent == 512.0f);
    CHECK(m.shading.ocean.strength == 0.6f);
    CHECK(m.glitter.map == GlitterMapParams{});
    CHECK(m.sparkleMap.map == SparkleMapParams{});
    CHECK(m.detail.wavy == DetailMapParams{DetailKind::Wavy, 512, 0xD371, 8.0f, 1.0f});
    CHECK(m.detail.small == DetailMapParams{DetailKind::Small, 512, 0x5111, 1.0f, 1.0f});
    CHECK(s.meshes[0].heightField.resX == 256);
    CHECK(parseScene(minimalScene(R"("lights": [],)"), "mem.json").lights.empty());
}

TEST_CASE("parseScene: default samplers are those of spec §9.3", "[scene][sampler]") {
    const Scene s = parseScene(minimalScene(), "mem.json");
    const Material& m = s.materials[0];
    // The sparkle map: trilinear without anisotropy (its isolated texels would smear).
    CHECK(m.sparkleMap.sampler.filter == Filter::Trilinear);
    CHECK(m.sparkleMap.sampler.maxAniso == 1);
    CHECK(SparkleMapUse{}.sampler.maxAniso == 1);
    // Glitter and detail maps: trilinear, anisotropic up to 16.
    CHECK(m.glitter.sampler.filter == Filter::Trilinear);
    CHECK(m.glitter.sampler.maxAniso == 16);
    CHECK(m.detail.sampler.filter == Filter::Trilinear);
    CHECK(m.detail.sampler.maxAniso == 16);
    // The resolved scene (the EXR's sandref:settings) says so.
    const nlohmann::json sand = nlohmann::json::parse(s.resolvedJson).at("materials").at("sand");
    CHECK(sand.at("sparkleMap").at("sampler").at("filter") == "trilinear");
    CHECK(sand.at("sparkleMap").at("sampler").at("maxAniso") == 1);
    CHECK(sand.at("glitter").at("sampler").at("maxAniso") == 16);
    CHECK(sand.at("detail").at("sampler").at("maxAniso") == 16);
    // A sparkle sampler that sets other keys keeps the default maxAniso; one that sets it wins.
    const std::string partial =
        R"({ "format": "sandref-scene", "version": 1, "materials": { "sand": {
             "sparkleMap": { "sampler": { "lodBias": 0.5 } } } },
             "meshes": [ { "heightField": {}, "material": "sand" } ] })";
    CHECK(parseScene(partial, "mem.json").materials[0].sparkleMap.sampler.maxAniso == 1);
    CHECK(loadScene(kDataDir + "complete.json").materials[0].sparkleMap.sampler.maxAniso == 1);
    const Scene aniso = parseScene(minimalScene(), "mem.json",
                                   {{"materials.sand.sparkleMap.sampler.maxAniso", "8"}});
    CHECK(aniso.materials[0].sparkleMap.sampler.maxAniso == 8);
}

TEST_CASE("parseScene: comments and comment keys are ignored", "[scene]") {
    const Scene s =
        parseScene("// line comment\n/* block\n comment */" +
                       minimalScene(R"("comment": "x", "_todo": 1, "camera": { "_why": "test" },)"),
                   "mem.json");
    CHECK(s.camera.fovYDeg == 45.0);
}

TEST_CASE("parseScene: resolvedJson re-parses to the same scene", "[scene]") {
    const Scene a = loadScene(kDataDir + "complete.json");
    const nlohmann::json resolved = nlohmann::json::parse(a.resolvedJson);
    CHECK(resolved.at("render").at("compose").at("bloom").at("threshold") == 2.0);
    CHECK(resolved.at("materials").at("unused").at("glint").at("exponent") == 512.0); // default
    CHECK(resolved.at("materials").at("sand").at("glitter").at("seed") == "0xBEEF");
    // The resolved text stands in for the file next to it (same folder, so paths resolve).
    const Scene b = parseScene(a.resolvedJson, kDataDir + "resolved.json");
    CHECK(b.resolvedJson == a.resolvedJson);
    CHECK(b.materials[0].albedo == a.materials[0].albedo);
    CHECK(b.lights[0].direction == a.lights[0].direction);
    CHECK(b.materials[0].shading.diffuse.ys == a.materials[0].shading.diffuse.ys);
}

TEST_CASE("parseScene: sha256 is the hex digest of the file bytes", "[scene]") {
    const std::string text = minimalScene();
    const Scene s = parseScene(text, "mem.json");
    // Reference digest of the same bytes from coreutils: printf '%s' "<text>" | sha256sum
    CHECK(s.sha256 == "d98e8409654b6c05f7d01927b14c7b01dbb62e7aaa07b18edc41aa4e5a5c548e");
    CHECK(s.sha256 != parseScene(text + " ", "mem.json").sha256);
    // Overrides change the resolved scene, never the digest of the file.
    CHECK(parseScene(text, "mem.json", {{"camera.near", "1"}}).sha256 == s.sha256);
}

TEST_CASE("loadScene: --set overrides numbers, strings, arrays and nested keys", "[scene]") {
    const std::string file = kDataDir + "complete.json";
    const Scene s = loadScene(file, {{"camera.fovYDeg", "60"},
                                     {"render.derivatives", "coarse"}, // bare word
                                     {"render.background", "[0.5, 0.25, 0]"},
                                     {"lights[1].intensity", "7.5"}, // array index
                                     {"materials.sand.glint.exponent", "2048"},
                                     {"meshes[0].heightField.wind[0]", "1"},
                                     {"render.compose.bloom", R"({"enabled": false})"},
                                     {"materials.extra.roughness", "0.5"}}); // new material
    CHECK(s.camera.fovYDeg == 60.0);
    CHECK(s.render.derivatives == Derivatives::Coarse);
    CHECK(s.render.background == Vec3(0.5f, 0.25f, 0.0f));
    CHECK(s.lights[1].intensity == 7.5f);
    CHECK(s.materials[0].shading.glint.exponent == 2048.0f);
    CHECK(s.meshes[0].heightField.wind == DVec2(1.0, 1.0));
    CHECK_FALSE(s.render.compose.bloom.enabled);
    CHECK(s.render.compose.bloom.radius == BloomParams{}.radius); // the object was replaced
    REQUIRE(s.materials.size() == 4);
    CHECK(s.materials[3].name == "extra");
    CHECK(s.materials[3].roughness == 0.5f);
    // A quoted JSON string and a later override of the same path.
    const Scene t = loadScene(
        file,
        {{"materials.stone.mapping", "\"worldXZ\""}, {"camera.near", "1"}, {"camera.near", "2"}});
    CHECK(t.materials[1].mapping == Mapping::WorldXZ);
    CHECK(t.camera.near == 2.0);
    // The file digest does not change, the resolved scene does.
    CHECK(t.sha256 == loadScene(file).sha256);
    CHECK(t.resolvedJson != loadScene(file).resolvedJson);
}

TEST_CASE("loadScene: --set errors name the override", "[scene]") {
    const std::string file = kDataDir + "complete.json";
    const auto err = [&](const std::string& path, const std::string& value) {
        return errorOf([&] { (void)loadScene(file, {{path, value}}); });
    };
    CHECK(err("camera.fovYDg", "50") ==
          "--set: camera.fovYDg: unknown key (did you mean 'fovYDeg'?)");
    CHECK(err("cmaera.fovYDeg", "50") ==
          "--set: cmaera.fovYDeg: unknown key 'cmaera' (did you mean 'camera'?)");
    CHECK(err("camera.fovYDeg", "500") == "--set camera.fovYDeg: must be in (0, 180) (got 500)");
    CHECK(err("camera.fovYDeg", "wide") == "--set camera.fovYDeg: expected a number, got string");
    CHECK(err("camera", R"({"near": -1})") == "--set camera: camera.near: must be > 0 (got -1)");
    CHECK(err("lights[5].intensity", "1") ==
          "--set: lights[5].intensity: index 5 out of range (2 elements)");
    CHECK(err("camera.eye.x", "1") == "--set: camera.eye.x: 'camera.eye' is not an object");
    CHECK(err("camera..near", "1") == "--set: camera..near: malformed path");
    CHECK(err("render.derivatives", "smooth") ==
          "--set render.derivatives: unknown value 'smooth' (expected one of coarse, fine)");
}

TEST_CASE("loadScene: every bad scene gives its one-line expected message", "[scene]") {
    std::ifstream list(kDataDir + "bad/expected.txt");
    REQUIRE(list);
    std::set<std::string> listed;
    std::string line;
    while (std::getline(list, line)) {
        if (line.empty() || line[0] == '#') {
            continue;
        }
        const std::size_t sep = line.find(" => ");
        REQUIRE(sep != std::string::npos);
        const std::string name = line.substr(0, sep);
        const std::string expected = line.substr(sep + 4);
        listed.insert(name);
        std::string msg =
            errorOf([&] { (void)buildGeometry(loadScene(kDataDir + "bad/" + name)); });
        // Report paths relative to the data folder, as expected.txt spells them.
        for (std::size_t p = msg.find(kDataDir); p != std::string::npos; p = msg.find(kDataDir)) {
            msg.erase(p, kDataDir.size());
        }
        INFO(name);
        CHECK(msg.find('\n') == std::string::npos);
        CHECK(msg == expected);
    }
    // Every file of the corpus is listed, and the corpus stays large.
    std::size_t files = 0;
    for (const auto& e : std::filesystem::directory_iterator(kDataDir + "bad")) {
        if (e.path().extension() == ".json") {
            ++files;
            CHECK(listed.count(e.path().filename().string()) == 1);
        }
    }
    CHECK(files == listed.size());
    CHECK(files >= 20);
}

TEST_CASE("loadScene: a missing file names the file", "[scene]") {
    CHECK(errorOf([] { (void)loadScene("no/such/scene.json"); }) ==
          "no/such/scene.json: cannot read scene file: No such file or directory");
}

TEST_CASE("docs/scene-format.md: the annotated example is a valid scene", "[scene]") {
    std::ifstream doc(std::string(SANDREF_SOURCE_DIR) + "/docs/scene-format.md");
    REQUIRE(doc);
    std::stringstream all;
    all << doc.rdbuf();
    const std::string text = all.str();
    const std::size_t begin = text.find("```jsonc\n");
    REQUIRE(begin != std::string::npos);
    const std::size_t end = text.find("```", begin + 9);
    REQUIRE(end != std::string::npos);
    const std::string example = text.substr(begin + 9, end - begin - 9);
    // Parsed as if it lived in scenes/, with the texture pointed at the test fixture.
    const Scene s = parseScene(
        example, std::string(SANDREF_SOURCE_DIR) + "/scenes/example.json",
        {{"materials.stone.albedoTexture.path", "../tests/data/scene/textures/stone.png"}});
    CHECK(s.lights.size() == 2);
    CHECK(s.materials.size() == 2);
    CHECK(s.meshes.size() == 2);
    CHECK(s.meshes[1].material == 1);
    CHECK(buildGeometry(s).draws[1].triangleCount == 512u);
}
