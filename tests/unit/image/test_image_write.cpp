// writeImageChecked: every write reaches the file or the call fails with the system's reason.
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <sys/resource.h>

#include <OpenImageIO/imageio.h>

#include "sandref/core/error.h"
#include "sandref/core/output_files.h"
#include "sandref/image/image_write.h"
#include "support/cli.h"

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

TEST_CASE("writeImageChecked: a PNG that does not fit fails with the system's reason",
          "[image][outputs]") {
    const fs::path d = sandref::test::tempDir("image-full");
    const std::string path = (d / "n.png").string();
    const std::vector<unsigned char> px = noise(128, 128); // ~49 KB of PNG
    const OIIO::ImageSpec spec(128, 128, 3, OIIO::TypeDesc::UINT8);
    std::string msg;
    {
        const FileSizeLimit limit(8192);
        try {
            writeImageChecked(path, "shown.png", "PNG", spec, [&](OIIO::ImageOutput& out) {
                return out.write_image(OIIO::TypeDesc::UINT8, px.data());
            });
        } catch (const RenderError& e) {
            msg = e.what();
        }
    }
    CHECK(msg == "shown.png: cannot write PNG: File too large");
}

TEST_CASE("writeImageChecked: a PNG with room reads back exactly", "[image][outputs]") {
    const fs::path d = sandref::test::tempDir("image-ok");
    const std::string path = (d / "n.png").string();
    const std::vector<unsigned char> px = noise(64, 32);
    const OIIO::ImageSpec spec(64, 32, 3, OIIO::TypeDesc::UINT8);
    writeImageChecked(path, path, "PNG", spec, [&](OIIO::ImageOutput& out) {
        return out.write_image(OIIO::TypeDesc::UINT8, px.data());
    });
    auto in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    CHECK(in->spec().width == 64);
    CHECK(in->spec().height == 32);
    std::vector<unsigned char> back(px.size());
    REQUIRE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, back.data()));
    CHECK(back == px);
}

TEST_CASE("writeImageChecked: an EXR that does not fit fails, one with room round-trips",
          "[image][outputs]") {
    const fs::path d = sandref::test::tempDir("image-exr");
    const std::string path = (d / "f.exr").string();
    std::vector<float> px(64 * 64 * 4);
    for (std::size_t i = 0; i < px.size(); ++i) {
        px[i] = static_cast<float>(i % 977) * 0.37f;
    }
    OIIO::ImageSpec spec(64, 64, 4, OIIO::TypeDesc::FLOAT);
    spec.attribute("compression", "zip");
    const auto body = [&](OIIO::ImageOutput& out) {
        return out.write_image(OIIO::TypeDesc::FLOAT, px.data());
    };
    std::string msg;
    {
        const FileSizeLimit limit(4096);
        try {
            writeImageChecked(path, "f.exr", "EXR", spec, body);
        } catch (const RenderError& e) {
            msg = e.what();
        }
    }
    CHECK(msg == "f.exr: cannot write EXR: File too large");
    writeImageChecked(path, "f.exr", "EXR", spec, body);
    auto in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    std::vector<float> back(px.size());
    REQUIRE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, back.data()));
    CHECK(back == px);
}
