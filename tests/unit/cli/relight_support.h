// What the relight tests share: a scene rendered at 160x90, `sandref relight` on a file, and
// G-buffer files written from a rendered EXR with channels renamed, dropped or converted.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>

#include "sandref/image/image.h"
#include "support/cli.h"

namespace sandref::test::relightfiles {

namespace fs = std::filesystem;

inline constexpr const char* kSize = " --width 160 --height 90";

inline std::string scenePath(const std::string& name) {
    return kSource + "/scenes/" + name + ".json";
}

// Renders `scene` at 160x90 into dir/render.exr (every output: the default).
inline fs::path renderSmall(const std::string& scene, const fs::path& dir) {
    const fs::path exr = dir / "render.exr";
    const Run r = run("render " + scenePath(scene) + kSize + " -q -o " + exr.string() + " --png " +
                          (dir / "render.png").string(),
                      dir);
    INFO(r.err);
    REQUIRE(r.status == 0);
    return exr;
}

inline Run relight(const fs::path& gbuffer, const std::string& scene, const fs::path& out,
                   const std::string& extra, const fs::path& dir) {
    return run("relight " + gbuffer.string() + " " + scenePath(scene) + " -o " + out.string() +
                   " --png " + fs::path(out).replace_extension(".png").string() + " " + extra,
               dir);
}

// Writes `img` as an EXR, channel by channel through `edit`: it may rename a channel (return
// the new name), drop it (return ""), and change its values (in place).
inline void
writeEdited(const Image& img, const fs::path& path,
            const std::function<std::string(const std::string&, std::vector<float>&)>& edit,
            bool half = false, bool flipRows = false) {
    std::vector<std::string> names;
    std::vector<std::vector<float>> planes;
    const std::size_t nc = img.channels.size();
    for (std::size_t c = 0; c < nc; ++c) {
        std::vector<float> v(img.pixels());
        for (std::size_t p = 0; p < img.pixels(); ++p) {
            v[p] = img.values[p * nc + c];
        }
        const std::string name = edit(img.channels[c], v);
        if (!name.empty()) {
            names.push_back(name);
            planes.push_back(std::move(v));
        }
    }
    std::vector<float> inter(img.pixels() * names.size());
    for (int y = 0; y < img.height; ++y) {
        const int sy = flipRows ? img.height - 1 - y : y;
        for (int x = 0; x < img.width; ++x) {
            const std::size_t dst = static_cast<std::size_t>(y * img.width + x);
            const std::size_t src = static_cast<std::size_t>(sy * img.width + x);
            for (std::size_t c = 0; c < names.size(); ++c) {
                inter[dst * names.size() + c] = planes[c][src];
            }
        }
    }
    OIIO::ImageSpec spec(img.width, img.height, static_cast<int>(names.size()),
                         half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
    spec.channelnames = names;
    spec.alpha_channel = -1;
    spec.z_channel = -1;
    auto out = OIIO::ImageOutput::create(path.string());
    REQUIRE(out);
    REQUIRE(out->open(path.string(), spec));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, inter.data()));
    REQUIRE(out->close());
}

inline std::string keep(const std::string& c, std::vector<float>&) {
    return c;
}

} // namespace sandref::test::relightfiles
