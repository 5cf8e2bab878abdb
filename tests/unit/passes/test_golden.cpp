// Golden images: every shipped scene rendered small and compared, layer by layer, with the
// EXRs in reference_images/golden/. Re-bless after an intended change with
//   SANDREF_BLESS=1 build/release/test_render "[golden]"
// (or tools/bless), then look at the new images before committing them.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>

#include "support/shading.h"

#include "sandref/passes/frame_output.h"
#include "sandref/passes/frame.h"
#include "sandref/scene/scene_loader.h"

namespace fs = std::filesystem;
using namespace sandref;

namespace {

// A value fails when it differs by more than kAbsTol AND by more than kRelTol * |reference|
// (OIIO's rule); a channel group fails when more than kFailFraction of its values fail or any
// value differs by more than kHardFail * max(1, |reference|). Same-machine renders are
// bit-identical; the tolerances absorb libm differences between machines in pow/exp2/log2,
// amplified by lobe exponents up to 512 (spec 12.3): test::kPixelAbsTol and kPixelRelTol.
constexpr auto kAbsTol = static_cast<float>(test::kPixelAbsTol);
constexpr auto kRelTol = static_cast<float>(test::kPixelRelTol);
constexpr double kFailFraction = 0.002;
constexpr float kHardFail = 0.5f;

constexpr int kGoldenWidth = 192;
constexpr int kGoldenHeight = 108;

struct ExrImage {
    int width = 0, height = 0;
    std::vector<std::string> names;
    std::vector<float> pixels;
};

ExrImage readExr(const fs::path& p) {
    ExrImage img;
    auto in = OIIO::ImageInput::open(p.string());
    REQUIRE(in);
    img.width = in->spec().width;
    img.height = in->spec().height;
    img.names = in->spec().channelnames;
    img.pixels.resize(static_cast<std::size_t>(img.width * img.height) * img.names.size());
    REQUIRE(in->read_image(0, 0, 0, -1, OIIO::TypeDesc::FLOAT, img.pixels.data()));
    return img;
}

std::string group(const std::string& channel) {
    const auto dot = channel.rfind('.');
    return dot == std::string::npos ? std::string("beauty/") + channel : channel.substr(0, dot);
}

void compareGolden(const std::string& sceneName) {
    const fs::path src(SANDREF_SOURCE_DIR);
    Scene scene = loadScene((src / "scenes" / (sceneName + ".json")).string(),
                            {{"render.width", std::to_string(kGoldenWidth)},
                             {"render.height", std::to_string(kGoldenHeight)}});
    scene.file = "scenes/" + sceneName + ".json"; // the header names the scene relative to the repo
    const Frame frame = render(scene);
    const fs::path golden = src / "reference_images" / "golden" / (sceneName + ".exr");
    if (const char* bless = std::getenv("SANDREF_BLESS"); bless && std::string(bless) == "1") {
        fs::create_directories(golden.parent_path());
        writeExr(golden.string(), scene, frame);
        WARN("blessed " << golden.string());
        return;
    }
    REQUIRE(fs::exists(golden));
    const ExrImage ref = readExr(golden);
    const fs::path tmp = fs::temp_directory_path() / ("sandref-golden-" + sceneName + ".exr");
    writeExr(tmp.string(), scene, frame);
    const ExrImage out = readExr(tmp);
    fs::remove(tmp);
    REQUIRE(out.width == ref.width);
    REQUIRE(out.height == ref.height);
    REQUIRE(out.names == ref.names);
    const std::size_t nch = ref.names.size();
    std::map<std::string, std::pair<std::size_t, std::size_t>> fails; // group -> (failed, total)
    for (std::size_t p = 0; p < static_cast<std::size_t>(ref.width * ref.height); ++p) {
        for (std::size_t c = 0; c < nch; ++c) {
            const float r = ref.pixels[p * nch + c], v = out.pixels[p * nch + c];
            REQUIRE(std::isfinite(v));
            const float d = std::fabs(v - r);
            auto& f = fails[group(ref.names[c])];
            ++f.second;
            if (d > kAbsTol && d > kRelTol * std::fabs(r)) {
                ++f.first;
            }
            INFO(sceneName << " channel " << ref.names[c] << " pixel " << p % ref.width << ","
                           << p / ref.width << " ref " << r << " got " << v);
            REQUIRE(d <= kHardFail * std::max(1.0f, std::fabs(r)));
        }
    }
    for (const auto& [g, f] : fails) {
        INFO(sceneName << " layer " << g << ": " << f.first << " of " << f.second << " values fail");
        CHECK(static_cast<double>(f.first) <= kFailFraction * static_cast<double>(f.second));
    }
}

} // namespace

TEST_CASE("golden: dunes", "[golden]") { compareGolden("dunes"); }
TEST_CASE("golden: snow", "[golden]") { compareGolden("snow"); }
TEST_CASE("golden: night", "[golden]") { compareGolden("night"); }
TEST_CASE("golden: all-layers", "[golden]") { compareGolden("all-layers"); }
TEST_CASE("golden: pillar", "[golden]") { compareGolden("pillar"); }
