// The mipmapped tiled EXR writer (image/image_files.h, writeMipmappedExrFile): OpenEXR's
// ROUND_DOWN level sizes, every level's texels bit for bit, refused chains.
#include <cstring>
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

namespace {

// A level whose texels are all different: value = level * 1000 + index (exact in float).
std::vector<float> levelTexels(int level, int w, int h) {
    std::vector<float> v(static_cast<std::size_t>(w) * h * 4);
    for (std::size_t i = 0; i < v.size(); ++i) {
        v[i] = static_cast<float>(level * 1000 + static_cast<int>(i)) + 0.25f;
    }
    return v;
}

} // namespace

TEST_CASE("mip EXR: a 5x3 chain is 5x3, 2x1, 1x1 and reads back bit for bit", "[image][exr]") {
    const fs::path d = test::tempDir("mip-exr");
    const int sizes[3][2] = {{5, 3}, {2, 1}, {1, 1}}; // max(1, floor(n / 2^l))
    std::vector<std::vector<float>> data;
    std::vector<ExrMipLevel> levels;
    for (int l = 0; l < 3; ++l) {
        data.push_back(levelTexels(l, sizes[l][0], sizes[l][1]));
    }
    for (int l = 0; l < 3; ++l) {
        levels.push_back({sizes[l][0], sizes[l][1], data[static_cast<std::size_t>(l)].data()});
    }
    const std::string file = (d / "m.exr").string();
    writeMipmappedExrFile(file, file, levels, {});
    auto in = OIIO::ImageInput::open(file);
    REQUIRE(in);
    CHECK(in->spec().tile_width == 64);
    for (int l = 0; l < 3; ++l) {
        CAPTURE(l);
        REQUIRE(in->seek_subimage(0, l));
        CHECK(in->spec().width == sizes[l][0]);
        CHECK(in->spec().height == sizes[l][1]);
        std::vector<float> back(data[static_cast<std::size_t>(l)].size());
        REQUIRE(in->read_image(0, l, 0, 4, OIIO::TypeDesc::FLOAT, back.data()));
        CHECK(std::memcmp(back.data(), data[static_cast<std::size_t>(l)].data(),
                          back.size() * sizeof(float)) == 0);
    }
    CHECK_FALSE(in->seek_subimage(0, 3));
}

TEST_CASE("mip EXR: a chain that is not OpenEXR's is refused", "[image][exr]") {
    const fs::path d = test::tempDir("mip-exr-bad");
    const std::vector<float> a = levelTexels(0, 4, 4), b = levelTexels(1, 2, 2);
    const std::string file = (d / "m.exr").string();
    const std::vector<ExrMipLevel> missing = {{4, 4, a.data()}, {2, 2, b.data()}}; // no 1x1
    CHECK(test::anyErrorOf([&] { writeMipmappedExrFile(file, "m.exr", missing, {}); }) ==
          "m.exr: 2 mip levels, but OpenEXR's chain of 4x4 has 3");
    const std::vector<ExrMipLevel> wrong = {{4, 4, a.data()}, {2, 1, b.data()}, {1, 1, b.data()}};
    CHECK(test::anyErrorOf([&] { writeMipmappedExrFile(file, "m.exr", wrong, {}); }) ==
          "m.exr: level 1 is 2x1, OpenEXR's rule gives 2x2");
    CHECK(test::listFolder(d).empty());
}
