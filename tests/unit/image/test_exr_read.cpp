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
