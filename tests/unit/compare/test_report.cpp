// Heat maps, colour bars, the HTML report and JUnit XML (docs/compare.md, "Reports and heat
// maps"), on constructed reports with exact expectations.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "sandref/compare/heatmap.h"
#include "sandref/compare/report_html.h"
#include "sandref/core/srgb.h"

#include "support/images.h"

using namespace sandref;
using namespace sandref::compare;
using Catch::Matchers::Contains;

namespace {

std::size_t count(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t p = 0; (p = text.find(what, p)) != std::string::npos; p += what.size()) {
        ++n;
    }
    return n;
}

bool isBlack(const RgbImage& img, int x, int y) {
    const std::uint8_t* p = img.at(x, y);
    return p[0] == 0 && p[1] == 0 && p[2] == 0;
}

// CIELAB L*, a*, b* (D65) of an 8-bit sRGB colour.
void labOf(const std::uint8_t rgb[3], double lab[3]) {
    double lin[3];
    for (int c = 0; c < 3; ++c) {
        lin[c] = srgbEotf(rgb[c] / 255.0);
    }
    const double X = (0.4124564 * lin[0] + 0.3575761 * lin[1] + 0.1804375 * lin[2]) / 0.95047;
    const double Y = 0.2126729 * lin[0] + 0.7151522 * lin[1] + 0.0721750 * lin[2];
    const double Z = (0.0193339 * lin[0] + 0.1191920 * lin[1] + 0.9503041 * lin[2]) / 1.08883;
    auto f = [](double t) {
        constexpr double d = 6.0 / 29.0;
        return t > d * d * d ? std::cbrt(t) : t / (3.0 * d * d) + 4.0 / 29.0;
    };
    lab[0] = 116.0 * f(Y) - 16.0;
    lab[1] = 500.0 * (f(X) - f(Y));
    lab[2] = 200.0 * (f(Y) - f(Z));
}

Image image(int w, int h, std::vector<std::string> channels, float value, const char* file) {
    return test::flatImage(w, h, std::move(channels), value, file);
}

} // namespace

TEST_CASE("heat maps: the colour bar's tick labels are drawn in the font at the ticks",
          "[compare][report]") {
    using L = ColorBarLayout;
    for (const bool diverging : {false, true}) {
        const RgbImage bar = colorBarImage(0.5, diverging);
        REQUIRE(bar.width == L::kWidth);
        REQUIRE(bar.height == L::kHeight);
        const std::vector<std::string> want = diverging
                                                  ? std::vector<std::string>{"-0.5", "0", "0.5"}
                                                  : std::vector<std::string>{"0", "0.25", "0.5"};
        const double values[3] = {diverging ? -0.5 : 0.0, diverging ? 0.0 : 0.25, 0.5};
        for (int k = 0; k < 3; ++k) {
            const std::string label = tickLabel(values[k]);
            CHECK(label == want[static_cast<std::size_t>(k)]);
            // The tick mark below the band.
            for (int y = L::kBarTop + L::kBarRows; y < L::kBarTop + L::kBarRows + L::kTickRows;
                 ++y) {
                CHECK(isBlack(bar, L::tickX(k), y));
            }
            // Every font pixel of every character, as the glyph table has it: black where the
            // bit is set, white where it is not.
            const int x0 = tickLabelX(k, label);
            const int w = static_cast<int>(label.size()) * kGlyphAdvance * L::kGlyphScale;
            CHECK(x0 <= L::tickX(k));
            CHECK(x0 + w > L::tickX(k)); // the label spans its tick
            int black = 0, mismatched = 0;
            for (std::size_t i = 0; i < label.size(); ++i) {
                const auto* g = glyph(label[i]);
                REQUIRE(g != nullptr);
                for (int row = 0; row < 7; ++row) {
                    for (int col = 0; col < 5; ++col) {
                        const bool on = ((*g)[static_cast<std::size_t>(row)] >> (4 - col) & 1) != 0;
                        const int px = x0 + static_cast<int>(i) * kGlyphAdvance * L::kGlyphScale +
                                       col * L::kGlyphScale;
                        const int py = L::kLabelTop + row * L::kGlyphScale;
                        for (int d = 0; d < L::kGlyphScale * L::kGlyphScale; ++d) {
                            const bool b =
                                isBlack(bar, px + d % L::kGlyphScale, py + d / L::kGlyphScale);
                            black += b ? 1 : 0;
                            mismatched += b != on ? 1 : 0;
                        }
                    }
                }
            }
            CHECK(black > 0);
            CHECK(mismatched == 0);
        }
    }
    // The glyphs are distinct, and the font has exactly the characters of a number.
    for (const char c : std::string("0123456789.e-+")) {
        CHECK(glyph(c) != nullptr);
    }
    CHECK(glyph('x') == nullptr);
    CHECK(*glyph('0') != *glyph('8'));
    CHECK(tickLabel(1.5e-5) == "1.5e-05");
    CHECK(tickLabel(-0.0) == "0");
}

TEST_CASE("heat maps: the automatic scale is a quantile of the failing pixels, not an outlier",
          "[compare][report]") {
    const int W = 40, H = 10;
    std::vector<float> v(W * H, 0.0f);
    std::vector<std::uint8_t> fails(W * H, 0);
    for (int p = 0; p < 200; ++p) { // 200 failing pixels at 0.01
        v[static_cast<std::size_t>(p)] = 0.01f;
        fails[static_cast<std::size_t>(p)] = 1;
    }
    v[300] = 5.0f; // one failing outlier
    fails[300] = 1;
    v[301] = 0.5f; // a passing value is not part of the scale
    v[302] = std::numeric_limits<float>::quiet_NaN();
    fails[302] = 1; // NaN: at the top of any scale, never its value
    MapScale s = robustScale(v, fails);
    CHECK(s.top == static_cast<double>(0.01f)); // the 199th of 201 values; the outlier is the 201st
    CHECK(s.count == 201);
    CHECK(s.failingOnly);
    CHECK(s.describe() == "quantile 0.99 of 201 failing pixels");
    // With 2 % outliers the quantile reaches them.
    for (int p = 0; p < 4; ++p) {
        v[static_cast<std::size_t>(310 + p)] = 5.0f;
        fails[static_cast<std::size_t>(310 + p)] = 1;
    }
    CHECK(robustScale(v, fails).top == 5.0);
    // Nothing fails: over every nonzero value (0.01 x 200, 5 x 5, 0.5).
    const std::vector<std::uint8_t> none(W * H, 0);
    s = robustScale(v, none);
    CHECK_FALSE(s.failingOnly);
    CHECK(s.count == 206);
    CHECK(s.top == 5.0); // rank ceil(0.99 * 206) = 204 of 206: a 5
    CHECK(robustScale(v, {}).top == 5.0);
    // All zero: [0, 1], an all-dark map.
    s = robustScale(std::vector<float>(8, 0.0f), {});
    CHECK(s.top == 1.0);
    CHECK(s.count == 0);

    // The map has the frame's size, the failing pixels at the top of the scale.
    const RgbImage m = heatmapImage(v, W, H, 0.01);
    CHECK(m.width == W);
    CHECK(m.height == H);
    CHECK(m.rgb.size() == static_cast<std::size_t>(W * H * 3));
    std::uint8_t top[3], zero[3];
    heatColor(1.0, top);
    heatColor(0.0, zero);
    CHECK(std::equal(top, top + 3, m.at(0, 0)));
    CHECK(std::equal(top, top + 3, m.at(300 % W, 300 / W)));
    CHECK(std::equal(zero, zero + 3, m.at(W - 1, H - 1)));
}

TEST_CASE("heat maps: the diverging map is white at 0, even and symmetric", "[compare][report]") {
    std::uint8_t c[3];
    divergingColor(0.0, c);
    CHECK((c[0] == 255 && c[1] == 255 && c[2] == 255));
    std::uint8_t lo[3], hi[3];
    divergingColor(-1.0, lo);
    divergingColor(1.0, hi);
    CHECK(lo[2] > lo[0]); // blue below
    CHECK(hi[0] > hi[2]); // red above
    double prevLo[3] = {100, 0, 0}, prevHi[3] = {100, 0, 0};
    for (int k = 1; k <= 16; ++k) {
        const double t = k / 16.0;
        divergingColor(-t, lo);
        divergingColor(t, hi);
        double a[3], b[3];
        labOf(lo, a);
        labOf(hi, b);
        // Lightness 100 - 60 |t| and chroma 70 |t| on both sides (8-bit rounding aside).
        CHECK(std::fabs(a[0] - (100.0 - 60.0 * t)) < 0.6);
        CHECK(std::fabs(b[0] - (100.0 - 60.0 * t)) < 0.6);
        CHECK(std::fabs(std::hypot(a[1], a[2]) - 70.0 * t) < 1.0);
        CHECK(std::fabs(std::hypot(b[1], b[2]) - 70.0 * t) < 1.0);
        // Equal steps of t are equal steps in CIELAB: sqrt(60^2 + 70^2) / 16 = 5.76 each.
        const double stepLo = std::hypot(a[0] - prevLo[0], a[1] - prevLo[1], a[2] - prevLo[2]);
        const double stepHi = std::hypot(b[0] - prevHi[0], b[1] - prevHi[1], b[2] - prevHi[2]);
        CHECK(std::fabs(stepLo - 5.762) < 0.8);
        CHECK(std::fabs(stepHi - 5.762) < 0.8);
        std::copy(a, a + 3, prevLo);
        std::copy(b, b + 3, prevHi);
    }
    divergingColor(std::numeric_limits<double>::quiet_NaN(), c);
    CHECK((c[0] == 0 && c[1] == 0 && c[2] == 0));
    divergingColor(7.0, c); // clamped
    CHECK(std::equal(c, c + 3, hi));
}

TEST_CASE("heat maps: per-layer and signed maps from the signed differences", "[compare][report]") {
    Report r;
    r.width = 2;
    r.height = 1;
    r.diffChannels = {"R", "G", "B", "Z"};
    r.diff = {0.1f, -0.3f, 0.2f, 4.0f, 0.0f, 0.0f, std::numeric_limits<float>::infinity(), 0.0f};
    LayerStats beauty;
    beauty.channels = {"R", "G", "B"};
    const std::vector<float> m = layerErrorMap(r, beauty);
    const std::vector<float> s = layerSignedMap(r, beauty);
    CHECK(m[0] == 0.3f);
    CHECK(s[0] == -0.3f); // the channel with the largest |d|, with its sign
    CHECK(std::isinf(m[1]));
    CHECK(std::isnan(s[1]));
    LayerStats z;
    z.channels = {"Z"};
    CHECK(layerErrorMap(r, z) == std::vector<float>{4.0f, 0.0f});
}

TEST_CASE("heat maps: every layer's map in one pass equals its own; a map of zeros is empty",
          "[compare][report]") {
    // 3 x 2 pixels; layers beauty (R, G, B), Z, and flat (A, all 0 but a -0).
    Report r;
    r.width = 3;
    r.height = 2;
    r.diffChannels = {"R", "G", "B", "Z", "A"};
    const float inf = std::numeric_limits<float>::infinity();
    // Per pixel: R, G, B, Z, A.
    r.diff = {0.1f,  -0.3f, 0.2f, 4.0f,  0.0f,  // (0, 0)
              0.0f,  0.0f,  0.0f, 0.5f,  -0.0f, // (1, 0)
              -inf,  0.0f,  0.0f, 0.0f,  0.0f,  // (2, 0)
              0.25f, 0.0f,  0.0f, -2.0f, 0.0f,  // (0, 1)
              0.0f,  0.0f,  0.0f, 0.0f,  0.0f,  // (1, 1)
              0.0f,  0.0f,  0.0f, 0.0f,  0.0f}; // (2, 1)
    LayerStats beauty, z, flat;
    beauty.channels = {"R", "G", "B"};
    z.channels = {"Z"};
    flat.channels = {"A"};
    const std::vector<Buffer<float>> maps =
        layerErrorMaps(r, Image{}, Image{}, {&beauty, &z, &flat});
    REQUIRE(maps.size() == 3);
    const std::vector<float> b = layerErrorMap(r, beauty), zz = layerErrorMap(r, z);
    CHECK(std::vector<float>(maps[0].begin(), maps[0].end()) == b);
    CHECK(b == std::vector<float>{0.3f, 0.0f, inf, 0.25f, 0.0f, 0.0f});
    CHECK(std::vector<float>(maps[1].begin(), maps[1].end()) == zz);
    CHECK(zz == std::vector<float>{4.0f, 0.5f, 0.0f, 2.0f, 0.0f, 0.0f});
    CHECK(maps[2].empty()); // |-0| = 0 everywhere
    CHECK(layerErrorMap(r, flat) == std::vector<float>(6, 0.0f));

    // Without Report::diff (CompareOptions::keepDiff off) the same maps from the images: a
    // reference of zeros and a test holding the differences (t - 0 = t, -0 included).
    Image ref, test;
    ref.width = test.width = 3;
    ref.height = test.height = 2;
    ref.channels = r.diffChannels;
    test.channels = {"A", "B", "G", "R", "Z"}; // another order: read by name
    ref.values.assign(r.diff.size(), 0.0f);
    for (std::size_t p = 0; p < 6; ++p) {
        for (std::size_t c = 0; c < 5; ++c) {
            const int k = test.channelIndex(r.diffChannels[c]);
            test.values.resize(r.diff.size());
            test.values[p * 5 + static_cast<std::size_t>(k)] = r.diff[p * 5 + c];
        }
    }
    beauty.testChannels = beauty.channels;
    z.testChannels = z.channels;
    flat.testChannels = flat.channels;
    Report noDiff = r;
    noDiff.diff.clear();
    const std::vector<Buffer<float>> fromImages =
        layerErrorMaps(noDiff, ref, test, {&beauty, &z, &flat});
    REQUIRE(fromImages.size() == 3);
    CHECK(std::vector<float>(fromImages[0].begin(), fromImages[0].end()) == b);
    CHECK(std::vector<float>(fromImages[1].begin(), fromImages[1].end()) == zz);
    CHECK(fromImages[2].empty());
}

TEST_CASE("report: JUnit XML of a passing and a failing layer", "[compare][report]") {
    Report r;
    r.ref = "ref.exr";
    r.test = "gpu <1>.exr";
    r.width = 4;
    r.height = 2;
    r.status = Status::Fail;
    LayerStats pass;
    pass.name = "Z";
    pass.values = 8;
    LayerStats fail;
    fail.name = "beauty";
    fail.values = 24;
    fail.failed = 3;
    fail.status = Status::Fail;
    fail.reasons = {"3 of 24 values fail & \"more\" than <0>", "1 NaN"};
    r.layers = {pass, fail};
    const std::string x = reportJunit(r);
    CHECK_THAT(x, Contains("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"));
    CHECK_THAT(x, Contains("<testsuite name=\"sandref diff\" tests=\"2\" failures=\"1\" "
                           "errors=\"0\" skipped=\"0\">"));
    CHECK(count(x, "<testsuite ") == 1);
    CHECK(count(x, "<testcase ") == 2);
    CHECK(count(x, "<failure ") == 1);
    CHECK_THAT(x, Contains("<testcase classname=\"sandref diff\" name=\"Z\">\n      <system-out>"));
    CHECK_THAT(x, Contains("<failure message=\"3 of 24 values fail &amp; &quot;more&quot; than "
                           "&lt;0&gt;; 1 NaN\" type=\"FAIL\">"));
    CHECK_THAT(x, Contains("<property name=\"test\" value=\"gpu &lt;1&gt;.exr\"/>"));
    CHECK(x.find("<0>") == std::string::npos);

    r.status = Status::Pass;
    r.layers = {pass};
    const std::string ok = reportJunit(r);
    CHECK_THAT(ok, Contains("tests=\"1\" failures=\"0\""));
    CHECK(ok.find("<failure") == std::string::npos);
}

TEST_CASE("report: XML escaping and base64", "[compare][report]") {
    CHECK(xmlEscape("a&b<c>d\"e'f") == "a&amp;b&lt;c&gt;d&quot;e&#39;f");
    CHECK(xmlEscape("tab\there\nnl") == "tab&#9;here&#10;nl");
    CHECK(xmlEscape(std::string("bell\x07.", 6)) == "bell\xEF\xBF\xBD.");
    CHECK(xmlEscape("caf\xC3\xA9") == "caf\xC3\xA9");   // valid UTF-8 kept
    CHECK(xmlEscape("bad\xC3(") == "bad\xEF\xBF\xBD("); // truncated sequence
    CHECK(xmlEscape("\xED\xA0\x80") == "\xEF\xBF\xBD\xEF\xBF\xBD\xEF\xBF\xBD"); // a surrogate
    CHECK(base64("") == "");
    CHECK(base64("f") == "Zg==");
    CHECK(base64("fo") == "Zm8=");
    CHECK(base64("foobar") == "Zm9vYmFy");
}

TEST_CASE("report: layers shown as colour or normalised to their range", "[compare][report]") {
    Image ref = image(3, 1, {"R", "G", "B", "Z"}, 0.5f, "ref.exr");
    Image test = ref;
    for (int x = 0; x < 3; ++x) {
        ref.values[static_cast<std::size_t>(4 * x + 3)] = 2.0f + static_cast<float>(x);
        test.values[static_cast<std::size_t>(4 * x + 3)] = 2.0f;
    }
    test.values[3 + 4] = std::numeric_limits<float>::quiet_NaN();
    LayerStats beauty, z;
    beauty.channels = beauty.testChannels = {"R", "G", "B"};
    z.channels = z.testChannels = {"Z"};
    const LayerDisplay dc = layerDisplay(ref, test, beauty);
    CHECK(dc.color);
    const RgbImage c = displayImage(ref, beauty.channels, dc);
    CHECK(c.at(0, 0)[1] == encodeSrgb8Value(0.5f)); // linear, sRGB-encoded: 188
    CHECK(c.at(0, 0)[1] == 188);
    ref.encoded = true;
    CHECK(displayImage(ref, beauty.channels, dc).at(0, 0)[1] == 128); // as stored
    const LayerDisplay dz = layerDisplay(ref, test, z);
    CHECK_FALSE(dz.color);
    CHECK(dz.lo == 2.0);
    CHECK(dz.hi == 4.0); // both images' finite values
    const RgbImage zr = displayImage(ref, z.channels, dz);
    CHECK((zr.at(0, 0)[0] == 0 && zr.at(1, 0)[0] == 128 && zr.at(2, 0)[0] == 255));
    CHECK(zr.at(1, 0)[2] == 128); // grey
    const RgbImage zt = displayImage(test, z.channels, dz);
    CHECK((zt.at(1, 0)[0] == 255 && zt.at(1, 0)[1] == 0 && zt.at(1, 0)[2] == 255)); // NaN
}

TEST_CASE("report: the HTML page holds one data URI per image and no network reference",
          "[compare][report]") {
    Image ref = image(8, 4, {"R", "G", "B", "Z"}, 0.5f, "ref.exr");
    Image test = ref;
    test.file = "test.exr";
    test.values[0] = 0.75f;
    test.values[3] = 9.0f;
    CompareOptions opt;
    opt.keepMaps = true;
    opt.flip.mode = FlipMode::Ldr;
    Report r = compareImages(ref, test, opt);
    REQUIRE(r.layers.size() == 2);
    for (LayerStats& l : r.layers) {
        l.regions.reset(); // the page without regions and worst pixels first
    }
    r.worst.clear();
    REQUIRE(!r.layers[0].flipMap.empty()); // beauty
    REQUIRE(r.layers[1].flipMap.empty());  // Z
    std::string html = reportHtml(r, ref, test, {});
    // beauty: reference, test, heat map, colour bar, FLIP map; Z: the same without FLIP; the
    // FLIP colour bar once.
    CHECK(count(html, "data:image/png;base64,") == 5 + 4 + 1);
    CHECK(count(html, "<img id=\"img-0-") == 5);
    CHECK(count(html, "<img id=\"img-1-") == 4);
    CHECK(html.find("http") == std::string::npos);
    CHECK(html.find("<link rel=\"stylesheet\"") == std::string::npos);
    CHECK(html.find("<script src") == std::string::npos);
    CHECK_THAT(html, Contains("<title>sandref diff: FAIL"));
    CHECK(html.find("Worst regions") == std::string::npos); // none in the report

    // Regions and worst pixels, when the report has them, with their probe command lines.
    RegionSummary rs;
    rs.regions = 1;
    rs.largest = 1;
    rs.isolated = 1;
    rs.failingPixels = 1;
    Region g;
    g.x0 = g.x1 = 0;
    g.y0 = g.y1 = 0;
    g.pixels = 1;
    g.worst = {0, 0, "R", 0.5f, 0.75f, 0.25};
    rs.top = {g};
    r.layers[0].regions = rs;
    WorstPixel w;
    w.layer = "Z";
    w.channel = "Z";
    w.error = 8.5;
    w.values = {{"Z", "Z", 0.5f, 9.0f}};
    w.probe = "sandref probe --like ref.exr 0 0 --test test.exr";
    r.worst = {w};
    r.profile = "full";
    r.rule = "covered pixels <only>";
    html = reportHtml(r, ref, test, {});
    CHECK_THAT(html, Contains("<tr class=\"go\" data-layer=\"beauty\" data-box=\"0,0,0,0\">"));
    CHECK(count(html, "sandref probe --like ref.exr 0 0 --test test.exr") == 2);
    CHECK_THAT(html, Contains("profile <code>full</code>: covered pixels &lt;only&gt;"));
    CHECK(count(html, "data:image/png;base64,") == 10);
}
