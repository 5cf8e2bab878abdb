// writeExrFile / writePngFile: channels, order, strides and header attributes as given.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <OpenImageIO/imageio.h>

#include "sandref/core/error.h"
#include "sandref/image/image_files.h"
#include "support/cli.h"
#include "support/errors.h"

namespace fs = std::filesystem;
using namespace sandref;

TEST_CASE("writeExrFile: channels in order, strided planes, attributes and compression",
          "[image][outputs]") {
    const fs::path d = sandref::test::tempDir("image-files-exr");
    const std::string path = (d / "c.exr").string();
    const int w = 5, h = 3, n = w * h;
    std::vector<float> rgba(4 * n), depth(n);
    for (int p = 0; p < n; ++p) {
        for (int c = 0; c < 4; ++c) {
            rgba[static_cast<std::size_t>(4 * p + c)] =
                static_cast<float>(p) + 0.25f * static_cast<float>(c);
        }
        depth[static_cast<std::size_t>(p)] = -static_cast<float>(p);
    }
    const std::vector<ExrChannel> ch = {
        {"G", rgba.data() + 1, 4}, {"A", rgba.data() + 3, 4}, {"Z", depth.data(), 1}};
    ExrMatrix m{};
    for (std::size_t i = 0; i < m.size(); ++i) {
        m[i] = static_cast<float>(i) - 3.5f;
    }
    const std::vector<ExrAttribute> attrs = {
        {"sandref:note", std::string("hello")}, {"seconds", 1.5f}, {"worldToCamera", m}};
    writeExrFile(path, "shown.exr", w, h, ch, attrs, 2);

    auto in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    const OIIO::ImageSpec& s = in->spec();
    CHECK(s.width == w);
    CHECK(s.height == h);
    REQUIRE(s.nchannels == 3);
    CHECK(s.channelnames == std::vector<std::string>{"G", "A", "Z"});
    CHECK(s.alpha_channel == 1);
    CHECK(s.z_channel == 2);
    CHECK(s.get_string_attribute("compression") == "zip");
    CHECK(s.get_string_attribute("Software") == std::string("sandref ") + SANDREF_VERSION);
    CHECK(s.get_string_attribute("sandref:note") == "hello");
    CHECK(s.get_float_attribute("seconds") == 1.5f);
    const OIIO::ParamValue* pm = s.find_attribute("worldToCamera", OIIO::TypeMatrix44);
    REQUIRE(pm != nullptr);
    const float* back = static_cast<const float*>(pm->data());
    CHECK(std::vector<float>(back, back + 16) == std::vector<float>(m.begin(), m.end()));

    std::vector<float> px(static_cast<std::size_t>(3 * n));
    REQUIRE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, px.data()));
    for (int p = 0; p < n; ++p) {
        CAPTURE(p);
        CHECK(px[static_cast<std::size_t>(3 * p)] == static_cast<float>(p) + 0.25f);
        CHECK(px[static_cast<std::size_t>(3 * p + 1)] == static_cast<float>(p) + 0.75f);
        CHECK(px[static_cast<std::size_t>(3 * p + 2)] == -static_cast<float>(p));
    }
}

TEST_CASE("writeExrFile: more rows than one band; no channels is an error", "[image][outputs]") {
    const fs::path d = sandref::test::tempDir("image-files-bands");
    const std::string path = (d / "tall.exr").string();
    const int w = 3, h = 300; // bands of 128 rows: 128, 128, 44
    std::vector<float> v(static_cast<std::size_t>(w * h));
    for (std::size_t i = 0; i < v.size(); ++i) {
        v[i] = static_cast<float>(i);
    }
    const std::vector<ExrChannel> ch = {{"Y", v.data(), 1}};
    writeExrFile(path, path, w, h, ch, {}, 1);
    auto in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    std::vector<float> back(v.size());
    REQUIRE(in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, back.data()));
    CHECK(back == v);
    in.reset();

    const std::string empty = (d / "empty.exr").string();
    CHECK(sandref::test::anyErrorOf([&] { writeExrFile(empty, "e.exr", w, h, {}, {}, 1); }) ==
          "e.exr: no channels to write");
    CHECK_FALSE(fs::exists(empty));
}

TEST_CASE("writePngFile: RGB bytes read back exactly, tagged sRGB", "[image][outputs]") {
    const fs::path d = sandref::test::tempDir("image-files-png");
    const std::string path = (d / "p.png").string();
    const int w = 7, h = 4;
    std::vector<std::uint8_t> rgb(static_cast<std::size_t>(3 * w * h));
    for (std::size_t i = 0; i < rgb.size(); ++i) {
        rgb[i] = static_cast<std::uint8_t>(i * 37u);
    }
    writePngFile(path, path, w, h, rgb.data());
    auto in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    CHECK(in->spec().width == w);
    CHECK(in->spec().height == h);
    CHECK(in->spec().nchannels == 3);
    CHECK(in->spec().get_string_attribute("oiio:ColorSpace") == "sRGB");
    std::vector<std::uint8_t> back(rgb.size());
    REQUIRE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, back.data()));
    CHECK(back == rgb);
}
