// readExrFloatPixels / readExrFloatChannels: some channels of a float EXR, exactly, in the
// order asked for (or the file's), on any thread count; anything else is left to the general
// reader (false).
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <OpenImageIO/imageio.h>

#include "sandref/image/exr_read.h"
#include "sandref/image/image_files.h"
#include "support/cli.h"

namespace fs = std::filesystem;
using namespace sandref;

namespace {

constexpr int kW = 5, kH = 3, kN = kW * kH;

// Channel c's value at pixel p of the test file: distinct for every channel and pixel.
float value(int c, int p) {
    return static_cast<float>(100 * c + p) + 0.125f;
}

// A 5x3 float EXR with the channels "Z", "A", "extra", "B" (OpenEXR stores them sorted: A, B,
// Z, extra), channel k of that list holding value(k, p).
std::string fourChannels(const fs::path& d) {
    static const char* const kNames[4] = {"Z", "A", "extra", "B"};
    std::vector<std::vector<float>> planes(4, std::vector<float>(kN));
    std::vector<ExrChannel> ch;
    for (int c = 0; c < 4; ++c) {
        for (int p = 0; p < kN; ++p) {
            planes[static_cast<std::size_t>(c)][static_cast<std::size_t>(p)] = value(c, p);
        }
        ch.push_back({kNames[c], planes[static_cast<std::size_t>(c)].data(), 1});
    }
    const std::string path = (d / "four.exr").string();
    writeExrFile(path, path, kW, kH, ch, {}, 1);
    return path;
}

} // namespace

TEST_CASE("readExrFloatPixels: a subset of the channels, in the order asked for", "[image][exr]") {
    const fs::path d = sandref::test::tempDir("exr-read-subset");
    const std::string path = fourChannels(d);
    for (const int threads : {1, 2, 4}) {
        CAPTURE(threads);
        std::vector<float> v;
        REQUIRE(readExrFloatPixels(path, {"B", "Z"}, kW, kH, threads, v));
        REQUIRE(v.size() == static_cast<std::size_t>(2 * kN));
        for (int p = 0; p < kN; ++p) {
            CAPTURE(p);
            CHECK(v[static_cast<std::size_t>(2 * p)] == value(3, p));
            CHECK(v[static_cast<std::size_t>(2 * p + 1)] == value(0, p));
        }
    }
    std::vector<float> v;
    CHECK_FALSE(readExrFloatPixels(path, {"B", "nope"}, kW, kH, 1, v));
    CHECK(v.empty());
    CHECK_FALSE(readExrFloatPixels(path, {"B"}, kW + 1, kH, 1, v)); // another size
    CHECK(v.empty());
}

TEST_CASE("readExrFloatChannels: the wanted channels the file has, in the file's order",
          "[image][exr]") {
    const fs::path d = sandref::test::tempDir("exr-read-channels");
    const std::string path = fourChannels(d);
    for (const int threads : {1, 2}) {
        CAPTURE(threads);
        ExrChannelRead r;
        REQUIRE(readExrFloatChannels(path, {"extra", "missing", "A", "Z"}, threads, r));
        CHECK(r.width == kW);
        CHECK(r.height == kH);
        CHECK(r.fileChannels == std::vector<std::string>{"A", "B", "Z", "extra"});
        CHECK(r.channels == std::vector<std::string>{"A", "Z", "extra"});
        REQUIRE(r.values.size() == static_cast<std::size_t>(3 * kN));
        for (int p = 0; p < kN; ++p) {
            CAPTURE(p);
            CHECK(r.values[static_cast<std::size_t>(3 * p)] == value(1, p));
            CHECK(r.values[static_cast<std::size_t>(3 * p + 1)] == value(0, p));
            CHECK(r.values[static_cast<std::size_t>(3 * p + 2)] == value(2, p));
        }
    }
    ExrChannelRead r;
    CHECK_FALSE(readExrFloatChannels(path, {"missing"}, 1, r)); // none of them
    CHECK(r.channels.empty());
    CHECK(r.values.empty());
    CHECK_FALSE(readExrFloatChannels((d / "absent.exr").string(), {"A"}, 1, r));

    // A PNG, and an EXR with an integer channel, are the general reader's.
    const std::string png = (d / "p.png").string();
    const std::vector<unsigned char> rgb(static_cast<std::size_t>(3 * kN), 7);
    writePngFile(png, png, kW, kH, rgb.data());
    CHECK_FALSE(readExrFloatChannels(png, {"R"}, 1, r));
    const std::string uintExr = (d / "uint.exr").string();
    OIIO::ImageSpec spec(kW, kH, 2, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"A", "id"};
    spec.channelformats = {OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::UINT};
    auto out = OIIO::ImageOutput::create(uintExr);
    REQUIRE(out);
    REQUIRE(out->open(uintExr, spec));
    std::vector<float> px(static_cast<std::size_t>(2 * kN), 1.0f);
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    REQUIRE(out->close());
    CHECK_FALSE(readExrFloatChannels(uintExr, {"A"}, 1, r));
    CHECK(r.values.empty());
}

namespace {

// A 5x3 EXR written through OpenImageIO with the channels `names` (each of type `type`); with
// `window`, its pixels are the data window at (1, 2) of an 8x6 frame.
std::string namedChannels(const fs::path& d, const std::string& stem,
                          const std::vector<std::string>& names, OIIO::TypeDesc type,
                          bool window = false) {
    const std::string path = (d / (stem + ".exr")).string();
    OIIO::ImageSpec spec(kW, kH, static_cast<int>(names.size()), type);
    spec.channelnames = names;
    if (window) {
        spec.x = 1;
        spec.y = 2;
        spec.full_width = 8;
        spec.full_height = 6;
    }
    auto out = OIIO::ImageOutput::create(path);
    REQUIRE(out);
    REQUIRE(out->open(path, spec));
    std::vector<float> px(names.size() * static_cast<std::size_t>(kN), 0.5f);
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    REQUIRE(out->close());
    return path;
}

} // namespace

TEST_CASE("readExrFloatInfo describes a float EXR exactly as the plugin does, channel order too",
          "[image][exr]") {
    const fs::path d = sandref::test::tempDir("exr-read-info");
    // sandref's own layers, reserved names in other cases and layers, positions (X with Y or
    // Z), names with several dots, and names that only look reserved.
    const std::vector<std::vector<std::string>> sets = {
        {"R",           "G",         "B",         "A",         "Z",        "materialId",
         "windowDepth", "N.X",       "N.Y",       "N.Z",       "Nshade.X", "Nshade.Y",
         "Nshade.Z",    "P.X",       "P.Y",       "P.Z",       "albedo.R", "albedo.G",
         "albedo.B",    "compose.R", "compose.G", "compose.B", "uv.U",     "uv.V"},
        {"b", "g", "r", "a", "depth", "zback", "Zz"},
        {"X", "Z", "Y", "real", "imag", "Alpha", "Red", "Green", "Blue"},
        {"n.x", "n.z", "n.w", "p.Y", "p.q", "p.A"},
        {"a.b.X", "a.b.Y", "a.c", "a.R", "ab", "a", "RA", "AR", "GA", "AG", "BA", "AB"},
        {"layer.Depth", "layer.Z", "layer.A", "layer.B", "other.G"},
    };
    int n = 0;
    for (const auto& names : sets) {
        for (const OIIO::TypeDesc type : {OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::HALF}) {
            CAPTURE(names, type.c_str(), n);
            const std::string path =
                namedChannels(d, "set" + std::to_string(n), names, type, n % 3 == 1);
            ++n;
            ImageFileInfo mine, plugin;
            REQUIRE(readExrFloatInfo(path, mine));
            REQUIRE(readImageFileInfo(path, false, plugin).empty());
            CHECK(mine.channelNames == plugin.channelNames);
            CHECK(mine.channels == plugin.channels);
            CHECK(mine.width == plugin.width);
            CHECK(mine.height == plugin.height);
            CHECK(mine.x == plugin.x);
            CHECK(mine.y == plugin.y);
            CHECK(mine.fullWidth == plugin.fullWidth);
            CHECK(mine.fullHeight == plugin.fullHeight);
            CHECK(mine.depth == plugin.depth);
            CHECK(mine.stored == plugin.stored);
            CHECK(mine.floating == plugin.floating);
            CHECK(mine.multiPart == plugin.multiPart);
        }
    }
    ImageFileInfo framed;
    REQUIRE(readExrFloatInfo((d / "set1.exr").string(), framed));
    CHECK((framed.x == 1 && framed.y == 2 && framed.fullWidth == 8 && framed.fullHeight == 6));
    // The order itself, for the first set: colours, alpha and depth first, then by name; a
    // layer's X, Y, Z in that order.
    CHECK(exrPresentationOrder(sets[0]) ==
          std::vector<std::string>{"R",          "G",           "B",        "A",        "Z",
                                   "materialId", "windowDepth", "N.X",      "N.Y",      "N.Z",
                                   "Nshade.X",   "Nshade.Y",    "Nshade.Z", "P.X",      "P.Y",
                                   "P.Z",        "albedo.R",    "albedo.G", "albedo.B", "compose.R",
                                   "compose.G",  "compose.B",   "uv.U",     "uv.V"});

    // Left to the plugin: a luminance-chroma image, an integer channel, a PNG, a missing file.
    ImageFileInfo untouched;
    untouched.width = -7;
    CHECK_FALSE(readExrFloatInfo(namedChannels(d, "yc", {"Y", "BY", "RY"}, OIIO::TypeDesc::HALF),
                                 untouched));
    const std::string png = (d / "p.png").string();
    const std::vector<unsigned char> rgb(static_cast<std::size_t>(3 * kN), 7);
    writePngFile(png, png, kW, kH, rgb.data());
    CHECK_FALSE(readExrFloatInfo(png, untouched));
    CHECK_FALSE(readExrFloatInfo((d / "absent.exr").string(), untouched));
    CHECK(untouched.width == -7);
}
