// One image file read whole through OpenImageIO (not through sandref's own readers), its
// channels by name, and written back: what the command-line tests check sandref's files with.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>

namespace sandref::test {

struct OiioImage {
    OIIO::ImageSpec spec;
    std::vector<float> px;
    explicit OiioImage(const std::filesystem::path& file) {
        auto in = OIIO::ImageInput::open(file.string());
        REQUIRE(in);
        spec = in->spec();
        px.resize(static_cast<std::size_t>(spec.width) * static_cast<std::size_t>(spec.height) *
                  static_cast<std::size_t>(spec.nchannels));
        REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()));
    }
    // The value of `channel` at pixel (x, y).
    [[nodiscard]] float at(int x, int y, const std::string& channel) const {
        const int c = spec.channelindex(channel);
        REQUIRE(c >= 0);
        return px[(static_cast<std::size_t>(y) * static_cast<std::size_t>(spec.width) +
                   static_cast<std::size_t>(x)) *
                      static_cast<std::size_t>(spec.nchannels) +
                  static_cast<std::size_t>(c)];
    }
    // Writes the pixels (as FLOAT) with the same spec.
    void write(const std::filesystem::path& file) const {
        auto out = OIIO::ImageOutput::create(file.string());
        REQUIRE(out);
        REQUIRE(out->open(file.string(), spec));
        REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
        REQUIRE(out->close());
    }
};

} // namespace sandref::test
