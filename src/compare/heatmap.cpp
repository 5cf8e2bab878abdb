// Heat maps: the colour ramps, the maps' automatic scale, colour bars with their tick labels
// and the PNG files (docs/compare.md, "Reports and heat maps").
#include "sandref/compare/heatmap.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "sandref/core/color_ramp.h"
#include "sandref/core/parallel.h"
#include "sandref/image/image_files.h"

namespace sandref::compare {

namespace {

// The glyphs of the font, in the order of kGlyphChars.
constexpr char kGlyphChars[] = "0123456789.e-+";
constexpr std::array<std::uint8_t, 7> kGlyphs[] = {
    {0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110}, // 0
    {0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110}, // 1
    {0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111}, // 2
    {0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110}, // 3
    {0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010}, // 4
    {0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110}, // 5
    {0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110}, // 6
    {0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000}, // 7
    {0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110}, // 8
    {0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100}, // 9
    {0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b01100}, // .
    {0b00000, 0b00000, 0b01110, 0b10001, 0b11111, 0b10000, 0b01110}, // e
    {0b00000, 0b00000, 0b00000, 0b11111, 0b00000, 0b00000, 0b00000}, // -
    {0b00000, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0b00000}, // +
};
static_assert(sizeof kGlyphs / sizeof kGlyphs[0] == sizeof kGlyphChars - 1);

std::size_t pixelCount(int width, int height) {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
}

// The indices in Report::diff of `layer`'s channels.
std::vector<std::size_t> diffColumns(const Report& r, const LayerStats& layer) {
    std::vector<std::size_t> cols;
    for (const std::string& c : layer.channels) {
        const auto it = std::find(r.diffChannels.begin(), r.diffChannels.end(), c);
        if (it != r.diffChannels.end()) {
            cols.push_back(static_cast<std::size_t>(it - r.diffChannels.begin()));
        }
    }
    return cols;
}

} // namespace

RgbImage::RgbImage(int w, int h, std::uint8_t fill)
    : width(w), height(h), rgb(pixelCount(w, h) * 3, fill) {}

RgbImage RgbImage::forOverwrite(int w, int h) {
    RgbImage img;
    img.width = w;
    img.height = h;
    resizeForOverwrite(img.rgb, pixelCount(w, h) * 3);
    return img;
}

std::string MapScale::describe() const {
    if (given) {
        return "given (--heatmap-max)";
    }
    if (count == 0) {
        return "1 (no value above 0)";
    }
    char b[96];
    std::snprintf(b, sizeof b, "quantile %.3g of %zu %s pixels", kScaleQuantile, count,
                  failingOnly ? "failing" : "nonzero");
    return b;
}

MapScale robustScale(std::span<const float> values, const std::vector<std::uint8_t>& failing) {
    std::vector<float> v;
    const bool masked =
        failing.size() == values.size() &&
        std::any_of(failing.begin(), failing.end(), [](std::uint8_t f) { return f != 0; });
    for (std::size_t p = 0; p < values.size(); ++p) {
        const float x = std::fabs(values[p]);
        if (std::isfinite(x) && (masked ? failing[p] != 0 : x > 0.0f)) {
            v.push_back(x);
        }
    }
    MapScale s;
    s.count = v.size();
    s.failingOnly = masked;
    const double q = static_cast<double>(nearestRankQuantile(v, kScaleQuantile));
    if (q > 0.0) {
        s.top = q;
    } else {
        s.count = 0; // no value above 0: an all-dark map on [0, 1]
    }
    return s;
}

namespace {

// Row y of the error map of the layer whose columns in Report::diff are `cols`, into `out`
// (width values); returns whether one of them is not 0.
bool errorMapRow(const Report& r, const std::vector<std::size_t>& cols, int y, float* out) {
    const std::size_t dc = r.diffChannels.size(), w = static_cast<std::size_t>(r.width);
    const float* row = r.diff.data() + static_cast<std::size_t>(y) * w * dc;
    bool nonzero = false;
    for (std::size_t x = 0; x < w; ++x) {
        float m = 0.0f;
        for (const std::size_t c : cols) {
            const float d = std::fabs(row[x * dc + c]);
            m = std::isfinite(d) ? std::max(m, d) : std::numeric_limits<float>::infinity();
        }
        out[x] = m;
        nonzero = nonzero || m != 0.0f;
    }
    return nonzero;
}

} // namespace

std::vector<float> layerErrorMap(const Report& r, const LayerStats& layer) {
    const std::vector<std::size_t> cols = diffColumns(r, layer);
    std::vector<float> m(pixelCount(r.width, r.height), 0.0f);
    if (!r.diffChannels.empty()) {
        for (int y = 0; y < r.height; ++y) {
            (void)errorMapRow(r, cols, y, m.data() + static_cast<std::size_t>(y) * r.width);
        }
    }
    return m;
}

namespace {

// The (reference, test) columns of the images of each of the layer's channels that Report::diff
// names: the pairs whose difference is that channel's.
std::vector<std::pair<std::size_t, std::size_t>>
imageColumns(const Report& r, const Image& ref, const Image& test, const LayerStats& layer) {
    std::vector<std::pair<std::size_t, std::size_t>> cols;
    for (std::size_t k = 0; k < layer.channels.size() && k < layer.testChannels.size(); ++k) {
        const int a = ref.channelIndex(layer.channels[k]);
        const int b = test.channelIndex(layer.testChannels[k]);
        if (a >= 0 && b >= 0 &&
            std::find(r.diffChannels.begin(), r.diffChannels.end(), layer.channels[k]) !=
                r.diffChannels.end()) {
            cols.emplace_back(static_cast<std::size_t>(a), static_cast<std::size_t>(b));
        }
    }
    return cols;
}

// errorMapRow from the images: |test - ref| of each pair of columns.
bool imageErrorMapRow(const Image& ref, const Image& test,
                      const std::vector<std::pair<std::size_t, std::size_t>>& cols, int y,
                      float* out) {
    const std::size_t w = static_cast<std::size_t>(ref.width);
    const std::size_t rc = ref.channels.size(), tc = test.channels.size();
    const float* a = ref.values.data() + static_cast<std::size_t>(y) * w * rc;
    const float* b = test.values.data() + static_cast<std::size_t>(y) * w * tc;
    bool nonzero = false;
    for (std::size_t x = 0; x < w; ++x) {
        float m = 0.0f;
        for (const auto& [ca, cb] : cols) {
            const float d = std::fabs(b[x * tc + cb] - a[x * rc + ca]);
            m = std::isfinite(d) ? std::max(m, d) : std::numeric_limits<float>::infinity();
        }
        out[x] = m;
        nonzero = nonzero || m != 0.0f;
    }
    return nonzero;
}

} // namespace

std::vector<Buffer<float>> layerErrorMaps(const Report& r, const Image& ref, const Image& test,
                                          const std::vector<const LayerStats*>& layers) {
    const std::size_t n = pixelCount(r.width, r.height), w = static_cast<std::size_t>(r.width);
    const bool fromDiff = !r.diff.empty();
    std::vector<std::vector<std::size_t>> cols;
    std::vector<std::vector<std::pair<std::size_t, std::size_t>>> pairs;
    std::vector<Buffer<float>> maps(layers.size());
    for (std::size_t i = 0; i < layers.size(); ++i) {
        cols.push_back(diffColumns(r, *layers[i]));
        if (!fromDiff) {
            pairs.push_back(imageColumns(r, ref, test, *layers[i]));
        }
        if (r.diffChannels.empty()) {
            return maps; // every map 0
        }
        resizeForOverwrite(maps[i], n);
    }
    // Row y of every layer while that row of Report::diff (or of the images) is in cache;
    // nonzero[y * L + i].
    std::vector<std::uint8_t> nonzero(static_cast<std::size_t>(r.height) * layers.size(), 0);
    parallelFor(0, r.height, [&](int y) {
        const std::size_t yy = static_cast<std::size_t>(y);
        for (std::size_t i = 0; i < layers.size(); ++i) {
            float* out = maps[i].data() + yy * w;
            const bool any = fromDiff ? errorMapRow(r, cols[i], y, out)
                                      : imageErrorMapRow(ref, test, pairs[i], y, out);
            nonzero[yy * layers.size() + i] = any ? 1 : 0;
        }
    });
    for (std::size_t i = 0; i < layers.size(); ++i) {
        bool any = false;
        for (std::size_t y = 0; y < static_cast<std::size_t>(r.height) && !any; ++y) {
            any = nonzero[y * layers.size() + i] != 0;
        }
        if (!any) {
            maps[i] = Buffer<float>();
        }
    }
    return maps;
}

std::vector<float> layerSignedMap(const Report& r, const LayerStats& layer) {
    const std::vector<std::size_t> cols = diffColumns(r, layer);
    const std::size_t n = pixelCount(r.width, r.height), dc = r.diffChannels.size();
    std::vector<float> m(n, 0.0f);
    for (std::size_t p = 0; p < n && dc > 0; ++p) {
        for (const std::size_t c : cols) {
            const float d = r.diff[p * dc + c];
            if (!std::isfinite(d)) {
                m[p] = std::numeric_limits<float>::quiet_NaN();
                break;
            }
            if (std::fabs(d) > std::fabs(m[p])) {
                m[p] = d;
            }
        }
    }
    return m;
}

std::vector<std::uint8_t> anyLayerFails(const Report& r) {
    std::vector<std::uint8_t> any;
    for (const LayerStats& l : r.layers) {
        if (l.failMask.empty()) {
            continue;
        }
        any.resize(l.failMask.size(), 0);
        for (std::size_t p = 0; p < any.size() && p < l.failMask.size(); ++p) {
            any[p] = static_cast<std::uint8_t>(any[p] | l.failMask[p]);
        }
    }
    return any;
}

RgbImage heatmapImage(std::span<const float> values, int width, int height, double top) {
    RgbImage img = values.size() >= pixelCount(width, height)
                       ? RgbImage::forOverwrite(width, height)
                       : RgbImage(width, height);
    for (std::size_t p = 0; p < values.size() && p < pixelCount(width, height); ++p) {
        const float v = values[p];
        // NaN and Inf show at the top of the scale: they always fail.
        heatColor(std::isfinite(v) ? static_cast<double>(v) / top : 1.0, img.rgb.data() + 3 * p);
    }
    return img;
}

RgbImage signedMapImage(const std::vector<float>& signedValues, int width, int height, double top) {
    RgbImage img(width, height);
    for (std::size_t p = 0; p < signedValues.size() && p < pixelCount(width, height); ++p) {
        const float v = signedValues[p];
        divergingColor(std::isfinite(v) ? static_cast<double>(v) / top
                                        : std::numeric_limits<double>::quiet_NaN(),
                       img.rgb.data() + 3 * p);
    }
    return img;
}

std::string tickLabel(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v == 0.0 ? 0.0 : v); // no "-0"
    return b;
}

int tickLabelX(int tick, const std::string& label) {
    using L = ColorBarLayout;
    const int w = static_cast<int>(label.size()) * kGlyphAdvance * L::kGlyphScale - L::kGlyphScale;
    return std::clamp(L::tickX(tick) - w / 2, 0, std::max(0, L::kWidth - w));
}

const std::array<std::uint8_t, 7>* glyph(char c) noexcept {
    for (std::size_t i = 0; kGlyphChars[i] != '\0'; ++i) {
        if (kGlyphChars[i] == c) {
            return &kGlyphs[i];
        }
    }
    return nullptr;
}

void drawText(RgbImage& img, int x, int y, const std::string& text, int scale,
              const std::uint8_t color[3]) {
    for (std::size_t i = 0; i < text.size(); ++i) {
        const auto* g = glyph(text[i]);
        if (g == nullptr) {
            continue;
        }
        const int gx = x + static_cast<int>(i) * kGlyphAdvance * scale;
        for (int row = 0; row < 7; ++row) {
            for (int col = 0; col < 5; ++col) {
                if (((*g)[static_cast<std::size_t>(row)] >> (4 - col) & 1) == 0) {
                    continue;
                }
                for (int dy = 0; dy < scale; ++dy) {
                    for (int dx = 0; dx < scale; ++dx) {
                        const int px = gx + col * scale + dx, py = y + row * scale + dy;
                        if (px >= 0 && py >= 0 && px < img.width && py < img.height) {
                            std::copy(color, color + 3, img.at(px, py));
                        }
                    }
                }
            }
        }
    }
}

RgbImage colorBarImage(double top, bool diverging) {
    using L = ColorBarLayout;
    RgbImage img(L::kWidth, L::kHeight, 255);
    for (int i = 0; i < L::kBarWidth; ++i) {
        const double t = i / static_cast<double>(L::kBarWidth - 1);
        std::uint8_t c[3];
        if (diverging) {
            divergingColor(2.0 * t - 1.0, c);
        } else {
            heatColor(t, c);
        }
        for (int y = L::kBarTop; y < L::kBarTop + L::kBarRows; ++y) {
            std::copy(c, c + 3, img.at(L::kMargin + i, y));
        }
    }
    const std::uint8_t black[3] = {0, 0, 0};
    const double values[3] = {diverging ? -top : 0.0, diverging ? 0.0 : top / 2, top};
    for (int k = 0; k < 3; ++k) {
        for (int y = L::kBarTop + L::kBarRows; y < L::kBarTop + L::kBarRows + L::kTickRows; ++y) {
            std::copy(black, black + 3, img.at(L::tickX(k), y));
        }
        const std::string label = tickLabel(values[k]);
        drawText(img, tickLabelX(k, label), L::kLabelTop, label, L::kGlyphScale, black);
    }
    return img;
}

namespace {

PngImage pngOf(const RgbImage& img, const char* what) {
    PngImage p;
    p.width = img.width;
    p.height = img.height;
    p.pixels = img.rgb.data();
    p.what = what;
    return p;
}

} // namespace

void writeMapPng(const std::string& file, const std::string& display, const char* what,
                 const RgbImage& img, double scaleMax, const std::string& scaleFrom) {
    char scaleText[32];
    std::snprintf(scaleText, sizeof scaleText, "%.9g", scaleMax);
    std::vector<PngText> text{{"sandref:scaleMax", scaleText}};
    if (!scaleFrom.empty()) {
        text.push_back({"sandref:scaleFrom", scaleFrom});
    }
    PngImage p = pngOf(img, what);
    p.text = text;
    writePngFile(file, display, p);
}

std::string encodeMapPng(const std::string& display, const char* what, const RgbImage& img) {
    PngImage p = pngOf(img, what);
    // A report holds dozens of frames: the fastest level, and no row filter. On a 1080p report of
    // 18 layers, Sub and Up (libpng choosing per row) took 1.6 times as long and made the images
    // 11 % larger: the heat maps' colour ramp does not predict from the neighbours.
    p.zlibLevel = 1;
    p.rowFilters = false;
    return encodePng(display, p);
}

} // namespace sandref::compare
