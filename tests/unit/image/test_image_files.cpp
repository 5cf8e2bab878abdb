// writeExrFile / writePngFile: channels, order, strides and header attributes as given; every
// compression round-trips; a file that does not fit fails with the system's reason.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <sys/resource.h>

#include <OpenImageIO/imageio.h>

#include "sandref/core/error.h"
#include "sandref/core/output_files.h"
#include "sandref/image/image_files.h"
#include "support/cli.h"
#include "support/errors.h"

namespace fs = std::filesystem;
using namespace sandref;

namespace {

// A noisy 8-bit image that PNG cannot compress much (about 3 bytes per pixel).
std::vector<unsigned char> noise(int w, int h) {
    std::vector<unsigned char> px(static_cast<std::size_t>(w * h * 3));
    unsigned state = 12345u;
    for (unsigned char& c : px) {
        state = state * 1664525u + 1013904223u;
        c = static_cast<unsigned char>(state >> 24);
    }
    return px;
}

// Lowers RLIMIT_FSIZE for the scope (SIGXFSZ ignored, so writes fail with EFBIG instead).
class FileSizeLimit {
public:
    explicit FileSizeLimit(rlim_t bytes) {
        ignoreFileSizeSignal();
        ::getrlimit(RLIMIT_FSIZE, &mOld);
        rlimit r = mOld;
        r.rlim_cur = bytes;
        ::setrlimit(RLIMIT_FSIZE, &r);
    }
    ~FileSizeLimit() { ::setrlimit(RLIMIT_FSIZE, &mOld); }
    FileSizeLimit(const FileSizeLimit&) = delete;
    FileSizeLimit& operator=(const FileSizeLimit&) = delete;

private:
    rlimit mOld{};
};

} // namespace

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
    CHECK(s.get_string_attribute("compression") == "rle"); // the default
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

TEST_CASE("writeExrFile: a tall image; no channels is an error", "[image][outputs]") {
    const fs::path d = sandref::test::tempDir("image-files-bands");
    const std::string path = (d / "tall.exr").string();
    const int w = 3, h = 300; // 18 full blocks of 16 rows and one of 12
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

TEST_CASE("writeExrFile: every compression round-trips exactly and is named in the header",
          "[image][outputs]") {
    const fs::path d = sandref::test::tempDir("image-files-compression");
    const int w = 37, h = 41; // not a multiple of any compression's block of rows
    std::vector<float> v(static_cast<std::size_t>(w * h));
    for (std::size_t i = 0; i < v.size(); ++i) {
        v[i] = static_cast<float>(i % 977) * 0.37f - 50.0f;
    }
    const std::vector<ExrChannel> ch = {{"Y", v.data(), 1}};
    for (const ExrCompression c : {ExrCompression::Zip, ExrCompression::Zips, ExrCompression::Piz,
                                   ExrCompression::None, ExrCompression::Rle}) {
        const std::string name = exrCompressionName(c);
        CAPTURE(name);
        const std::string path = (d / (name + ".exr")).string();
        writeExrFile(path, path, w, h, ch, {}, 2, c);
        auto in = OIIO::ImageInput::open(path);
        REQUIRE(in);
        CHECK(in->spec().get_string_attribute("compression") == name);
        std::vector<float> back(v.size());
        REQUIRE(in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, back.data()));
        CHECK(back == v);
    }
}

TEST_CASE("writePngFile: a PNG that does not fit fails with the system's reason",
          "[image][outputs]") {
    const fs::path d = sandref::test::tempDir("image-full");
    const std::string path = (d / "n.png").string();
    const std::vector<unsigned char> px = noise(128, 128); // ~49 KB of PNG
    std::string msg;
    {
        const FileSizeLimit limit(8192);
        try {
            writePngFile(path, "shown.png", 128, 128, px.data());
        } catch (const RenderError& e) {
            msg = e.what();
        }
    }
    CHECK(msg == "shown.png: cannot write PNG: File too large");
}

TEST_CASE("writePngFile: grey, grey+alpha, RGBA and 16-bit samples read back exactly",
          "[image][outputs]") {
    const fs::path d = sandref::test::tempDir("image-png-formats");
    const int w = 9, h = 5;
    for (const int bits : {8, 16}) {
        for (int nch = 1; nch <= 4; ++nch) {
            CAPTURE(bits, nch);
            const std::size_t n = static_cast<std::size_t>(w * h * nch);
            std::vector<std::uint16_t> v16(n);
            std::vector<std::uint8_t> v8(n);
            for (std::size_t i = 0; i < n; ++i) {
                v16[i] = static_cast<std::uint16_t>(i * 4099u);
                v8[i] = static_cast<std::uint8_t>(i * 37u);
            }
            const std::string path =
                (d / ("p" + std::to_string(bits) + "_" + std::to_string(nch) + ".png")).string();
            PngImage img;
            img.width = w;
            img.height = h;
            img.channels = nch;
            img.bitDepth = bits;
            img.pixels = bits == 8 ? static_cast<const void*>(v8.data()) : v16.data();
            img.srgb = false;
            const PngText text[1] = {{"sandref:note", "x"}};
            img.text = text;
            writePngFile(path, path, img);
            OIIO::ImageSpec config;
            config.attribute("oiio:UnassociatedAlpha", 1);
            auto in = OIIO::ImageInput::open(path, &config);
            REQUIRE(in);
            CHECK(in->spec().nchannels == nch);
            CHECK(in->spec().get_string_attribute("sandref:note") == "x");
            if (bits == 8) {
                std::vector<std::uint8_t> back(n);
                REQUIRE(in->read_image(0, 0, 0, nch, OIIO::TypeDesc::UINT8, back.data()));
                CHECK(back == v8);
            } else {
                std::vector<std::uint16_t> back(n);
                REQUIRE(in->read_image(0, 0, 0, nch, OIIO::TypeDesc::UINT16, back.data()));
                CHECK(back == v16);
            }
        }
    }
}

TEST_CASE("writeExrFile: an EXR that does not fit fails with the system's reason",
          "[image][outputs]") {
    const fs::path d = sandref::test::tempDir("image-exr");
    const std::string path = (d / "f.exr").string();
    std::vector<float> px(64 * 64);
    for (std::size_t i = 0; i < px.size(); ++i) {
        px[i] = static_cast<float>(i % 977) * 0.37f;
    }
    const std::vector<ExrChannel> ch = {{"Y", px.data(), 1}};
    std::string msg;
    {
        const FileSizeLimit limit(4096);
        try {
            writeExrFile(path, "f.exr", 64, 64, ch, {}, 1);
        } catch (const RenderError& e) {
            msg = e.what();
        }
    }
    CHECK(msg == "f.exr: cannot write EXR: File too large");
}
