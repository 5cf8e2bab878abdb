// `sandref diff --profile`, regions, --worst, --mask and encodings: exit statuses and the JSON
// report's fields on sandref's own 160x90 renders.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "support/cli.h"

namespace fs = std::filesystem;
using namespace sandref::test;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

const std::string kDunes = kSource + "/scenes/dunes.json";

// Renders dunes at 160x90 into `dir`/`name` (.exr, and the PNG beside it).
void render(const fs::path& dir, const std::string& name, const std::string& extra = "") {
    const Run r = run("render " + kDunes + " --width 160 --height 90 -q -o " +
                          (dir / name).string() + " " + extra,
                      dir);
    REQUIRE(r.status == 0);
}

nlohmann::json readJson(const fs::path& p) {
    return nlohmann::json::parse(slurp(p));
}

const nlohmann::json& layerOf(const nlohmann::json& j, const std::string& name) {
    for (const auto& l : j.at("layers")) {
        if (l.at("name") == name) {
            return l;
        }
    }
    FAIL("no layer " << name);
    return j;
}

// Adds `delta` codes to channel 0 of pixel (x, y) of an 8-bit PNG, written to `out`.
void bumpPng(const fs::path& in, const fs::path& out, int x, int y, int delta) {
    auto ii = OIIO::ImageInput::open(in.string());
    REQUIRE(ii);
    const OIIO::ImageSpec spec = ii->spec();
    std::vector<unsigned char> px(spec.image_bytes());
    REQUIRE(ii->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, px.data()));
    ii->close();
    auto& v = px[(static_cast<std::size_t>(y) * static_cast<std::size_t>(spec.width) +
                  static_cast<std::size_t>(x)) *
                 static_cast<std::size_t>(spec.nchannels)];
    v = static_cast<unsigned char>(v + delta);
    auto o = OIIO::ImageOutput::create(out.string());
    REQUIRE(o);
    REQUIRE(o->open(out.string(), spec));
    REQUIRE(o->write_image(OIIO::TypeDesc::UINT8, px.data()));
    REQUIRE(o->close());
}

} // namespace

TEST_CASE("cli diff --profile: an unknown name exits 2 with the valid names, no output",
          "[cli][diff][profile]") {
    const fs::path d = tempDir("diff-profile-bad");
    render(d, "ref.exr");
    const std::string ref = (d / "ref.exr").string();
    const Run r =
        run("diff " + ref + " " + ref + " --profile fulll --json " + (d / "r.json").string(), d);
    CHECK(r.status == 2);
    CHECK(r.err == "sandref: error: --profile fulll: unknown profile (valid names: filtered, "
                   "full, replay, screenshot)\n");
    CHECK(!fs::exists(d / "r.json"));
    std::ofstream(d / "bad.json") << R"({"description": "x", "default": {"row": "none"}})";
    const Run bad = run("diff " + ref + " " + ref + " --profile " + (d / "bad.json").string(), d);
    CHECK(bad.status == 2);
    CHECK(lines(bad.err) == 1);
    CHECK_THAT(bad.err, Contains("bad.json: default.row: unknown row 'none'"));
}

TEST_CASE("cli diff --profile full: the rule decides, named in the text and the JSON; regions "
          "and worst pixels",
          "[cli][diff][profile]") {
    const fs::path d = tempDir("diff-profile-full");
    render(d, "ref.exr");
    render(d, "rim.exr", "--set materials.sand.rim.power=5.5");
    const std::string ref = (d / "ref.exr").string(), rim = (d / "rim.exr").string();
    const Run same =
        run("diff " + ref + " " + ref + " --profile full --json " + (d / "same.json").string(), d);
    CHECK(same.status == 0);
    CHECK_THAT(same.out, StartsWith("profile full: covered pixels (reference A = 1)"));
    const nlohmann::json s = readJson(d / "same.json");
    CHECK(s.at("version") == 2);
    CHECK(s.at("profile") == "full");
    CHECK_THAT(s.at("rule").get<std::string>(),
               Contains("beauty loose where sandMask >= 0.5 (a glint lobe)"));
    CHECK(s.at("coverageDiffers") == 0);
    const std::size_t covered = s.at("covered").get<std::size_t>();
    CHECK(covered > 0);
    CHECK(covered < 160u * 90u); // the sky is not judged
    const auto& beauty = layerOf(s, "beauty");
    CHECK(beauty.at("channels") == nlohmann::json::array({"R", "G", "B"})); // A: coverage
    CHECK(beauty.at("values") == 3 * covered);
    CHECK(beauty.at("thresholds").at("rule") == "row");
    CHECK(beauty.at("thresholds").at("where").at("channel") == "sandMask");
    CHECK(layerOf(s, "glint").at("thresholds").at("fail") == 1e-4);
    CHECK(layerOf(s, "rim").at("thresholds").at("fail") == 1e-5);
    CHECK(beauty.at("regions").is_null());
    // Identical: every |d| is 0, so the worst pixels are the first ten judged in row order.
    REQUIRE(s.at("worst").size() == 10);
    CHECK(s.at("worst")[0].at("error") == 0.0);

    const Run bug = run("diff " + ref + " " + rim + " --profile full --worst 3 --json " +
                            (d / "rim.json").string(),
                        d);
    CHECK(bug.status == 1);
    // The text leads with the largest region of each failing layer.
    CHECK_THAT(bug.out, Contains("\nbeauty: largest region "));
    CHECK_THAT(bug.out, Contains("\nrim: largest region "));
    CHECK_THAT(bug.out, Contains("fail: rim: "));
    const nlohmann::json b = readJson(d / "rim.json");
    CHECK(b.at("status") == "FAIL");
    const auto& r = layerOf(b, "rim");
    CHECK(r.at("status") == "FAIL");
    CHECK(r.at("failedFraction").get<double>() > 0.5);
    const auto& reg = r.at("regions");
    const std::size_t failing = reg.at("failingPixels").get<std::size_t>();
    CHECK(failing > covered / 2);
    CHECK(reg.at("isolated").get<std::size_t>() + reg.at("inAreas").get<std::size_t>() == failing);
    CHECK(reg.at("largest") == reg.at("top")[0].at("pixels"));
    CHECK(reg.at("largest").get<std::size_t>() > failing / 2); // one area: a term bug
    CHECK(reg.at("top")[0].at("box").size() == 4);
    // The region's typical pixel lies in its box, fails, and carries its probe line; the text
    // prints it under the region.
    const auto& top = reg.at("top")[0];
    const auto& typ = top.at("typical");
    const int tx = typ.at("x").get<int>(), ty = typ.at("y").get<int>();
    CHECK(tx >= top.at("box")[0].get<int>());
    CHECK(tx <= top.at("box")[2].get<int>());
    CHECK(ty >= top.at("box")[1].get<int>());
    CHECK(ty <= top.at("box")[3].get<int>());
    CHECK(std::fabs(typ.at("test").get<double>() - typ.at("ref").get<double>()) >
          1e-5 + 1e-4 * std::fabs(typ.at("ref").get<double>()));
    CHECK(typ.at("error").get<double>() <= top.at("worst").at("error").get<double>());
    const std::string typProbe = "sandref probe --like " + ref + " " + std::to_string(tx) + " " +
                                 std::to_string(ty) + " --test " + rim;
    CHECK(top.at("probe") == typProbe);
    CHECK_THAT(bug.out, Contains(": " + typProbe + "\n"));
    CHECK(layerOf(b, "diffuse").at("status") == "PASS");
    REQUIRE(b.at("worst").size() == 3);
    const auto& w = b.at("worst")[0];
    CHECK(w.at("values").contains("rim.R"));
    CHECK(w.at("values").contains("diffuse.G"));
    CHECK(w.at("probe") == "sandref probe --like " + ref + " " +
                               std::to_string(w.at("x").get<int>()) + " " +
                               std::to_string(w.at("y").get<int>()) + " --test " + rim);
    // Precedence: a tolerance file's default and the options come after the profile.
    std::ofstream(d / "loose.json") << R"({"default": {"failpercent": 100, "inrow-mean": 1}})";
    CHECK(run("diff " + ref + " " + rim + " --profile full --tolerances " +
                  (d / "loose.json").string(),
              d)
              .status == 0);
    const Run all = run("diff " + ref + " " + rim + " --profile full --failpercent 100 -q", d);
    CHECK(all.status == 1); // beauty's mean over the values within the row still fails
    CHECK(all.err == "sandref: warning: --failpercent 100 lets every value fail\n");
}

TEST_CASE("cli diff: --fail without --failpercent on a full frame warns when it fails",
          "[cli][diff][profile]") {
    const fs::path d = tempDir("diff-warn");
    render(d, "ref.exr");
    render(d, "rim.exr", "--set materials.sand.rim.power=5.5");
    const std::string ref = (d / "ref.exr").string(), rim = (d / "rim.exr").string();
    const Run pass = run("diff " + ref + " " + ref + " --fail 1e-5 -q", d);
    CHECK(pass.status == 0);
    CHECK(pass.err.empty());
    const Run fail = run("diff " + ref + " " + rim + " --fail 1e-5 -q", d);
    CHECK(fail.status == 1);
    CHECK(lines(fail.err) == 1);
    CHECK_THAT(fail.err, StartsWith("sandref: warning: --fail/--failrelative without "
                                    "--failpercent on a full frame"));
    CHECK(run("diff " + ref + " " + rim + " --fail 1e-5 --failpercent 50 -q", d).err.empty());
}

TEST_CASE("cli diff --mask: only the mask's nonzero pixels are judged", "[cli][diff][profile]") {
    const fs::path d = tempDir("diff-mask");
    render(d, "ref.exr");
    render(d, "rim.exr", "--set materials.sand.rim.power=5.5");
    // A one-channel mask that judges only the sky row 0 (no rim there).
    std::vector<float> m(160 * 90, 0.0f);
    for (int x = 0; x < 160; ++x) {
        m[static_cast<std::size_t>(x)] = 1.0f;
    }
    auto o = OIIO::ImageOutput::create((d / "mask.exr").string());
    REQUIRE(o);
    REQUIRE(o->open((d / "mask.exr").string(), OIIO::ImageSpec(160, 90, 1, OIIO::TypeDesc::FLOAT)));
    REQUIRE(o->write_image(OIIO::TypeDesc::FLOAT, m.data()));
    REQUIRE(o->close());
    const std::string pair = (d / "ref.exr").string() + " " + (d / "rim.exr").string();
    CHECK(run("diff " + pair + " --layers rim --fail 0", d).status == 1);
    const Run masked = run("diff " + pair + " --layers rim --fail 0 --json " +
                               (d / "m.json").string() + " --mask " + (d / "mask.exr").string(),
                           d);
    CHECK(masked.status == 0);
    const nlohmann::json j = readJson(d / "m.json");
    CHECK(j.at("covered") == 160);
    CHECK(layerOf(j, "rim").at("values") == 3 * 160);
    const Run rgb = run("diff " + pair + " --mask " + (d / "ref.png").string(), d);
    CHECK(rgb.status == 2);
    CHECK_THAT(rgb.err, Contains("ref.png: a mask has one channel or a channel A"));
}

TEST_CASE("cli diff: an 8-bit PNG against an EXR compares codes with the encoded compose.*",
          "[cli][diff][encoding]") {
    const fs::path d = tempDir("diff-encoding");
    render(d, "ref.exr");
    const std::string exr = (d / "ref.exr").string(), png = (d / "ref.png").string();
    // sandref's own PNG against its own EXR: no difference at all.
    const Run same =
        run("diff " + exr + " " + png + " --fail 0 --json " + (d / "same.json").string(), d);
    CHECK(same.status == 0);
    const nlohmann::json j = readJson(d / "same.json");
    REQUIRE(j.at("layers").size() == 1);
    const auto& c = layerOf(j, "compose");
    CHECK(c.at("testChannels") == nlohmann::json::array({"R", "G", "B"}));
    CHECK(c.at("values") == 3 * 160 * 90);
    CHECK(c.at("failed") == 0);
    CHECK(c.at("max").at("error") == 0.0);
    CHECK(c.at("flip").at("mode") == "ldr");
    CHECK(c.at("flip").at("max") == 0.0);
    // One code off at one pixel: idiff's default fails it, the screenshot profile allows one
    // code, not two.
    bumpPng(png, d / "one.png", 40, 60, 1);
    bumpPng(png, d / "two.png", 40, 60, 2);
    const std::string one = (d / "one.png").string(), two = (d / "two.png").string();
    CHECK(run("diff " + exr + " " + one, d).status == 1);
    CHECK(run("diff " + exr + " " + one + " --profile screenshot", d).status == 0);
    const Run off2 = run("diff " + exr + " " + two + " --profile screenshot", d);
    CHECK(off2.status == 1);
    CHECK_THAT(off2.out, Contains("compose: largest region 1 px, box (40,60)-(40,60)"));
    // PNG against PNG: codes against codes, as before.
    CHECK(run("diff " + png + " " + one + " --profile screenshot", d).status == 0);
    // A linear declaration changes the comparison: the EXR is then encoded linearly.
    CHECK(run("diff " + exr + " " + png + " --test-encoding linear --fail 0", d).status == 1);
    const Run floatEnc = run("diff " + exr + " " + exr + " --test-encoding srgb", d);
    CHECK(floatEnc.status == 2);
    CHECK_THAT(floatEnc.err, Contains("--test-encoding: a float image is linear"));
    // A reference without display values is refused, with the reason.
    const Run noCompose =
        run("render " + kDunes + " --width 160 --height 90 -q -o " + (d / "plain.exr").string() +
                " --set render.outputs=[\\\"beauty\\\"]",
            d);
    REQUIRE(noCompose.status == 0);
    const Run refused = run("diff " + (d / "plain.exr").string() + " " + png, d);
    CHECK(refused.status == 2);
    CHECK(lines(refused.err) == 1);
    CHECK_THAT(refused.err, Contains("plain.exr: has no display values compose.R/G/B"));
}
