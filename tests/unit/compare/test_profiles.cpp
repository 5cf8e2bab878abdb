// Regions of failing pixels, the row rule, profiles (parsing, switches, bad files) and the
// encoding an image file declares, on constructed images with exact expectations.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <tbb/global_control.h>

#include "sandref/compare/compare.h"
#include "sandref/compare/profile.h"
#include "sandref/core/error.h"
#include "sandref/image/image_files.h"

#include "support/images.h"

using namespace sandref;
using namespace sandref::compare;
using Catch::Matchers::Contains;

namespace {

const std::string kProfiles = std::string(SANDREF_SOURCE_DIR) + "/profiles/";

Image flat(int w, int h, std::vector<std::string> channels, float value, const char* file = "img") {
    return test::flatImage(w, h, std::move(channels), value, file);
}

float& at(Image& img, int x, int y, int c) {
    return test::valueAt(img, x, y, c);
}

// A mask from rows of '#' (fails) and '.'.
std::vector<std::uint8_t> mask(const std::vector<std::string>& rows) {
    std::vector<std::uint8_t> m;
    for (const std::string& r : rows) {
        for (const char c : r) {
            m.push_back(c == '#' ? 1 : 0);
        }
    }
    return m;
}

std::filesystem::path writeFile(const std::string& name, const std::string& text) {
    const auto dir = std::filesystem::temp_directory_path() / "sandref-test-profiles";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / name) << text;
    return dir / name;
}

} // namespace

TEST_CASE("regions: 8-connected components with exact counts, boxes and worst pixels",
          "[compare][regions]") {
    // 9x5. Region A: 6 pixels in a U (its arms join on row 2); B: 2 pixels in a row; C (8,0)
    // and D (3,4): isolated pixels.
    const std::vector<std::uint8_t> img =
        mask({"#.......#", "#.#......", "###..##..", ".........", "...#....."});
    std::vector<float> err(img.size(), 0.0f);
    err[2 * 9 + 1] = 3.0f; // A's worst at (1,2)
    err[0] = 3.0f;         // a tie at (0,0) comes first in row order: A's worst is (0,0)
    err[2 * 9 + 6] = 2.0f; // B's worst at (6,2)
    const RegionSummary r = findRegions(img, 9, 5, err, 10);
    CHECK(r.failingPixels == 10);
    CHECK(r.regions == 4);
    CHECK(r.isolated == 2);
    CHECK(r.inAreas == 8);
    CHECK(r.largest == 6);
    REQUIRE(r.top.size() == 4);
    CHECK(r.top[0].pixels == 6);
    CHECK(r.top[0].x0 == 0);
    CHECK(r.top[0].y0 == 0);
    CHECK(r.top[0].x1 == 2);
    CHECK(r.top[0].y1 == 2);
    CHECK(r.top[0].worst.x == 0);
    CHECK(r.top[0].worst.y == 0);
    CHECK(r.top[0].worst.error == 3.0);
    // The typical pixel: the lower median of (|d|, row order) over A's six pixels, four of them
    // at 0: the third, (0,2).
    CHECK(r.top[0].typical.x == 0);
    CHECK(r.top[0].typical.y == 2);
    CHECK(r.top[0].typical.error == 0.0);
    CHECK(r.top[1].pixels == 2);
    CHECK(r.top[1].x0 == 5);
    CHECK(r.top[1].x1 == 6);
    CHECK(r.top[1].worst.x == 6);
    CHECK(r.top[1].typical.x == 5); // (5,2) at 0 below (6,2) at 2
    CHECK(r.top[1].typical.y == 2);
    // Equal sizes: in row order of their first pixel, (8,0) before (3,4).
    CHECK(r.top[2].x0 == 8);
    CHECK(r.top[2].y0 == 0);
    CHECK(r.top[3].x0 == 3);
    CHECK(r.top[3].y0 == 4);
    // Only the largest two when asked for two.
    CHECK(findRegions(img, 9, 5, err, 2).top.size() == 2);
}

TEST_CASE("regions: a U joins at its bottom and diagonal chains are one region",
          "[compare][regions]") {
    // The U's arms get two provisional labels that union-find merges on the bottom row; the
    // diagonal chain on the right touches only by corners.
    const std::vector<std::uint8_t> img =
        mask({"#.#..#...", "#.#...#..", "###....#.", "........#"});
    const std::vector<float> err(img.size(), 1.0f);
    const RegionSummary r = findRegions(img, 9, 4, err, 10);
    CHECK(r.regions == 2);
    CHECK(r.isolated == 0);
    REQUIRE(r.top.size() == 2);
    CHECK(r.top[0].pixels == 7);
    CHECK(r.top[1].pixels == 4);
    CHECK(r.top[1].x0 == 5);
    CHECK(r.top[1].y0 == 0);
    CHECK(r.top[1].x1 == 8);
    CHECK(r.top[1].y1 == 3);
}

TEST_CASE("regions: compareImages groups failing values per layer, whatever the threads",
          "[compare][regions]") {
    // 40x30, layers beauty (R, G, B) and Z. A 6x4 block fails in G only (the pixel fails when
    // any of its values fails), plus three isolated texel flips in Z.
    Image ref = flat(40, 30, {"R", "G", "B", "Z"}, 0.5f, "ref.exr");
    Image test = ref;
    test.file = "test.exr";
    for (int y = 10; y < 14; ++y) {
        for (int x = 20; x < 26; ++x) {
            at(test, x, y, 1) = 0.6f;
        }
    }
    at(test, 22, 12, 1) = 0.9f; // the block's worst
    at(test, 1, 1, 3) = 7.0f;
    at(test, 30, 5, 3) = 0.25f;
    at(test, 39, 29, 3) = 0.75f;
    CompareOptions opt;
    opt.flip.mode = FlipMode::Off;
    opt.worst = 3;
    const Report many = compareImages(ref, test, opt);
    Report one;
    {
        tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
        one = compareImages(ref, test, opt);
    }
    for (const Report* r : std::vector<const Report*>{&many, &one}) {
        REQUIRE(r->layers.size() == 2);
        const LayerStats& b = r->layers[0];
        REQUIRE(b.regions);
        CHECK(b.regions->regions == 1);
        CHECK(b.regions->failingPixels == 24);
        CHECK(b.regions->inAreas == 24);
        CHECK(b.regions->isolated == 0);
        const Region& g = b.regions->top.at(0);
        CHECK(g.x0 == 20);
        CHECK(g.y0 == 10);
        CHECK(g.x1 == 25);
        CHECK(g.y1 == 13);
        CHECK(g.worst.x == 22);
        CHECK(g.worst.y == 12);
        CHECK(g.worst.channel == "G");
        CHECK(g.worst.test == 0.9f);
        const LayerStats& z = r->layers[1];
        REQUIRE(z.regions);
        CHECK(z.regions->regions == 3);
        CHECK(z.regions->isolated == 3);
        CHECK(z.regions->inAreas == 0);
        // The worst pixels: (1,1) Z 6.5, (22,12) G 0.4, then (39,29) and (30,5) tie at 0.25:
        // row order keeps (30,5).
        REQUIRE(r->worst.size() == 3);
        CHECK(r->worst[0].x == 1);
        CHECK(r->worst[0].channel == "Z");
        CHECK(r->worst[0].layer == "Z");
        CHECK(r->worst[1].x == 22);
        CHECK(r->worst[1].layer == "beauty");
        CHECK(r->worst[2].x == 30);
        CHECK(r->worst[2].y == 5);
        REQUIRE(r->worst[0].values.size() == 4);
        CHECK(r->worst[0].values[3].test == 7.0f);
        CHECK(r->worst[0].probe == "sandref probe --like ref.exr 1 1 --test test.exr");
    }
}

TEST_CASE("row rule: |d| <= abs + rel |ref| passes, and the mean over the passing values",
          "[compare][profile]") {
    // ref 1: the row 1e-5 + 1e-4 allows 1.1e-4. idiff's rule with the same numbers allows
    // max(1e-5, 1e-4) only.
    Image ref = flat(4, 1, {"Z"}, 1.0f, "ref.exr");
    Image test = ref;
    at(test, 0, 0, 0) = 1.0f + 1.05e-4f; // passes the row, fails idiff's rule
    at(test, 1, 0, 0) = 1.0f + 2e-4f;    // fails both
    CompareOptions opt;
    opt.flip.mode = FlipMode::Off;
    ThresholdPatch p;
    p.fail = 1e-5;
    p.failrelative = 1e-4;
    p.failpercent = 25;
    p.warn = p.fail;
    p.warnrelative = p.failrelative;
    p.warnpercent = p.failpercent;
    opt.patches.emplace_back("", p);
    const Report idiff = compareImages(ref, test, opt);
    CHECK(idiff.layers[0].failed == 2);
    CHECK(idiff.status == Status::Fail);
    p.rule = ValueRule::Row;
    opt.patches.emplace_back("", p);
    const Report row = compareImages(ref, test, opt);
    CHECK(row.layers[0].failed == 1);
    CHECK(row.layers[0].within == 3);
    CHECK(row.layers[0].meanAbsWithin ==
          Approx(static_cast<double>((1.0f + 1.05e-4f) - 1.0f) / 3.0).epsilon(1e-12));
    CHECK(row.status == Status::Pass); // 1 of 4 = 25 %: exactly the budget passes
    // The mean over the passing values must stay below inrow-mean.
    ThresholdPatch m;
    m.inrowMean = 3e-5;
    opt.patches.emplace_back("", m);
    const Report mean = compareImages(ref, test, opt);
    CHECK(mean.status == Status::Fail);
    CHECK_THAT(mean.layers[0].reasons.at(0), Contains("not below inrow-mean 3e-05"));
}

TEST_CASE("profiles: the shipped profiles parse and encode the rows", "[compare][profile]") {
    for (const char* name : {"replay", "full", "filtered", "screenshot"}) {
        INFO(name);
        const Profile p = readProfile(kProfiles + name + ".json");
        CHECK(p.name == name);
        CHECK(!p.description.empty());
    }
    CHECK(profileNames(kProfiles) ==
          std::vector<std::string>{"filtered", "full", "replay", "screenshot"});
    const Profile full = readProfile(kProfiles + "full.json");
    CHECK(full.coverage);
    REQUIRE(full.coverageDiffers);
    CHECK(*full.coverageDiffers == 0);
    Thresholds strict;
    full.thresholds.defaults.applyTo(strict);
    CHECK(strict.rule == ValueRule::Row);
    CHECK(strict.fail == 1e-5);
    CHECK(strict.failrelative == 1e-4);
    CHECK(strict.failpercent == 1);
    REQUIRE(strict.inrowMean);
    CHECK(*strict.inrowMean == 1e-4);
    Thresholds glint = strict;
    full.thresholds.layers.at("glint").applyTo(glint);
    CHECK(glint.fail == 1e-4);
    CHECK(glint.failrelative == 2e-3);
}

TEST_CASE("profiles: switches read the reference's layers and scene", "[compare][profile]") {
    const Profile full = readProfile(kProfiles + "full.json");
    // A reference with glint and a sandMask, a sun only, ocean exponent 32.
    Image ref = flat(2, 1,
                     {"R", "G", "B", "A", "sandMask", "glint.R", "glint.G", "glint.B", "ocean.R",
                      "ocean.G", "ocean.B"},
                     1.0f, "ref.exr");
    at(ref, 1, 0, 3) = 0.0f; // pixel 1 is background
    const std::string sun = R"({"lights": [{"type": "directional", "intensity": 1}],
        "materials": {"sand": {"sand": true, "ocean": {"enabled": true, "exponent": 32}}}})";
    ref.settings = sun;
    CompareOptions opt;
    applyProfile(full, ref, opt);
    CHECK(opt.profile == "full");
    CHECK(opt.layers == std::vector<std::string>{"beauty", "ocean", "glint"});
    CHECK(opt.judged == std::vector<std::uint8_t>{1, 0});
    CHECK_THAT(opt.rule, Contains("beauty loose where sandMask >= 0.5"));
    CHECK_THAT(opt.rule, !Contains("every layer loose"));
    const auto resolve = [](const CompareOptions& o, const std::string& layer) {
        Thresholds t = o.thresholds;
        for (const auto& [l, p] : o.patches) {
            if (l.empty() || l == layer) {
                p.applyTo(t);
            }
        }
        return t;
    };
    CHECK(resolve(opt, "ocean").fail == 1e-5);
    REQUIRE(resolve(opt, "beauty").where);
    CHECK(resolve(opt, "beauty").where->fail == 1e-4);
    // A point light turns every layer loose; an ocean exponent of 65 the ocean.
    ref.settings = R"({"lights": [{"type": "point", "intensity": 6}],
        "materials": {"sand": {"sand": true, "ocean": {"enabled": true, "exponent": 65}}}})";
    CompareOptions night;
    applyProfile(full, ref, night);
    CHECK(resolve(night, "ocean").fail == 1e-4);
    CHECK(resolve(night, "diffuse").fail == 1e-4);
    CHECK_THAT(night.rule, Contains("every layer loose"));
    CHECK_THAT(night.rule, Contains("ocean loose"));
    // The options given come after the profile.
    CompareOptions cli;
    ThresholdPatch given;
    given.failpercent = 5;
    cli.patches.emplace_back("", given);
    ref.settings = sun;
    applyProfile(full, ref, cli);
    CHECK(resolve(cli, "glint").failpercent == 5);
    CHECK(resolve(cli, "glint").fail == 1e-4);
    // No scene header: the switches that need it say so.
    ref.settings.clear();
    CompareOptions none;
    CHECK_THROWS_WITH(applyProfile(full, ref, none),
                      Contains("ref.exr: has no sandref:settings header"));
    Image noA = flat(2, 1, {"R", "G", "B"}, 1.0f, "noa.exr");
    noA.settings = sun;
    CompareOptions o2;
    CHECK_THROWS_WITH(applyProfile(full, noA, o2), Contains("noa.exr: has no channel A"));
}

TEST_CASE("profiles: bad profiles name the file and the place", "[compare][profile]") {
    const auto bad = [](const std::string& text) {
        const auto p = writeFile("bad.json", text);
        try {
            (void)readProfile(p.string());
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    CHECK_THAT(bad(R"({"default": {}})"), Contains("bad.json: description: missing"));
    CHECK_THAT(bad(R"({"description": "x", "default": {"row": "strikt"}, "rows": {"strict":
        {"abs": 1e-5, "rel": 1e-4}}})"),
               Contains("bad.json: default.row: unknown row 'strikt' (the file's rows: strict)"));
    CHECK_THAT(bad(R"({"description": "x", "rows": {"a": {"abs": -1, "rel": 0}}})"),
               Contains("bad.json: rows.a: expected"));
    CHECK_THAT(bad(R"({"description": "x", "coverage": "B"})"),
               Contains("bad.json: coverage: expected \"A\" or \"all\""));
    CHECK_THAT(bad(R"({"description": "x", "switches": [{"if": {"moon": true}}]})"),
               Contains("bad.json: switches[0].if: unknown condition 'moon'"));
    CHECK_THAT(bad(R"({"description": "x", "switches": [{"if": {"lobeExponentAbove":
        {"lobe": "rim", "value": 4}}}]})"),
               Contains("lobeExponentAbove.lobe: unknown lobe 'rim'"));
    CHECK_THAT(bad(R"({"description": "x", "default": {"rule": "sum"}})"),
               Contains("bad.json: default.rule: expected \"idiff\" or \"row\""));
    CHECK_THAT(bad(R"({"description": "x", "defaults": {}})"),
               Contains("bad.json: defaults: unknown key"));
    CHECK_THAT(bad(R"({"description": "x", "layers": {"beauty": {"where": {"channel":
        "sandMask"}}}})"),
               Contains("bad.json: layers.beauty.where: expected"));
    CHECK_THAT(bad("{\"description\": \"x\",\n \"flip\": }"),
               Contains("bad.json:2: not valid JSON"));
}

TEST_CASE("encodings: EXR linear, PNG sRGB unless its chunks say otherwise",
          "[compare][encoding]") {
    const auto dir = std::filesystem::temp_directory_path() / "sandref-test-encodings";
    std::filesystem::create_directories(dir);
    const std::uint8_t px[3 * 4] = {0, 64, 128, 255, 1, 2, 3, 4, 5, 6, 7, 8};
    PngImage img;
    img.width = 2;
    img.height = 2;
    img.pixels = px;
    img.srgb = true;
    writePngFile((dir / "srgb.png").string(), "srgb.png", img);
    img.srgb = false;
    writePngFile((dir / "plain.png").string(), "plain.png", img);
    const Image s = readImage((dir / "srgb.png").string());
    CHECK(s.encoded);
    CHECK(s.bits == 8);
    CHECK(s.encoding == "PNG sRGB chunk");
    const Image plain = readImage((dir / "plain.png").string());
    CHECK(plain.encoded);
    CHECK(plain.encoding == "PNG without colour chunks: sRGB");
    const Image lin =
        readImage((dir / "plain.png").string(), EncodingOverride::Linear, "--test-encoding");
    CHECK(!lin.encoded);
    CHECK(lin.encoding == "--test-encoding linear");
    const float v[4] = {0.25f, 0.5f, 1.0f, 2.0f};
    const ExrChannel ch[1] = {{"Y", v, 1}};
    const ExrAttribute attrs[1] = {{"sandref:settings", std::string("{\"lights\": []}")}};
    writeExrFile((dir / "lin.exr").string(), "lin.exr", 2, 2, ch, attrs, 1);
    const Image e = readImage((dir / "lin.exr").string());
    CHECK(!e.encoded);
    CHECK(e.bits == 0);
    CHECK(e.encoding == "EXR: linear");
    CHECK(e.settings == "{\"lights\": []}");
    CHECK_THROWS_WITH(
        readImage((dir / "lin.exr").string(), EncodingOverride::Srgb, "--test-encoding"),
        Contains("lin.exr: --test-encoding: a float image is linear"));
    std::filesystem::remove_all(dir);
}
