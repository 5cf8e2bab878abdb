// Texture files: loading (row order, channel expansion, errors) and the export round trip.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "sandref/core/error.h"
#include "sandref/texture/procedural.h"
#include "sandref/texture/texture_io.h"
#include "texture_files.h"

using namespace sandref;
using namespace sandref::test;
namespace fs = std::filesystem;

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

TEST_CASE("loadTextureFile: broken files give one line with the library's words, stderr empty",
          "[texture][io]") {
    const TempDir dir("broken");
    const auto path = [&](const std::string& name) { return dir.file(name); };
    const auto prefix = [&](const std::string& name) {
        return path(name) + ": cannot read texture: ";
    };
    // The hand-made PNG itself is fine.
    const std::string png = makePng(16, 8);
    writeBytes(path("ok.png"), png);
    CHECK(loadError(path("ok.png")) == "(loaded)");
    const Texture ok = loadTextureFile(path("ok.png"), ColorSpace::Linear, false);
    CHECK(ok.levels[0].bytes[4 * 16 * 7 + 1] == 7); // file row 0 is texture row 7: (x 1) * 7

    SECTION("truncated PNG (libpng would read past the end)") {
        const std::size_t idat = png.find("IDAT");
        std::uint32_t len = 0; // the big-endian length before the chunk type
        for (std::size_t k = idat - 4; k < idat; ++k) {
            len = (len << 8) | static_cast<unsigned char>(png[k]);
        }
        writeBytes(path("cut.png"), png.substr(0, idat + 4 + len / 2));
        CHECK(loadError(path("cut.png")) ==
              prefix("cut.png") + "PNG file truncated: it ends inside chunk IDAT (" +
                  std::to_string(len - len / 2 + 4) + " bytes missing)");
        writeBytes(path("noend.png"), png.substr(0, png.size() - 12)); // IEND cut off
        CHECK(loadError(path("noend.png")) ==
              prefix("noend.png") + "PNG file truncated: it ends before the IEND chunk");
        writeBytes(path("sig.png"), png.substr(0, 8));
        CHECK(loadError(path("sig.png")) ==
              prefix("sig.png") + "PNG file truncated: it ends before the IEND chunk");
    }
    SECTION("PNG with a wrong CRC (libpng finds it, and prints it too)") {
        std::string bad = png;
        bad[png.find("IEND") - 5] ^= 0x5A; // the last byte of IDAT's CRC (then IEND's length)
        writeBytes(path("crc.png"), bad);
        CHECK(loadError(path("crc.png")) ==
              prefix("crc.png") + "PNG read error: IDAT: CRC error; PNG library error");
        bad = png;
        bad[png.find("IEND") - 1] ^= 0x5A; // IEND's length: now past the end of the file
        writeBytes(path("len.png"), bad);
        CHECK(loadError(path("len.png")) ==
              prefix("len.png") +
                  "PNG file truncated: it ends inside chunk IEND (90 bytes missing)");
        bad = png;
        bad[png.find("IDAT")] = '1';
        writeBytes(path("type.png"), bad);
        CHECK(loadError(path("type.png")) ==
              prefix("type.png") + "PNG file damaged: invalid chunk type at byte 37");
    }
    SECTION("PNG whose image data do not inflate (CRCs intact: libpng finds it)") {
        writeBytes(path("adler.png"), makePng(16, 8, 1));
        // libpng prints "libpng error: IDAT: incorrect data check" itself; that line is
        // captured and, repeating OpenImageIO's, left out.
        CHECK(loadError(path("adler.png")) ==
              prefix("adler.png") +
                  "PNG read error: IDAT: incorrect data check; PNG library error");
    }
    SECTION("zero bytes, text, a folder, nothing") {
        writeBytes(path("zero.png"), "");
        CHECK(loadError(path("zero.png")) == prefix("zero.png") + "empty file (0 bytes)");
        writeBytes(path("text.png"), "just some text, not an image\n");
        CHECK(loadError(path("text.png")) == prefix("text.png") + "Not a PNG file");
        fs::create_directories(path("folder.png"));
        CHECK(loadError(path("folder.png")) == prefix("folder.png") + "is a directory");
        CHECK(loadError(path("none.png")) == prefix("none.png") + "No such file or directory");
    }
    SECTION("formats outside the list are refused before any decoder runs") {
        writeBytes(path("t.rla"), "anything at all");
        CHECK(loadError(path("t.rla")) ==
              prefix("t.rla") + "unsupported format '.rla' (" + kTextureFormats + ")");
        writeBytes(path("noext"), "anything at all");
        CHECK(loadError(path("noext")) ==
              prefix("noext") + "unsupported format '' (" + kTextureFormats + ")");
        CHECK(isTextureFileName("a/b.PNG"));
        CHECK(isTextureFileName("x.JpEg"));
        CHECK_FALSE(isTextureFileName("x.png.rla"));
    }
    SECTION("EXR with a broken header") {
        const SmallExr exr = smallExr(path("h.exr"), std::string("channels\0chlist\0", 16));
        const std::string& original = exr.bytes;
        const std::size_t after = exr.after; // the channel list's size field
        const auto withSize = [&](const char* le4) {
            std::string e = original;
            e.replace(after, 4, std::string(le4, 4));
            return e;
        };
        writeBytes(path("neg.exr"), withSize("\xFB\xFF\xFF\xFF")); // -5
        CHECK(loadError(path("neg.exr")) ==
              prefix("neg.exr") + "OpenEXR header damaged: attribute 'channels' has a negative "
                                  "size (-5)");
        // A size past the end of the file: OpenEXR would first fill a string that long.
        writeBytes(path("big.exr"), withSize("\x00\x00\x00\x7F"));
        CHECK(loadError(path("big.exr")) ==
              prefix("big.exr") + "OpenEXR header damaged: attribute 'channels' declares " +
                  std::to_string(0x7F000000) + " bytes, past the end of the file");
        // A channel list that ends before its declared size: OpenEXR would read the next
        // attribute from inside it (the fuzzer's file, where that gave a 1.3 GB size).
        std::string early = original;
        early[after + 4] = '\0';
        writeBytes(path("early.exr"), early);
        CHECK(loadError(path("early.exr")) ==
              prefix("early.exr") + "OpenEXR header damaged: attribute 'channels' (chlist) "
                                    "declares 73 bytes, its channel list takes 1");
        // A fixed-size type with another size.
        const std::string win("dataWindow\0box2i\0\x10\0\0\0", 21);
        const std::size_t w = original.find(win);
        REQUIRE(w != std::string::npos);
        std::string wide = original;
        wide[w + 17] = '\x14'; // 20 bytes
        wide.insert(w + win.size() + 16, std::string(4, '\0'));
        writeBytes(path("wide.exr"), wide);
        CHECK(loadError(path("wide.exr")) ==
              prefix("wide.exr") + "OpenEXR header damaged: attribute 'dataWindow' (box2i) "
                                   "declares 20 bytes, not 16");
        // Cut 12 bytes into the channel list (4 channels of 18 bytes and a terminator: 73).
        writeBytes(path("short.exr"), original.substr(0, after + 4 + 12));
        CHECK(loadError(path("short.exr")) ==
              prefix("short.exr") +
                  "OpenEXR header damaged: attribute 'channels' declares 73 bytes, past the end "
                  "of the file");
    }
    SECTION("EXR sizes that OpenEXR would allocate from are checked against the file") {
        const SmallExr exr =
            smallExr(path("w.exr"), std::string("dataWindow\0box2i\0\x10\0\0\0", 21));
        const std::string& original = exr.bytes;
        const std::size_t after = exr.after; // the data window's value
        const auto withWindow = [&](std::int32_t x0, std::int32_t y0, std::int32_t x1,
                                    std::int32_t y1) {
            std::string e = original;
            e.replace(after, 16, le32(x0) + le32(y0) + le32(x1) + le32(y1));
            return e;
        };
        // The original window is (0, 0) - (1, 1): the check passes it through.
        REQUIRE(withWindow(0, 0, 1, 1) == original);
        CHECK(loadTextureFile(path("w.exr"), ColorSpace::Linear, false).levels[0].width == 2);
        // A reversed window (the fuzzer's 400-byte file that stalled OpenEXR for seconds).
        writeBytes(path("rev.exr"), withWindow(0, 0, -16777212, 16640));
        CHECK(loadError(path("rev.exr")) ==
              prefix("rev.exr") +
                  "OpenEXR header damaged: dataWindow (0, 0) - (-16777212, 16640) is empty");
        writeBytes(path("tall.exr"), withWindow(-5, 0, -5, 16384));
        CHECK(loadError(path("tall.exr")) ==
              prefix("tall.exr") + "size 1x16385 exceeds 16384 texels on a side");
        // OpenImageIO writes ZIP (16 scanlines a chunk): 16384 rows are 1024 chunks, and their
        // offset table alone is larger than the file.
        const std::string zip("compression\0compression\0\x01\0\0\0\x03", 29);
        REQUIRE(original.find(zip) != std::string::npos);
        writeBytes(path("long.exr"), withWindow(0, 0, 1, 16383));
        CHECK(loadError(path("long.exr")) ==
              prefix("long.exr") +
                  "OpenEXR file truncated: 1024 chunks need an offset table "
                  "of 8192 bytes, more than the file's " +
                  std::to_string(original.size()));
        // Tiles of 1x1 on a 100x100 window: the version field says "tiled" (bit 9) and the tile
        // description follows the data window.
        std::string tiled = withWindow(0, 0, 99, 99);
        tiled[5] = static_cast<char>(tiled[5] | 0x02);
        tiled.insert(after + 16, std::string("tiles\0tiledesc\0\x09\0\0\0", 19) + le32(1) +
                                     le32(1) + std::string(1, '\0'));
        writeBytes(path("tiles.exr"), tiled);
        CHECK(loadError(path("tiles.exr")) ==
              prefix("tiles.exr") +
                  "OpenEXR file truncated: 10000 chunks need an offset table "
                  "of 80000 bytes, more than the file's " +
                  std::to_string(tiled.size()));
        // A preview whose 4 w h wraps around 2^64 to fit its 8 bytes.
        std::string preview = original;
        preview.insert(after + 16, std::string("preview\0preview\0\x08\0\0\0", 20) +
                                       le32(INT32_MIN) + le32(INT32_MIN));
        writeBytes(path("preview.exr"), preview);
        CHECK(loadError(path("preview.exr")) ==
              prefix("preview.exr") + "OpenEXR header damaged: attribute 'preview' (preview) "
                                      "declares 8 bytes, too few for a 2147483648x2147483648 "
                                      "preview");
        std::string zeroTiles = tiled;
        zeroTiles.replace(after + 16 + 19, 4, le32(0));
        writeBytes(path("tile0.exr"), zeroTiles);
        CHECK(loadError(path("tile0.exr")) ==
              prefix("tile0.exr") + "OpenEXR header damaged: tile size 0x1");
    }
    SECTION("a truncated TIFF (OpenImageIO reports success with errors pending)") {
        std::vector<std::uint8_t> px(64 * 64 * 3, 77);
        writeImage(path("t.tif"), 64, 64, 3, OIIO::TypeDesc::UINT8, px.data());
        const std::string tif = readBytes(path("t.tif"));
        writeBytes(path("t.tif"), tif.substr(0, tif.size() / 2));
        const std::string msg = loadError(path("t.tif"));
        CHECK(msg.rfind(prefix("t.tif"), 0) == 0);
        CHECK(msg.size() > prefix("t.tif").size() + 10);
    }
    SECTION("absurd sizes are refused before any pixel buffer exists") {
        writeBytes(path("wide.png"), makePng(1, 1, 0, 100000, 1));
        CHECK(loadError(path("wide.png")) ==
              prefix("wide.png") + "size 100000x1 exceeds 16384 texels on a side");
        // A 1x1 image's data under a header declaring 8000x8000 RGBA: 256 M samples in a file
        // of a few dozen bytes.
        const std::string tiny = makePng(1, 1, 0, 8000, 8000);
        writeBytes(path("tiny.png"), tiny);
        CHECK(loadError(path("tiny.png")) ==
              prefix("tiny.png") +
                  "size 8000x8000 with 4 channels is 256000000 samples, more "
                  "than a file of " +
                  std::to_string(tiny.size()) + " bytes can hold (at most 16384 samples per byte)");
        // 16384 on a side is allowed (no fixed sample limit: the memory preflight judges the
        // memory); a 1x1 image's data cannot fill it.
        const std::string big = makePng(1, 1, 0, 16384, 16384);
        writeBytes(path("big.png"), big);
        CHECK(loadError(path("big.png")) ==
              prefix("big.png") +
                  "size 16384x16384 with 4 channels is 1073741824 samples, more than a file of " +
                  std::to_string(big.size()) + " bytes can hold (at most 16384 samples per byte)");
    }
    SECTION("NaN and Inf texels in float files, with their position") {
        std::vector<float> px(3 * 2 * 4, 0.25f);
        px[4 * 4 + 2] = std::numeric_limits<float>::quiet_NaN(); // file row 1, column 1, B
        writeImage(path("nan.exr"), 3, 2, 4, OIIO::TypeDesc::FLOAT, px.data());
        CHECK(loadError(path("nan.exr")) ==
              prefix("nan.exr") + "non-finite value nan in channel 2 of texel (1, 1) (column, "
                                  "row from the top of the file)");
        px[4 * 4 + 2] = 0.0f;
        px[2 * 4 + 3] = -std::numeric_limits<float>::infinity(); // row 0, column 2, alpha
        writeImage(path("inf.exr"), 3, 2, 4, OIIO::TypeDesc::FLOAT, px.data());
        CHECK(loadError(path("inf.exr")) ==
              prefix("inf.exr") + "non-finite value -inf in channel 3 of texel (2, 0) (column, "
                                  "row from the top of the file)");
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
