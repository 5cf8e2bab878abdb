// The texture loader's checks of hostile files (src/texture/image_checks.cpp) and the texel
// bound: exact messages, and nothing the libraries print reaching stderr.
#include <catch2/catch.hpp>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "../../../src/texture/image_checks.h"
#include "sandref/core/error.h"
#include "sandref/texture/texture_io.h"
#include "texture_files.h"

using namespace sandref;
using namespace sandref::test;

TEST_CASE("loadTextureFile: float texels are bounded to +-1e6 as scene colours are",
          "[texture][io]") {
    const TempDir dir("texel-bound");
    std::vector<float> px(3 * 2 * 4, 0.25f);
    px[0] = 1e6f; // the bound itself loads
    px[1] = -1e6f;
    writeImage(dir.file("edge.exr"), 3, 2, 4, OIIO::TypeDesc::FLOAT, px.data());
    CHECK(loadError(dir.file("edge.exr")) == "(loaded)");
    px[4 * 1 + 0] = 3.4e38f; // file row 0, column 1, R: finite, but every product overflows
    writeImage(dir.file("huge.exr"), 3, 2, 4, OIIO::TypeDesc::FLOAT, px.data());
    CHECK(loadError(dir.file("huge.exr")) ==
          dir.file("huge.exr") +
              ": cannot read texture: value 3.4e+38 beyond the texel bound of +-1e6 (that of "
              "scene colours) in channel 0 of texel (1, 0) (column, row from the top of the file)");
    px[4 * 1 + 0] = 0.0f;
    px[4 * 5 + 2] = -2e6f; // row 1, column 2, B
    writeImage(dir.file("neg.exr"), 3, 2, 4, OIIO::TypeDesc::FLOAT, px.data());
    CHECK(loadError(dir.file("neg.exr")) ==
          dir.file("neg.exr") +
              ": cannot read texture: value -2e+06 beyond the texel bound of +-1e6 (that of "
              "scene colours) in channel 2 of texel (2, 1) (column, row from the top of the file)");
}

TEST_CASE("loadTextureFile: a file whose content is another format's names that format",
          "[texture][io]") {
    const TempDir dir("content");
    std::vector<std::uint8_t> px(8 * 4 * 3, 90);
    writeImage(dir.file("a.jpg"), 8, 4, 3, OIIO::TypeDesc::UINT8, px.data());
    CHECK(loadError(dir.file("a.jpg")) == "(loaded)");
    writeBytes(dir.file("a.png"), readBytes(dir.file("a.jpg")));
    CHECK(loadError(dir.file("a.png")) ==
          dir.file("a.png") +
              ": cannot read texture: the file holds JPEG data, not PNG as its name '.png' says "
              "(name it .jpg to read it)");
    writeBytes(dir.file("p.TGA"), makePng(2, 2));
    CHECK(loadError(dir.file("p.TGA")) ==
          dir.file("p.TGA") +
              ": cannot read texture: the file holds PNG data, not TGA as its name '.TGA' says "
              "(name it .png to read it)");
    // Content no signature names is left to the reader the extension names.
    writeBytes(dir.file("text.png"), "hello, not an image at all");
    const std::string text = loadError(dir.file("text.png"));
    CHECK(text.find("holds") == std::string::npos);
}

TEST_CASE("checkTextureHeader: no fixed sample limit, 16384 on a side", "[texture][io]") {
    ImageFileInfo info;
    info.width = 16384;
    info.height = 16384;
    info.channels = 3;
    // A 16384x16384 RGB file of 1 MiB could hold its samples: only memory can refuse it now.
    CHECK(detail::checkTextureHeader(info, std::uintmax_t{1} << 20).empty());
    info.channels = 4;
    CHECK(detail::checkTextureHeader(info, std::uintmax_t{1} << 20).empty());
    info.width = 16385;
    CHECK(detail::checkTextureHeader(info, std::uintmax_t{1} << 20) ==
          "size 16385x16384 exceeds 16384 texels on a side");
}

TEST_CASE("loadTextureFile: a 16384x16 RGB PNG loads", "[texture][io]") {
    const TempDir dir("wide");
    std::vector<std::uint8_t> px(16384 * 16 * 3, 0);
    px[3 * 16383] = 200; // top row, last column, R
    writeImage(dir.file("w.png"), 16384, 16, 3, OIIO::TypeDesc::UINT8, px.data());
    const Texture t = loadTextureFile(dir.file("w.png"), ColorSpace::Linear, false);
    REQUIRE(t.levels.size() == 1);
    CHECK(t.levels[0].width == 16384);
    CHECK(t.levels[0].height == 16);
    CHECK(t.levels[0].bytes[4 * (15 * 16384 + 16383)] == 200); // file row 0 is texture row 15
}

TEST_CASE("readTextureFileInfo: damaged files answer in words, stderr stays empty",
          "[texture][io]") {
    const TempDir dir("info");
    const std::string png = makePng(4, 4);
    ImageFileInfo info;
    std::string why;
    writeBytes(dir.file("ok.png"), png);
    CHECK(stderrDuring([&] { why = readTextureFileInfo(dir.file("ok.png"), info); }).empty());
    CHECK(why.empty());
    CHECK(info.width == 4);
    // Only the signature and IHDR: refused before libpng reads it.
    writeBytes(dir.file("head.png"), png.substr(0, 8 + 25));
    CHECK(stderrDuring([&] { why = readTextureFileInfo(dir.file("head.png"), info); }).empty());
    CHECK(why == dir.file("head.png") +
                     ": cannot read texture: PNG file truncated: it ends before the IEND chunk");
    // A damaged IHDR CRC: libpng reads the header, fails and prints "libpng error: IHDR: CRC
    // error" itself; the preflight says nothing (the loader reports the file in one line).
    std::string crc = png;
    crc[8 + 8 + 13] ^= 0x21;
    writeBytes(dir.file("crc.png"), crc);
    CHECK(stderrDuring([&] { why = readTextureFileInfo(dir.file("crc.png"), info); }).empty());
    CHECK(!why.empty());
    const std::string loaded = loadError(dir.file("crc.png")); // stderr empty, one line
    CHECK(loaded.rfind(dir.file("crc.png") + ": cannot read texture: ", 0) == 0);
    CHECK(loaded.find("libpng error") == std::string::npos);
}
