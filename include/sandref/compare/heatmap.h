// Heat maps of a comparison (docs/compare.md, "Reports and heat maps"): per-layer error maps at
// the frame's size, signed maps on a diverging colour map, their automatic scale, and colour
// bars with tick labels drawn in a small built-in bitmap font.
#pragma once

#include "sandref/core/color_ramp.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sandref/compare/compare.h"
#include "sandref/core/buffer.h"

namespace sandref::compare {

// An 8-bit sRGB image, 3 bytes per pixel, row-major, top row first. A frame-sized one lies in
// huge pages (core/buffer.h): a report makes dozens.
struct RgbImage {
    int width = 0, height = 0;
    Buffer<std::uint8_t> rgb;
    RgbImage() = default;
    RgbImage(int w, int h, std::uint8_t fill = 0);
    // A w x h image whose pixels the caller writes, every one, before reading any (not filled).
    [[nodiscard]] static RgbImage forOverwrite(int w, int h);
    [[nodiscard]] const std::uint8_t* at(int x, int y) const noexcept {
        return rgb.data() + (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                             static_cast<std::size_t>(x)) *
                                3;
    }
    [[nodiscard]] std::uint8_t* at(int x, int y) noexcept {
        return const_cast<std::uint8_t*>(static_cast<const RgbImage*>(this)->at(x, y));
    }
};

// The colour maps (core/color_ramp.h). The diverging map of signed maps: lightness falls
// linearly from 100 at 0 to 40 at |t| = 1 and the chroma rises linearly from 0 to 70 on both sides
// (hue 300 degrees below, 40 above), so equal steps of t are equal steps of lightness and chroma,
// and -t and t differ only in hue.
using sandref::divergingColor;
using sandref::heatColor;

// The automatic top of a map's scale: the kScaleQuantile quantile (nearest rank) of the finite
// values of the pixels where `failing` is 1, or, when no pixel fails (or `failing` is empty), of
// every finite nonzero value; 1 when there is none either (an all-zero map). `count` receives how
// many values it was taken over and `failingOnly` whether they were the failing ones.
inline constexpr double kScaleQuantile = 0.99;
struct MapScale {
    double top = 1.0;
    std::size_t count = 0;
    bool failingOnly = false;
    bool given = false;                         // set by --heatmap-max
    [[nodiscard]] std::string describe() const; // "quantile 0.99 of 12 failing pixels", ...
};
[[nodiscard]] MapScale robustScale(std::span<const float> values,
                                   const std::vector<std::uint8_t>& failing);

// Per pixel of `layer`, from Report::diff (kept with keepMaps): the largest |test - ref| over the
// layer's channels (+inf where a value is NaN or Inf), and the signed difference of the channel
// that has it (NaN where a value is not finite).
[[nodiscard]] std::vector<float> layerErrorMap(const Report& r, const LayerStats& layer);
[[nodiscard]] std::vector<float> layerSignedMap(const Report& r, const LayerStats& layer);
// layerErrorMap of every layer of `layers` at once, in one pass over Report::diff (row by row, on
// the worker threads) instead of one pass per layer; a map whose every value is 0 is returned
// empty. Without Report::diff (CompareOptions::keepDiff off), the same maps from the images
// compared, `ref` and `test`: each difference is the same float subtraction.
[[nodiscard]] std::vector<Buffer<float>>
layerErrorMaps(const Report& r, const Image& ref, const Image& test,
               const std::vector<const LayerStats*>& layers);
// The pixels where any compared layer fails (the union of the layers' failMask); empty when no
// layer has a mask.
[[nodiscard]] std::vector<std::uint8_t> anyLayerFails(const Report& r);

// The heat map of `values` on heatColor from 0 to `top` (non-finite values at the top), and the
// signed map of `signedValues` on divergingColor from -top to top (non-finite values black).
[[nodiscard]] RgbImage heatmapImage(std::span<const float> values, int width, int height,
                                    double top);
[[nodiscard]] RgbImage signedMapImage(const std::vector<float>& signedValues, int width, int height,
                                      double top);

// A colour bar: the ramp (or, `diverging`, the diverging map from -top to top) as a band, with
// tick marks and labels below it at its left end, middle and right end (0, top/2, top or -top,
// 0, top), black on white.
struct ColorBarLayout {
    static constexpr int kMargin = 32, kBarWidth = 257, kBarTop = 4, kBarRows = 20;
    static constexpr int kTickRows = 4, kLabelTop = 30, kGlyphScale = 2;
    static constexpr int kWidth = kBarWidth + 2 * kMargin, kHeight = 48;
    // The column of tick i (0 left, 1 middle, 2 right).
    [[nodiscard]] static constexpr int tickX(int i) noexcept {
        return kMargin + i * (kBarWidth - 1) / 2;
    }
};
[[nodiscard]] RgbImage colorBarImage(double top, bool diverging);
// The label of a tick value: "%.3g" ("0", "0.0125", "1.5e-05", "-3").
[[nodiscard]] std::string tickLabel(double v);
// Where colorBarImage puts the label of tick i: centred under the tick, moved inside the image.
[[nodiscard]] int tickLabelX(int tick, const std::string& label);

// The built-in 5x7 bitmap font: digits, '.', 'e', '-' and '+'. Each glyph is 7 rows of 5 bits,
// bit 4 the leftmost column; nullptr for a character it lacks.
[[nodiscard]] const std::array<std::uint8_t, 7>* glyph(char c) noexcept;
inline constexpr int kGlyphAdvance = 6; // columns per character, 1 of them space
// Draws `text` with its top-left corner at (x, y), each font pixel a `scale` x `scale` block of
// `color`, clipped to the image. Characters the font lacks leave a blank.
void drawText(RgbImage& img, int x, int y, const std::string& text, int scale,
              const std::uint8_t color[3]);

// Writes `img` as an 8-bit sRGB PNG with a "sandref:scaleMax" text chunk (and more `text`).
void writeMapPng(const std::string& file, const std::string& display, const char* what,
                 const RgbImage& img, double scaleMax, const std::string& scaleFrom = "");
// The bytes of that PNG (for data: URIs), made for speed: zlib level 1 and no row filter (on a
// report's images, heat maps above all, filtering costs time and saves nothing, docs/compare.md).
[[nodiscard]] std::string encodeMapPng(const std::string& display, const char* what,
                                       const RgbImage& img);

} // namespace sandref::compare
