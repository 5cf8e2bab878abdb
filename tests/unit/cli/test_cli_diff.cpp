// `sandref diff`: exit statuses, one-line errors, and outputs written all or nothing.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>

#include "support/cli.h"

namespace fs = std::filesystem;
using namespace sandref::test;
using Catch::Matchers::Contains;
using Catch::Matchers::EndsWith;

namespace {

const std::string kGolden = kSource + "/reference_images/golden/dunes.exr";
const std::string kData = kSource + "/tests/data/compare/";

// A float RGB EXR whose pixel (x, y) is f(x, y).
template <typename F>
void writeRgb(const fs::path& p, int w, int h, const F& f) {
    std::vector<float> v;
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            for (int c = 0; c < 3; ++c) {
                v.push_back(f(x, y, c));
            }
        }
    }
    auto out = OIIO::ImageOutput::create(p.string());
    REQUIRE(out);
    REQUIRE(out->open(p.string(), OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::FLOAT)));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, v.data()));
    REQUIRE(out->close());
}

} // namespace

TEST_CASE("cli diff: identical images pass with status 0", "[cli][diff]") {
    const fs::path d = tempDir("diff-same");
    const Run r = run("diff " + kGolden + " " + kGolden + " --fail 0", d);
    CHECK(r.status == 0);
    CHECK_THAT(r.out, EndsWith("PASS\n"));
    CHECK(r.err.empty());
}

TEST_CASE("cli diff: unreadable input, size and channel mismatch exit 2", "[cli][diff]") {
    const fs::path d = tempDir("diff-bad");
    const Run missing = run("diff " + kGolden + " " + (d / "none.exr").string(), d);
    CHECK(missing.status == 2);
    CHECK(missing.err ==
          "sandref: error: " + (d / "none.exr").string() + ": No such file or directory\n");
    writeRgb(d / "small.exr", 8, 8, [](int, int, int) { return 0.5f; });
    const Run size = run("diff " + kGolden + " " + (d / "small.exr").string(), d);
    CHECK(size.status == 2);
    CHECK(lines(size.err) == 1);
    CHECK_THAT(size.err, Contains("small.exr: is 8x8 but the reference"));
    writeRgb(d / "rgb.exr", 192, 108, [](int, int, int) { return 0.5f; });
    const Run chan = run("diff " + kGolden + " " + (d / "rgb.exr").string(), d);
    CHECK(chan.status == 2);
    CHECK(lines(chan.err) == 1);
    CHECK_THAT(chan.err, Contains("rgb.exr: has no channel 'A'"));
    const Run layer = run("diff " + kGolden + " " + kGolden + " --layers nosuch", d);
    CHECK(layer.status == 2);
    CHECK_THAT(layer.err, Contains("has no layer 'nosuch'"));
    const Run usage = run("diff " + kGolden, d);
    CHECK(usage.status == 2);
}

TEST_CASE("cli diff: NaN in the test image fails with status 1", "[cli][diff]") {
    const fs::path d = tempDir("diff-nan");
    writeRgb(d / "a.exr", 16, 8, [](int, int, int) { return 0.25f; });
    writeRgb(d / "b.exr", 16, 8, [](int x, int y, int c) {
        return x == 3 && y == 2 && c == 1 ? std::numeric_limits<float>::quiet_NaN() : 0.25f;
    });
    const Run r = run("diff " + (d / "a.exr").string() + " " + (d / "b.exr").string() +
                          " --fail 1 --hardfail 1",
                      d);
    CHECK(r.status == 1);
    CHECK_THAT(r.out, Contains("1 NaN and 0 Inf values in the test"));
    CHECK_THAT(r.out, EndsWith("FAIL\n"));
}

TEST_CASE("cli diff: a one-pixel edge shift needs --shift 1", "[cli][diff]") {
    const fs::path d = tempDir("diff-shift");
    const std::string pair = kData + "edge_ref.png " + kData + "edge_test.png --fail 0.01";
    CHECK(run("diff " + pair, d).status == 1);
    CHECK(run("diff " + pair + " --shift 1", d).status == 0);
    CHECK(run("diff " + pair + " --shift 1 --flip-mean 0.05", d).status == 1); // FLIP 0.0517
    CHECK(run("diff " + pair + " --shift 1 --flip-mean 0.06", d).status == 0);
}

TEST_CASE("cli diff: outputs are written on a failure, and nothing on an input error",
          "[cli][diff]") {
    const fs::path d = tempDir("diff-out");
    const std::string outs = " --heatmap " + (d / "h.png").string() + " --flip-map " +
                             (d / "f.png").string() + " --diff-exr " + (d / "d.exr").string() +
                             " --json " + (d / "r.json").string();
    const Run r = run("diff " + kData + "crop_ref.png " + kData + "crop_test.png" + outs, d);
    CHECK(r.status == 1);
    CHECK(listFolder(d) == std::vector<std::string>{"d.exr", "f.png", "h.png", "r.json"});
    const std::string json = slurp(d / "r.json");
    CHECK_THAT(json, Contains("\"status\": \"FAIL\""));
    CHECK_THAT(json, Contains("\"weightedMedian\""));
    auto in = OIIO::ImageInput::open((d / "h.png").string());
    REQUIRE(in);
    CHECK(in->spec().width == 128);
    CHECK(in->spec().height == 96 + 2 + 8); // the image, a gap and the colour bar
    in.reset();

    const fs::path e = tempDir("diff-out-bad");
    std::ofstream(e / "r.json") << "old";
    const Run bad = run("diff " + kData + "crop_ref.png " + kData + "edge_test.png --json " +
                            (e / "r.json").string() + " --heatmap " + (e / "h.png").string(),
                        e);
    CHECK(bad.status == 2);
    CHECK(slurp(e / "r.json") == "old");
    CHECK(listFolder(e) == std::vector<std::string>{"r.json"});
}
