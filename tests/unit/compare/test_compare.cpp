// The compare library: metrics, idiff's pass rule and its boundaries, channel matching, shift
// tolerance and determinism, on constructed images with exact expectations.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <tbb/global_control.h>

#include "sandref/compare/compare.h"
#include "sandref/core/error.h"

#include "support/images.h"

using namespace sandref;
using namespace sandref::compare;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;

namespace {

// A w x h image whose channels all hold `value`.
Image flat(int w, int h, std::vector<std::string> channels, float value, const char* file = "img") {
    return test::flatImage(w, h, std::move(channels), value, file);
}

float& at(Image& img, int x, int y, int c) {
    return test::valueAt(img, x, y, c);
}

CompareOptions noFlip() {
    CompareOptions o;
    o.flip.mode = FlipMode::Off;
    return o;
}

const LayerStats& layer(const Report& r, const std::string& name) {
    for (const LayerStats& l : r.layers) {
        if (l.name == name) {
            return l;
        }
    }
    FAIL("no layer " << name);
    return r.layers.front();
}

} // namespace

TEST_CASE("compare: layer names of sandref's channels", "[compare]") {
    CHECK(layerOf("R") == "beauty");
    CHECK(layerOf("A") == "beauty");
    CHECK(layerOf("Z") == "Z");
    CHECK(layerOf("roughness") == "roughness");
    CHECK(layerOf("N.X") == "N");
    CHECK(layerOf("diffuse.G") == "diffuse");
    CHECK(layerOf("uv.V") == "uv");
    CHECK(layerOf("a.b.R") == "a.b");
}

TEST_CASE("compare: identical images give zero for every metric", "[compare]") {
    Image a = flat(24, 16, {"R", "G", "B", "A", "Z", "diffuse.R", "diffuse.G", "diffuse.B"}, 0.0f);
    for (std::size_t i = 0; i < a.values.size(); ++i) {
        a.values[i] = static_cast<float>(i % 97) / 50.0f; // HDR values up to 1.92
    }
    const Image b = a;
    CompareOptions o;
    o.thresholds.fail = 0.0; // the strictest rule: any difference fails
    const Report r = compareImages(a, b, o);
    CHECK(r.status == Status::Pass);
    REQUIRE(r.layers.size() == 3);
    for (const LayerStats& l : r.layers) {
        CHECK(l.meanAbs == 0.0);
        CHECK(l.rmse == 0.0);
        CHECK(l.max.error == 0.0);
        CHECK(l.failed == 0);
        CHECK(l.nanRef + l.nanTest + l.infRef + l.infTest == 0);
    }
    const LayerStats& beauty = layer(r, "beauty");
    REQUIRE(beauty.flip);
    CHECK(beauty.flip->hdr);
    CHECK(beauty.flip->pooled.mean == 0.0);
    CHECK(beauty.flip->pooled.max == 0.0f);
    CHECK(beauty.flip->pooled.weightedMedian == 0.0f);
    REQUIRE(beauty.psnr);
    CHECK(std::isinf(*beauty.psnr));
    CHECK(r.overall.values == 24 * 16 * 8);
    CHECK(r.overall.meanAbs == 0.0);
}

TEST_CASE("compare: mean, RMSE, max and PSNR of a known difference", "[compare]") {
    Image a = flat(10, 10, {"R", "G", "B"}, 0.25f, "ref.exr");
    Image b = a;
    b.file = "test.exr";
    at(b, 3, 7, 1) = 0.75f; // one value off by 0.5 out of 300
    const Report r = compareImages(a, b, noFlip());
    const LayerStats& l = layer(r, "beauty");
    CHECK(l.values == 300);
    CHECK(l.failed == 1);
    CHECK(l.meanAbs == 0.5 / 300.0);
    CHECK(l.rmse == std::sqrt(0.25 / 300.0));
    CHECK(l.max.error == 0.5);
    CHECK(l.max.x == 3);
    CHECK(l.max.y == 7);
    CHECK(l.max.channel == "G");
    CHECK(l.max.ref == 0.25f);
    CHECK(l.max.test == 0.75f);
    // PSNR on the clamped, sRGB-encoded values: one squared difference among 300.
    const auto enc = [](double x) { return 1.055 * std::pow(x, 1.0 / 2.4) - 0.055; };
    const double e = enc(0.75) - enc(0.25);
    REQUIRE(l.psnr);
    CHECK_THAT(*l.psnr, WithinAbs(10.0 * std::log10(300.0 / (e * e)), 1e-4));
    CHECK(l.status == Status::Fail);
}

TEST_CASE("compare: a value fails above the absolute AND the relative threshold", "[compare]") {
    Image a = flat(1, 1, {"Z"}, 0.5f);
    auto run = [&](float test, double fail, double rel) {
        Image b = a;
        b.values[0] = test;
        CompareOptions o = noFlip();
        o.thresholds.fail = o.thresholds.warn = fail;
        o.thresholds.failrelative = o.thresholds.warnrelative = rel;
        return compareImages(a, b, o).layers[0].failed;
    };
    CHECK(run(0.5f + 0.0099f, 0.01, 0.0) == 0); // just below --fail
    CHECK(run(0.5f + 0.0101f, 0.01, 0.0) == 1); // just above
    // idiff's documented case: -fail 0.01 -failrelative 0.5 passes 0.5 -> 0.7 (0.2 <= 0.25).
    CHECK(run(0.7f, 0.01, 0.5) == 0);
    CHECK(run(0.8f, 0.01, 0.5) == 1);            // 0.3 > 0.01 and > 0.25
    CHECK(run(0.5f + 0.005f, 0.01, 0.001) == 0); // relative exceeded, absolute not
}

TEST_CASE("compare: --failpercent boundary and --hardfail", "[compare]") {
    Image a = flat(40, 25, {"Z"}, 1.0f); // 1000 values
    auto withFailing = [&](int n, float d) {
        Image b = a;
        for (int i = 0; i < n; ++i) {
            b.values[static_cast<std::size_t>(i)] = 1.0f + d;
        }
        return b;
    };
    CompareOptions o = noFlip();
    o.thresholds.fail = o.thresholds.warn = 0.01;
    o.thresholds.failpercent = o.thresholds.warnpercent = 1.0;
    const Report ten = compareImages(a, withFailing(10, 0.25f), o);
    CHECK(ten.layers[0].failed == 10);
    CHECK(ten.status == Status::Pass); // 1 % exactly is allowed
    const Report eleven = compareImages(a, withFailing(11, 0.25f), o);
    CHECK(eleven.layers[0].failed == 11);
    CHECK(eleven.status == Status::Fail);
    REQUIRE(eleven.layers[0].reasons.size() == 1);
    CHECK_THAT(eleven.layers[0].reasons[0], Contains("11 of 1000 values"));

    o.thresholds.hardfail = 0.5;
    CHECK(compareImages(a, withFailing(1, 0.5f), o).status == Status::Pass); // not above
    const Report hard = compareImages(a, withFailing(1, 0.625f), o);
    CHECK(hard.layers[0].hardFailed);
    CHECK(hard.status == Status::Fail);
    // Scaled by max(1, |ref|): 0.625 <= 0.5 * 2 for a reference of 2.
    Image a2 = flat(40, 25, {"Z"}, 2.0f);
    Image b2 = a2;
    b2.values[0] = 2.625f;
    o.thresholds.hardScalesWithReference = true;
    CHECK(!compareImages(a2, b2, o).layers[0].hardFailed);
}

TEST_CASE("compare: warnings are reported but pass", "[compare]") {
    Image a = flat(4, 4, {"Z"}, 1.0f);
    Image b = a;
    b.values[5] = 1.05f;
    CompareOptions o = noFlip();
    o.thresholds.fail = 0.1;
    o.thresholds.warn = 0.01;
    const Report r = compareImages(a, b, o);
    CHECK(r.layers[0].failed == 0);
    CHECK(r.layers[0].warned == 1);
    CHECK(r.status == Status::Warn);
}

TEST_CASE("compare: NaN and Inf always fail and are counted", "[compare]") {
    Image a = flat(8, 8, {"R", "G", "B"}, 0.5f);
    Image b = a;
    at(b, 1, 1, 0) = std::numeric_limits<float>::quiet_NaN();
    at(b, 2, 1, 2) = std::numeric_limits<float>::infinity();
    at(a, 5, 5, 1) = -std::numeric_limits<float>::infinity();
    CompareOptions o = noFlip();
    o.thresholds.fail = 1e9;
    o.thresholds.failpercent = 100.0;
    const Report r = compareImages(a, b, o);
    const LayerStats& l = r.layers[0];
    CHECK(l.nanTest == 1);
    CHECK(l.infTest == 1);
    CHECK(l.infRef == 1);
    CHECK(l.nanRef == 0);
    CHECK(l.meanAbs == 0.0); // the finite values agree
    CHECK(r.status == Status::Fail);
}

TEST_CASE("compare: size and channel mismatches are input errors naming the file", "[compare]") {
    const Image a = flat(8, 8, {"R", "G", "B", "Z"}, 0.5f, "ref.exr");
    CHECK_THROWS_WITH(compareImages(a, flat(8, 7, {"R", "G", "B", "Z"}, 0.5f, "t.exr"), noFlip()),
                      "t.exr: is 8x7 but the reference ref.exr is 8x8");
    CHECK_THROWS_AS(compareImages(a, flat(8, 8, {"R", "G", "B"}, 0.5f, "t.exr"), noFlip()),
                    InputError);
    CHECK_THROWS_WITH(compareImages(a, flat(8, 8, {"R", "G", "B"}, 0.5f, "t.exr"), noFlip()),
                      Contains("t.exr: has no channel 'Z'"));
    CHECK_THROWS_WITH(
        compareImages(a, flat(8, 8, {"R", "G", "B", "Z", "X"}, 0.5f, "t.exr"), noFlip()),
        Contains("t.exr: has channel 'X'"));
    CompareOptions o = noFlip();
    o.layers = {"glint"};
    CHECK_THROWS_WITH(compareImages(a, a, o),
                      "ref.exr: has no layer 'glint' (its layers: beauty, Z)");
}

TEST_CASE("compare: --layers selects layers and --map renames test channels", "[compare]") {
    Image a = flat(4, 4, {"R", "G", "B", "diffuse.R", "diffuse.G", "diffuse.B", "Z"}, 0.5f);
    Image b = flat(4, 4, {"Diffuse.r", "Diffuse.g", "Diffuse.b"}, 0.5f);
    CompareOptions o = noFlip();
    o.layers = {"diffuse"};
    o.channelMap = parseChannelMap("Diffuse.r=diffuse.R,Diffuse.g=diffuse.G,Diffuse.b=diffuse.B");
    const Report r = compareImages(a, b, o);
    REQUIRE(r.layers.size() == 1);
    CHECK(r.layers[0].name == "diffuse");
    CHECK(r.layers[0].testChannels ==
          std::vector<std::string>{"Diffuse.r", "Diffuse.g", "Diffuse.b"});
    CHECK(r.status == Status::Pass);
    CHECK_THROWS_WITH(parseChannelMap("a=b,c"), "--map a=b,c: 'c': expected TEST=REF");
    CHECK_THROWS_WITH(parseChannelMap("a=b,a=c"), "--map a=b,a=c: channel 'a' is mapped twice");
}

TEST_CASE("compare: flipping a bottom-up image restores its rows", "[compare]") {
    Image a = flat(3, 4, {"Z"}, 0.0f);
    for (int y = 0; y < 4; ++y) {
        for (int x = 0; x < 3; ++x) {
            at(a, x, y, 0) = static_cast<float>(10 * y + x);
        }
    }
    Image b = a;
    flipVertically(b);
    CHECK(at(b, 2, 0, 0) == 32.0f);
    CHECK(at(b, 0, 3, 0) == 0.0f);
    flipVertically(b);
    CHECK(b.values == a.values);
}

TEST_CASE("compare: a one-pixel edge shift fails without --shift 1 and passes with it",
          "[compare]") {
    Image a = flat(32, 16, {"R", "G", "B"}, 0.0f);
    Image b = a;
    for (int y = 0; y < 16; ++y) {
        for (int x = 0; x < 32; ++x) {
            for (int c = 0; c < 3; ++c) {
                at(a, x, y, c) = x >= 16 ? 1.0f : 0.0f;
                at(b, x, y, c) = x >= 17 ? 1.0f : 0.0f; // the edge one pixel to the right
            }
        }
    }
    CompareOptions o = noFlip();
    o.thresholds.fail = o.thresholds.warn = 0.01;
    const Report strict = compareImages(a, b, o);
    CHECK(strict.layers[0].failed == 16 * 3); // the column x = 16
    CHECK(strict.status == Status::Fail);
    o.thresholds.shift = 1;
    const Report shifted = compareImages(a, b, o);
    CHECK(shifted.layers[0].failed == 0);
    CHECK(shifted.status == Status::Pass);
    CHECK(shifted.layers[0].meanAbs == strict.layers[0].meanAbs); // metrics are unshifted
}

TEST_CASE("compare: tolerance files set defaults and per-layer thresholds", "[compare]") {
    const std::string dir = std::string(SANDREF_SOURCE_DIR) + "/tests/data/compare/";
    const ToleranceFile t = readToleranceFile(dir + "tolerances.json");
    Thresholds th;
    t.defaults.applyTo(th);
    CHECK(th.fail == 0.004);
    CHECK(th.failpercent == 0.02);
    Thresholds z = th;
    t.layers.at("Z").applyTo(z);
    CHECK(z.fail == 0.01);
    CHECK(z.failrelative == 0.001);
    CHECK(z.shift == 1);
    CHECK(z.failpercent == 0.02);
    Thresholds beauty = th;
    t.layers.at("beauty").applyTo(beauty);
    REQUIRE(beauty.flipMean);
    CHECK(*beauty.flipMean == 0.05);
    CHECK_THROWS_WITH(readToleranceFile(dir + "bad-tolerances.json"),
                      Contains("bad-tolerances.json: layers.Z.fial: unknown key"));
    CHECK_THROWS_WITH(readToleranceFile(dir + "missing.json"),
                      Contains("missing.json: No such file or directory"));
}

TEST_CASE("compare: results do not depend on the thread count", "[compare]") {
    Image a = flat(97, 61, {"R", "G", "B"}, 0.0f);
    Image b = a;
    for (std::size_t i = 0; i < a.values.size(); ++i) {
        a.values[i] = static_cast<float>((i * 7919) % 1000) / 250.0f;
        b.values[i] = a.values[i] * 1.01f + static_cast<float>(i % 13) * 1e-3f;
    }
    const Report many = compareImages(a, b, CompareOptions{});
    Report one;
    {
        tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
        one = compareImages(a, b, CompareOptions{});
    }
    REQUIRE(many.layers[0].flip);
    CHECK(many.layers[0].meanAbs == one.layers[0].meanAbs);
    CHECK(many.layers[0].rmse == one.layers[0].rmse);
    CHECK(many.layers[0].failed == one.layers[0].failed);
    CHECK(many.layers[0].flip->pooled.mean == one.layers[0].flip->pooled.mean);
    CHECK(many.layers[0].flip->pooled.weightedMedian == one.layers[0].flip->pooled.weightedMedian);
}

TEST_CASE("compare: the golden profile is the shared per-value tolerance", "[compare]") {
    CHECK(kGoldenTolerance.fail == kPixelAbsTol);
    CHECK(kGoldenTolerance.failrelative == kPixelRelTol);
    CHECK(kPixelAbsTol == 1e-4);
    CHECK(kPixelRelTol == 2e-3);
    CHECK(kGoldenTolerance.failpercent == 0.2);
    CHECK(kGoldenTolerance.hardfail == 0.5);
    CHECK(kGoldenTolerance.hardScalesWithReference);
}

TEST_CASE("compare: compareCovered judges only the pixels both images cover", "[compare]") {
    // 4x1 pixels, channels A and Z. Pixel 0: both cover, Z differs by 1 (fails). Pixel 1: both
    // cover, equal. Pixel 2: only the reference covers, Z differs by 5. Pixel 3: neither, Z
    // differs by 7. Only pixel 0's difference counts.
    Image ref = flat(4, 1, {"A", "Z"}, 1.0f, "ref.exr");
    Image test = ref;
    test.file = "test.exr";
    at(test, 0, 0, 1) = 2.0f;
    at(test, 2, 0, 0) = 0.0f;
    at(test, 2, 0, 1) = 6.0f;
    at(ref, 3, 0, 0) = 0.0f;
    at(test, 3, 0, 0) = 0.0f;
    at(test, 3, 0, 1) = 8.0f;
    CompareOptions o = noFlip();
    o.layers = {"Z"};
    const CoveredReport r = compareCovered(ref, test, o);
    CHECK(r.covered == 2);
    REQUIRE(r.report.layers.size() == 1);
    CHECK(r.report.layers[0].failed == 1);
    CHECK(r.report.layers[0].max.error == 1.0);
    CHECK(r.report.layers[0].max.x == 0);
    CHECK_THROWS_AS(compareCovered(flat(1, 1, {"Z"}, 0.0f), flat(1, 1, {"Z"}, 0.0f), o),
                    InputError);
}
