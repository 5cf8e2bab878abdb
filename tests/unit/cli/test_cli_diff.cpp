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
    CHECK(listFolder(d) == std::vector<std::string>{"d.exr", "f.colorbar.png", "f.png",
                                                    "h.colorbar.png", "h.png", "r.json"});
    const std::string json = slurp(d / "r.json");
    CHECK_THAT(json, Contains("\"status\": \"FAIL\""));
    CHECK_THAT(json, Contains("\"weightedMedian\""));
    auto in = OIIO::ImageInput::open((d / "h.png").string());
    REQUIRE(in);
    CHECK(in->spec().width == 128);
    CHECK(in->spec().height == 96); // the frame's size: the colour bar is a file of its own
    in.reset();
    in = OIIO::ImageInput::open((d / "h.colorbar.png").string());
    REQUIRE(in);
    CHECK(in->spec().width == 321);
    CHECK(in->spec().height == 48);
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

namespace {

// The PNG text chunk `key` of `file`, "" when it has none.
std::string pngText(const fs::path& file, const std::string& key) {
    auto in = OIIO::ImageInput::open(file.string());
    REQUIRE(in);
    return in->spec().get_string_attribute(key);
}

} // namespace

TEST_CASE("cli diff: --heatmap-dir writes a map, a signed map and their colour bars per layer",
          "[cli][diff]") {
    const fs::path d = tempDir("diff-heatmap-dir");
    writeRgb(d / "a.exr", 16, 8, [](int, int, int) { return 0.25f; });
    writeRgb(d / "b.exr", 16, 8,
             [](int x, int, int c) { return c == 0 ? 0.25f + 0.01f * x : 0.25f; });
    const fs::path maps = d / "maps"; // created by the run
    const Run r = run("diff " + (d / "a.exr").string() + " " + (d / "b.exr").string() +
                          " --heatmap-dir " + maps.string() + " --heatmap-max 0.2",
                      d);
    CHECK(r.status == 1);
    CHECK(listFolder(maps) == std::vector<std::string>{"beauty.colorbar.png", "beauty.png",
                                                       "beauty.signed.colorbar.png",
                                                       "beauty.signed.png"});
    CHECK(pngText(maps / "beauty.png", "sandref:scaleMax") == "0.2");
    CHECK(pngText(maps / "beauty.signed.png", "sandref:scaleFrom") == "given (--heatmap-max)");
    auto in = OIIO::ImageInput::open((maps / "beauty.signed.png").string());
    REQUIRE(in);
    CHECK(in->spec().width == 16);
    CHECK(in->spec().height == 8);
    std::vector<unsigned char> px(16 * 8 * 3);
    REQUIRE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data()));
    // x = 0 has no difference: the diverging map's white; test > ref elsewhere: red above blue.
    CHECK((px[0] == 255 && px[1] == 255 && px[2] == 255));
    CHECK(px[15 * 3] > px[15 * 3 + 2]);
}

TEST_CASE("cli diff: --html and --junit are written on a failure, refused over an input",
          "[cli][diff]") {
    const fs::path d = tempDir("diff-html");
    const std::string pair = kData + "crop_ref.png " + kData + "crop_test.png";
    const Run r = run("diff " + pair + " --html " + (d / "r.html").string() + " --junit " +
                          (d / "j.xml").string(),
                      d);
    CHECK(r.status == 1);
    CHECK(listFolder(d) == std::vector<std::string>{"j.xml", "r.html"});
    const std::string html = slurp(d / "r.html");
    CHECK_THAT(html, Contains("<title>sandref diff: FAIL"));
    CHECK(html.find("http") == std::string::npos);
    const std::string xml = slurp(d / "j.xml");
    CHECK_THAT(xml, Contains("<testcase classname=\"sandref diff\" name=\"beauty\">"));
    CHECK_THAT(xml, Contains("<failure message=\""));

    // Bad input: nothing written, nothing touched, status 2 and one line naming the problem.
    const fs::path e = tempDir("diff-html-bad");
    std::ofstream(e / "old.html") << "old";
    const Run wrongExt = run("diff " + pair + " --html " + (e / "r.htm").string(), e);
    CHECK(wrongExt.status == 2);
    CHECK_THAT(wrongExt.err, Contains("r.htm: the HTML report (--html) must be a .html file"));
    const fs::path copy = e / "in.xml";
    std::ofstream(copy) << "not an image";
    const Run overIn =
        run("diff " + copy.string() + " " + kData + "crop_test.png --junit " + copy.string(), e);
    CHECK(overIn.status == 2);
    CHECK_THAT(overIn.err, Contains("in.xml: names the input"));
    CHECK(slurp(copy) == "not an image");
    const Run unreadable = run("diff " + kData + "crop_ref.png " + (e / "none.png").string() +
                                   " --html " + (e / "old.html").string() + " --heatmap-dir " +
                                   (e / "maps").string() + " --junit " + (e / "j.xml").string(),
                               e);
    CHECK(unreadable.status == 2);
    CHECK(lines(unreadable.err) == 1);
    CHECK(slurp(e / "old.html") == "old");
    CHECK(listFolder(e) == std::vector<std::string>{"in.xml", "old.html"}); // no maps/ either
    std::ofstream(e / "file") << "x";
    const Run dirIsFile = run("diff " + pair + " --heatmap-dir " + (e / "file").string(), e);
    CHECK(dirIsFile.status == 2);
    CHECK_THAT(dirIsFile.err, Contains("file: --heatmap-dir names a file, not a folder"));
}
