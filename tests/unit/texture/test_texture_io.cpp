// Texture files: loading (row order, channel expansion, errors) and the export round trip.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "sandref/core/error.h"
#include "sandref/texture/procedural.h"
#include "sandref/texture/texture_io.h"

using namespace sandref;
namespace fs = std::filesystem;

namespace {

// A fresh folder under the system temp directory, removed when the test ends.
struct TempDir {
    fs::path path;
    explicit TempDir(const std::string& tag) {
        path = fs::temp_directory_path() /
               ("sandref-texture-test-" + tag + "-" + std::to_string(::getpid()));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    std::string file(const std::string& name) const { return (path / name).string(); }
};

// Writes rows top-down exactly as given (file convention), with unassociated alpha.
void writeImage(const std::string& path, int w, int h, int nch, OIIO::TypeDesc type,
                const void* data) {
    auto out = OIIO::ImageOutput::create(path);
    REQUIRE(out);
    OIIO::ImageSpec spec(w, h, nch, type);
    spec.attribute("oiio:UnassociatedAlpha", 1);
    REQUIRE(out->open(path, spec));
    REQUIRE(out->write_image(type, data));
    REQUIRE(out->close());
}

bool sameTexture(const Texture& a, const Texture& b) {
    if (a.name != b.name || a.format != b.format || a.colorSpace != b.colorSpace ||
        a.levels.size() != b.levels.size() || a.generator != b.generator ||
        a.generatorParams.size() != b.generatorParams.size()) {
        return false;
    }
    for (std::size_t l = 0; l < a.levels.size(); ++l) {
        if (a.levels[l].width != b.levels[l].width || a.levels[l].height != b.levels[l].height ||
            a.levels[l].bytes != b.levels[l].bytes) {
            return false;
        }
    }
    return a.checksum() == b.checksum();
}

} // namespace

TEST_CASE("loadTextureFile: RGBA8 PNG bytes kept, file top row becomes the last row",
          "[texture][io]") {
    const TempDir dir("rgba8");
    // 3x2 image, file rows top-down: top row codes 10.., bottom row codes 100..; alpha varies
    // (not premultiplied on load).
    const std::vector<std::uint8_t> file = {10,  11,  12,  50,  13,  14,  15,  255,
                                            16,  17,  18,  0,   100, 101, 102, 7,
                                            103, 104, 105, 128, 106, 107, 108, 255};
    writeImage(dir.file("a.png"), 3, 2, 4, OIIO::TypeDesc::UINT8, file.data());
    const Texture t = loadTextureFile(dir.file("a.png"), ColorSpace::SRGB, false);
    REQUIRE(t.format == TexelFormat::RGBA8);
    REQUIRE(t.colorSpace == ColorSpace::SRGB);
    REQUIRE(t.levels.size() == 1);
    REQUIRE(t.levels[0].width == 3);
    REQUIRE(t.levels[0].height == 2);
    // Texture row 0 (v near 0) is the bottom row of the file.
    const std::vector<std::uint8_t> expected = {100, 101, 102, 7,   103, 104, 105, 128,
                                                106, 107, 108, 255, 10,  11,  12,  50,
                                                13,  14,  15,  255, 16,  17,  18,  0};
    CHECK(t.levels[0].bytes == expected);
    CHECK(t.name == "a.png");
}

TEST_CASE("loadTextureFile: grey expands to (g, g, g, 1), mips on request", "[texture][io]") {
    const TempDir dir("grey");
    const std::vector<std::uint8_t> file = {0, 40, 80, 120};
    writeImage(dir.file("g.png"), 2, 2, 1, OIIO::TypeDesc::UINT8, file.data());
    const Texture t = loadTextureFile(dir.file("g.png"), ColorSpace::Linear, true);
    REQUIRE(t.levels.size() == 2);
    CHECK(t.levels[0].bytes == std::vector<std::uint8_t>{80, 80, 80, 255, 120, 120, 120, 255, 0, 0,
                                                         0, 255, 40, 40, 40, 255});
    CHECK(t.levels[1].bytes == std::vector<std::uint8_t>{60, 60, 60, 255}); // (0+40+80+120)/4
}

TEST_CASE("loadTextureFile: 16-bit files become RGBA32F of c / 65535", "[texture][io]") {
    const TempDir dir("u16");
    const std::vector<std::uint16_t> file = {0, 65535, 32768, 1, 2, 3};
    writeImage(dir.file("w.png"), 1, 2, 3, OIIO::TypeDesc::UINT16, file.data());
    const Texture t = loadTextureFile(dir.file("w.png"), ColorSpace::Linear, false);
    REQUIRE(t.format == TexelFormat::RGBA32F);
    CHECK(t.fetch(0, 0, 1) == Vec4(0.0f, 1.0f, 32768.0f / 65535.0f, 1.0f)); // file top row
    CHECK(t.fetch(0, 0, 0) == Vec4(1.0f / 65535.0f, 2.0f / 65535.0f, 3.0f / 65535.0f, 1.0f));
}

TEST_CASE("loadTextureFile: bad files raise InputError naming the file", "[texture][io]") {
    const TempDir dir("bad");
    const auto expectError = [](const std::string& path) {
        try {
            (void)loadTextureFile(path, ColorSpace::Linear, false);
            FAIL("no exception for " << path);
        } catch (const InputError& e) {
            const std::string msg = e.what();
            INFO(msg);
            CHECK(msg.rfind(path + ": cannot read texture: ", 0) == 0);
            CHECK(msg.size() > path.size() + 24); // a reason follows
        }
    };
    SECTION("missing") {
        expectError(dir.file("missing.png"));
    }
    SECTION("garbage with a PNG name") {
        std::ofstream(dir.file("junk.png"), std::ios::binary) << "this is not an image at all";
        expectError(dir.file("junk.png"));
    }
    SECTION("PNG with damaged image data") {
        std::vector<std::uint8_t> px(64 * 64 * 4);
        for (std::size_t k = 0; k < px.size(); ++k) {
            px[k] = static_cast<std::uint8_t>((k * 2654435761u) >> 24); // incompressible-ish
        }
        writeImage(dir.file("full.png"), 64, 64, 4, OIIO::TypeDesc::UINT8, px.data());
        std::string bytes(static_cast<std::size_t>(fs::file_size(dir.file("full.png"))), '\0');
        std::ifstream(dir.file("full.png"), std::ios::binary)
            .read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        // Overwrite the middle of the compressed data (same length; it no longer inflates).
        // A truncated file is not used: OpenImageIO 2.4 leaks a string on that error path.
        for (std::size_t k = bytes.size() / 2; k < bytes.size() / 2 + 64; ++k) {
            bytes[k] = static_cast<char>(0xA5);
        }
        std::ofstream(dir.file("bad.png"), std::ios::binary) << bytes;
        expectError(dir.file("bad.png"));
    }
    SECTION("NaN texel in a float file") {
        std::vector<float> px(4 * 4, 0.5f);
        px[5] = std::numeric_limits<float>::quiet_NaN();
        writeImage(dir.file("nan.exr"), 2, 2, 4, OIIO::TypeDesc::FLOAT, px.data());
        expectError(dir.file("nan.exr"));
    }
}

TEST_CASE("exportTextures: import and reload give the same bytes", "[texture][io]") {
    const TempDir dir("export");
    GlitterMapParams g8;
    g8.size = 32;
    GlitterMapParams g16 = g8;
    g16.sigma = 0.05f;
    SparkleMapParams sp;
    sp.size = 32;
    sp.density = 0.05f;
    Texture glitter8 = makeGlitterMap(g8);
    Texture glitter16 = makeGlitterMap(g16);
    glitter16.name = "glitter16";
    const Texture sparkle = makeSparkleMap(sp);
    Texture f32;
    f32.name = "ramp/float"; // the slash must not escape the folder
    f32.format = TexelFormat::RGBA32F;
    f32.levels.push_back(TextureLevel{3, 2, std::vector<std::uint8_t>(3 * 2 * 16)});
    for (std::size_t k = 0; k < 24; ++k) {
        const float v = static_cast<float>(k) * 0.37f - 2.0f;
        std::memcpy(f32.levels[0].bytes.data() + 4 * k, &v, 4);
    }
    buildBoxMips(f32);
    Texture albedo = glitter8;
    albedo.name = "albedo";
    albedo.colorSpace = ColorSpace::SRGB;
    albedo.generator = "file";
    albedo.generatorParams.clear();

    const std::vector<const Texture*> all = {&glitter8, &glitter16, &sparkle, &f32, &albedo};
    exportTextures(all, dir.path.string());
    const std::vector<Texture> back = importTextures(dir.path.string());
    REQUIRE(back.size() == all.size());
    for (std::size_t k = 0; k < all.size(); ++k) {
        INFO(all[k]->name);
        CHECK(sameTexture(*all[k], back[k]));
    }
    // The 8-bit level files also read back byte for byte through the ordinary loader.
    const Texture level0 = loadTextureFile(dir.file("glitter_mip0.png"), ColorSpace::Linear, false);
    CHECK(level0.levels[0].bytes == glitter8.levels[0].bytes);
    const Texture sparkle0 =
        loadTextureFile(dir.file("sparkle_mip0.png"), ColorSpace::Linear, false);
    for (std::size_t k = 0; k < sparkle.levels[0].bytes.size(); ++k) {
        REQUIRE(sparkle0.levels[0].bytes[4 * k] == sparkle.levels[0].bytes[k]); // grey -> R
    }
    // Manifest content.
    std::ifstream mf(dir.file("manifest.json"));
    const nlohmann::json m = nlohmann::json::parse(mf);
    CHECK(m.at("textures").size() == 5);
    const nlohmann::json& jg = m.at("textures").at(0);
    CHECK(jg.at("name") == "glitter");
    CHECK(jg.at("format") == "RGBA8");
    CHECK(jg.at("colorSpace") == "linear");
    CHECK(jg.at("parameters").at("sigma") == 0.25);
    CHECK(jg.at("parameters").at("seed") == 0x6C17);
    CHECK(jg.at("levels").size() == 6);
    CHECK(jg.at("levels").at(5).at("width") == 1);
    CHECK(m.at("textures").at(1).at("format") == "RGBA16");
    CHECK(m.at("textures").at(2).at("parameters").at("density") == 0.05);
    CHECK(m.at("textures").at(3).at("levels").at(0).at("file") == "ramp_float_mip0.exr");
    CHECK(m.at("textures").at(4).at("colorSpace") == "srgb");
    char hex[32];
    std::snprintf(hex, sizeof hex, "0x%016llx",
                  static_cast<unsigned long long>(glitter8.checksum()));
    CHECK(jg.at("checksum") == std::string(hex));
    for (const auto& e : fs::directory_iterator(dir.path)) {
        CHECK(e.path().string().find(".tmp") == std::string::npos); // temp files were renamed
    }
}

TEST_CASE("importTextures: a corrupted level fails its checksum", "[texture][io]") {
    const TempDir dir("tamper");
    SparkleMapParams sp;
    sp.size = 8;
    sp.density = 0.05f;
    const Texture s = makeSparkleMap(sp);
    exportTextures({&s}, dir.path.string());
    std::vector<std::uint8_t> grey(64, 200);
    writeImage(dir.file("sparkle_mip0.png"), 8, 8, 1, OIIO::TypeDesc::UINT8, grey.data());
    CHECK_THROWS_AS(importTextures(dir.path.string()), InputError);
}
