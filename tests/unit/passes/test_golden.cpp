// Golden images: every shipped scene rendered small and compared, layer by layer, with the
// EXRs in reference_images/golden/. Re-bless after an intended change with
//   SANDREF_BLESS=1 build/release/test_passes "[golden]"
// (or tools/bless), then look at the new images before committing them.
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "sandref/compare/compare.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/frame_output.h"
#include "sandref/scene/scene_loader.h"

namespace fs = std::filesystem;
using namespace sandref;

namespace {

// The comparison is the compare library's with its golden profile
// (compare::kGoldenTolerance, docs/compare.md): a value fails when it differs by more than
// kPixelAbsTol AND by more than kPixelRelTol * |reference| (OIIO's rule); a layer fails when
// more than 0.2 % of its values fail, when any value differs by more than 0.5 * max(1, |ref|),
// or on any NaN/Inf. Same-machine renders are bit-identical; the tolerances absorb libm
// differences between machines in pow/exp2/log2, amplified by lobe exponents up to 512.
constexpr int kGoldenWidth = 192;
constexpr int kGoldenHeight = 108;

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
    const Image ref = readImage(golden.string());
    const fs::path tmp = fs::temp_directory_path() / ("sandref-golden-" + sceneName + ".exr");
    writeExr(tmp.string(), scene, frame);
    const Image rendered = readImage(tmp.string());
    fs::remove(tmp);
    // The channels the golden file holds are compared; a render may write more (outputs added
    // after the file was blessed), never fewer.
    Image out;
    out.file = rendered.file;
    out.width = rendered.width;
    out.height = rendered.height;
    out.channels = ref.channels;
    std::vector<int> from;
    for (const std::string& c : ref.channels) {
        INFO(sceneName << ": golden channel " << c);
        from.push_back(rendered.channelIndex(c));
        REQUIRE(from.back() >= 0);
    }
    for (std::size_t p = 0; p < rendered.pixels(); ++p) {
        for (const int k : from) {
            out.values.push_back(
                rendered.values[p * rendered.channels.size() + static_cast<std::size_t>(k)]);
        }
    }
    compare::CompareOptions opt;
    opt.thresholds = compare::kGoldenTolerance;
    opt.flip.mode = compare::FlipMode::Off;
    const compare::Report rep = compare::compareImages(ref, out, opt);
    INFO(sceneName << ":\n" << compare::reportTable(rep));
    REQUIRE(rep.layers.size() > 0);
    for (const compare::LayerStats& l : rep.layers) {
        INFO(sceneName << " layer " << l.name << ": " << l.failed << " of " << l.values
                       << " values fail");
        CHECK(l.nanTest + l.infTest == 0);
        CHECK(!l.hardFailed);
        CHECK(l.status != compare::Status::Fail);
    }
    CHECK(rep.status != compare::Status::Fail);
}

} // namespace

TEST_CASE("golden: dunes", "[golden]") {
    compareGolden("dunes");
}
TEST_CASE("golden: snow", "[golden]") {
    compareGolden("snow");
}
TEST_CASE("golden: night", "[golden]") {
    compareGolden("night");
}
TEST_CASE("golden: all-layers", "[golden]") {
    compareGolden("all-layers");
}
TEST_CASE("golden: pillar", "[golden]") {
    compareGolden("pillar");
}
