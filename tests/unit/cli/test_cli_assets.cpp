// `sandref export-mesh` and the asset side of `sandref textures` (docs/export.md,
// docs/textures.md): the exported mesh renders bit for bit as the scene it came from, the PNG
// colour tags, the mipmapped EXR and the manifest's sampler state.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "sandref/core/srgb.h"
#include "support/cli.h"

namespace fs = std::filesystem;
using namespace sandref::test;
using Json = nlohmann::json;

namespace {

const std::string kSize = " --width 160 --height 90 --quiet";

// Every channel's name and every pixel's bytes of an EXR (all float channels).
struct ExrData {
    std::vector<std::string> channels;
    std::vector<float> pixels;
};

ExrData readExr(const fs::path& exr) {
    auto in = OIIO::ImageInput::open(exr.string());
    REQUIRE(in);
    const OIIO::ImageSpec spec = in->spec();
    ExrData d;
    d.channels = spec.channelnames;
    d.pixels.resize(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
    REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, d.pixels.data()));
    return d;
}

void requireSameExr(const fs::path& a, const fs::path& b) {
    const ExrData x = readExr(a), y = readExr(b);
    REQUIRE(x.channels == y.channels);
    REQUIRE(x.channels.size() > 4); // every layer, not just the beauty
    REQUIRE(x.pixels.size() == y.pixels.size());
    REQUIRE(x.pixels.size() == 160u * 90u * x.channels.size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < x.pixels.size(); ++i) {
        differ += std::memcmp(&x.pixels[i], &y.pixels[i], sizeof(float)) != 0 ? 1u : 0u;
    }
    CHECK(differ == 0u);
}

// The scene file `scene` (comments allowed) with its meshes replaced, written into `dir`.
fs::path withMeshes(const std::string& scene, const Json& meshes, const fs::path& dir,
                    const std::string& name) {
    Json j = Json::parse(slurp(scene), nullptr, true, /*ignore_comments=*/true);
    j["meshes"] = meshes;
    const fs::path out = dir / name;
    std::ofstream(out) << j.dump(1);
    return out;
}

// PNG chunks by type: the data of each chunk of `type`.
std::vector<std::string> pngChunks(const fs::path& png, const std::string& type) {
    const std::string b = slurp(png);
    REQUIRE(b.size() > 8);
    REQUIRE(b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
    std::vector<std::string> found;
    for (std::size_t p = 8; p + 12 <= b.size();) {
        const auto u = [&](std::size_t k) {
            return static_cast<std::uint32_t>(static_cast<unsigned char>(b[k]));
        };
        const std::uint32_t len = u(p) << 24 | u(p + 1) << 16 | u(p + 2) << 8 | u(p + 3);
        if (b.compare(p + 4, 4, type) == 0) {
            found.push_back(b.substr(p + 8, len));
        }
        p += 12 + len;
    }
    return found;
}

std::uint32_t be32(const std::string& s) {
    REQUIRE(s.size() == 4);
    const auto u = [&](std::size_t k) {
        return static_cast<std::uint32_t>(static_cast<unsigned char>(s[k]));
    };
    return u(0) << 24 | u(1) << 16 | u(2) << 8 | u(3);
}

} // namespace

TEST_CASE("export-mesh: the exported dunes render bit for bit as the height field",
          "[cli][export-mesh]") {
    const fs::path d = tempDir("export-dunes");
    const std::string dunes = kSource + "/scenes/dunes.json";
    REQUIRE(run("render " + dunes + kSize + " -o " + (d / "ref.exr").string(), d).status == 0);
    for (const std::string ext : {"glb", "gltf", "obj"}) {
        CAPTURE(ext);
        const fs::path mesh = d / ("dunes." + ext);
        const Run e = run("export-mesh " + dunes + " -o " + mesh.string(), d);
        REQUIRE(e.status == 0);
        CHECK(e.out.find("1 mesh, ") != std::string::npos);
        const Json key = {{ext == "obj" ? "obj" : "gltf", mesh.filename().string()},
                          {"material", "sand"}};
        const fs::path scene = withMeshes(dunes, Json::array({key}), d, "dunes-" + ext + ".json");
        const fs::path exr = d / ("dunes-" + ext + ".exr");
        const Run r = run("render " + scene.string() + kSize + " -o " + exr.string(), d);
        REQUIRE(r.status == 0);
        requireSameExr(d / "ref.exr", exr);
    }
}

TEST_CASE("export-mesh: pillar's OBJ and height field render bit for bit from glb and OBJ",
          "[cli][export-mesh]") {
    const fs::path d = tempDir("export-pillar");
    const std::string pillar = kSource + "/scenes/pillar.json";
    REQUIRE(run("render " + pillar + kSize + " -o " + (d / "ref.exr").string(), d).status == 0);
    for (const std::string ext : {"glb", "obj"}) {
        CAPTURE(ext);
        Json meshes = Json::array();
        for (const auto& [name, material] : {std::pair{"dunes", "sand"}, {"pillar", "stone"}}) {
            const fs::path mesh = d / (std::string(name) + "." + ext);
            REQUIRE(run("export-mesh " + pillar + " --mesh " + name + " -o " + mesh.string(), d)
                        .status == 0);
            meshes.push_back({{ext == "obj" ? "obj" : "gltf", mesh.filename().string()},
                              {"material", material}});
        }
        const fs::path scene = withMeshes(pillar, meshes, d, "pillar-" + ext + ".json");
        const fs::path exr = d / ("pillar-" + ext + ".exr");
        REQUIRE(run("render " + scene.string() + kSize + " -o " + exr.string(), d).status == 0);
        requireSameExr(d / "ref.exr", exr);
    }
    // The glb holds the pillar's material and its UV tangents (a meshUV material).
    const std::string glb = slurp(d / "pillar.glb");
    CHECK(glb.compare(0, 4, "glTF") == 0);
    CHECK(glb.find("\"TANGENT\"") != std::string::npos);
    CHECK(glb.find("\"stone\"") != std::string::npos);
}

TEST_CASE("export-mesh: bad input exits 2 with one line and writes nothing",
          "[cli][export-mesh][bad-input]") {
    const fs::path d = tempDir("export-bad");
    const std::string pillar = kSource + "/scenes/pillar.json";
    const Run fbx = run("export-mesh " + pillar + " -o " + (d / "x.fbx").string(), d);
    CHECK(fbx.status == 2);
    CHECK(lines(fbx.err) == 1);
    CHECK(fbx.err.find(".glb, .gltf, .obj") != std::string::npos);
    const Run name = run("export-mesh " + pillar + " --mesh nope -o " + (d / "x.glb").string(), d);
    CHECK(name.status == 2);
    CHECK(lines(name.err) == 1);
    CHECK(name.err.find("dunes, pillar") != std::string::npos);
    const Run folder = run("export-mesh " + pillar + " -o " + (d / "none/x.obj").string(), d);
    CHECK(folder.status == 2);
    CHECK(lines(folder.err) == 1);
    CHECK(listFolder(d).empty());
}

TEST_CASE("gltf meshes: every bad file exits 2 naming the file and the place",
          "[cli][gltf][bad-input]") {
    const fs::path d = tempDir("gltf-bad");
    const fs::path data = fs::path(kSource) / "tests/data/scene/gltf";
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"bad_json", "bad_json.gltf: cannot read glTF file: tinygltf: "},
        {"bad_accessor_type", "bad_accessor_type.gltf: meshes[0].primitives[0].attributes."
                              "POSITION (accessor 0): expected VEC3 of FLOAT, got VEC2 of FLOAT"},
        {"bad_nan", "bad_nan.gltf: meshes[0].primitives[0].attributes.POSITION: element 1, "
                    "component 1 is not finite"},
        {"bad_index", "bad_index.gltf: meshes[0].primitives[0].indices: index 2 is 7"},
        {"bad_normal", "bad_normal.gltf: meshes[0].primitives[0].attributes.NORMAL: element 0 "
                       "has length 2"},
        {"bad_cycle", "bad_cycle.gltf: nodes[0]: the node hierarchy has a cycle"},
        {"bad_bounds", "bad_bounds.gltf: meshes[0].primitives[0].attributes.POSITION "
                       "(accessor 0): 5 elements from offset 0 need 60 bytes"},
        {"missing", "no_such_file.glb"},
    };
    for (const auto& [name, want] : cases) {
        CAPTURE(name);
        const fs::path exr = d / "out.exr";
        const Run r =
            run("render " + (data / (name + ".json")).string() + " -o " + exr.string(), d);
        CHECK(r.status == 2);
        CHECK(lines(r.err) == 1);
        CHECK(r.err.find(want) != std::string::npos);
        CHECK(listFolder(d).empty());
    }
    // The same file with good data renders.
    const fs::path good = d / "good.json";
    std::ofstream(good) << R"({ "format": "sandref-scene", "version": 1,
        "render": { "width": 16, "height": 9 }, "camera": { "eye": [0, 3, 2], "target": [0, 0, 0] },
        "materials": { "m": {} }, "meshes": [ { "gltf": ")" +
                               (data / "triangle.gltf").string() + R"(", "material": "m" } ] })";
    CHECK(run("render " + good.string() + " -o " + (d / "good.exr").string(), d).status == 0);
}

TEST_CASE("textures: PNG colour tags, the mipmapped EXR and the manifest's sampler state",
          "[cli][textures]") {
    const fs::path d = tempDir("textures-assets");
    const fs::path out = d / "tex";
    const std::string scene = kSource + "/tests/data/scene/complete.json" +
                              " --set materials.stone.albedoTexture.colorSpace=srgb";
    REQUIRE(run("textures " + scene + " --out " + out.string(), d).status == 0);
    const Json m = Json::parse(slurp(out / "manifest.json"));
    CHECK(m.at("version") == 2);
    bool sawSrgb = false, sawLinear = false, sawGlitter = false;
    for (const Json& t : m.at("textures")) {
        CAPTURE(t.at("name").get<std::string>());
        const bool srgb = t.at("colorSpace") == "srgb";
        sawSrgb = sawSrgb || srgb;
        sawLinear = sawLinear || !srgb;
        // Every PNG level: sRGB chunk (intent 0) + gAMA 45455 for sRGB, gAMA 100000 only for
        // linear data.
        for (const Json& lv : t.at("levels")) {
            const fs::path f = out / lv.at("file").get<std::string>();
            if (f.extension() != ".png") {
                continue;
            }
            const auto srgbChunk = pngChunks(f, "sRGB");
            const auto gama = pngChunks(f, "gAMA");
            REQUIRE(gama.size() == 1u);
            CHECK(be32(gama[0]) == (srgb ? 45455u : 100000u));
            CHECK(srgbChunk.size() == (srgb ? 1u : 0u));
            CHECK(pngChunks(f, "cHRM").size() == (srgb ? 1u : 0u));
        }
        // The tiled EXR: every level with the manifest's sizes.
        const fs::path exr = out / t.at("mipmappedExr").get<std::string>();
        auto in = OIIO::ImageInput::open(exr.string());
        REQUIRE(in);
        CHECK(in->spec().tile_width == 64);
        const Json& levels = t.at("levels");
        int count = 0;
        while (in->seek_subimage(0, count)) {
            REQUIRE(static_cast<std::size_t>(count) < levels.size());
            CHECK(in->spec().width == levels[static_cast<std::size_t>(count)].at("width"));
            CHECK(in->spec().height == levels[static_cast<std::size_t>(count)].at("height"));
            ++count;
        }
        CHECK(static_cast<std::size_t>(count) == levels.size());
        // Level 0 holds the PNG's level 0 decoded: c / 255 (the UNORM value), sRGB codes through
        // the exact decode table.
        if (t.at("format") == "RGBA8") {
            const fs::path png = out / levels[0].at("file").get<std::string>();
            auto pin = OIIO::ImageInput::open(png.string());
            REQUIRE(pin);
            const int w = pin->spec().width, h = pin->spec().height;
            std::vector<std::uint8_t> codes(static_cast<std::size_t>(w) * h * 4);
            REQUIRE(pin->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, codes.data()));
            std::vector<float> texels(codes.size());
            REQUIRE(in->seek_subimage(0, 0));
            REQUIRE(in->spec().width == w);
            REQUIRE(in->spec().height == h);
            REQUIRE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, texels.data()));
            std::size_t differ = 0;
            for (std::size_t i = 0; i < codes.size(); ++i) {
                const bool colour = srgb && i % 4 != 3; // alpha stays linear
                const float want = colour ? sandref::srgb8ToLinearTable()[codes[i]]
                                          : static_cast<float>(codes[i]) / 255.0f;
                differ += std::memcmp(&texels[i], &want, sizeof(float)) != 0 ? 1u : 0u;
            }
            CHECK(differ == 0u);
        }
        // Uses: material slot and sampler state as the scene gives them (the material "unused"
        // has a default glitter map of its own, exported as glitter-2).
        for (const Json& u : t.at("uses")) {
            if (u.at("slot") == "glitter" && u.at("material") == "sand") {
                sawGlitter = true;
                const Json& s = u.at("sampler");
                CHECK(s.at("wrapU") == "mirroredRepeat");
                CHECK(s.at("wrapV") == "clampToEdge");
                CHECK(s.at("filter") == "nearestLod0");
                CHECK(s.at("maxAniso") == 4);
                CHECK(s.at("lodBias") == -0.5);
                CHECK(s.at("subTexelBits") == 8);
                CHECK(s.at("mipFractionBits") == 6);
            }
            if (u.at("slot") == "albedoTexture") {
                CHECK(u.at("material") == "stone");
                CHECK(u.at("sampler").at("wrapU") == "clampToEdge");
                CHECK(srgb);
            }
        }
    }
    CHECK(sawSrgb);
    CHECK(sawLinear);
    CHECK(sawGlitter);
    // Changing a sampler with --set changes the manifest.
    const fs::path out2 = d / "tex2";
    REQUIRE(run("textures " + scene + " --set materials.sand.glitter.sampler.wrapU=repeat" +
                    " --set materials.sand.glitter.sampler.lodBias=0.25 --out " + out2.string(),
                d)
                .status == 0);
    const Json m2 = Json::parse(slurp(out2 / "manifest.json"));
    int glitterUses = 0;
    for (const Json& t : m2.at("textures")) {
        for (const Json& u : t.at("uses")) {
            if (u.at("slot") == "glitter" && u.at("material") == "sand") {
                ++glitterUses;
                CHECK(u.at("sampler").at("wrapU") == "repeat");
                CHECK(u.at("sampler").at("lodBias") == 0.25);
            }
        }
    }
    CHECK(glitterUses == 1);
}
