// The comparison's reports for people and for CI (docs/compare.md, "Reports and heat maps"): a
// self-contained HTML page (every image a data: URI, inline CSS and script, nothing loaded from
// anywhere) and JUnit XML.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "sandref/compare/compare.h"
#include "sandref/compare/heatmap.h"

namespace sandref::compare {

// How a layer's values are shown. Colour layers (R, G, B): display-encoded files as stored,
// linear values clamped to [0, 1] and sRGB-encoded. Other layers: their first three channels
// as R, G, B (one channel: grey), each value mapped linearly from [lo, hi] (the range of the
// finite values of both images over all the layer's channels) onto [0, 255], not
// sRGB-encoded. NaN and Inf show magenta in both.
struct LayerDisplay {
    bool color = false;
    double lo = 0.0, hi = 1.0; // other layers
    [[nodiscard]] std::string describe() const;
};
[[nodiscard]] LayerDisplay layerDisplay(const Image& ref, const Image& test,
                                        const LayerStats& layer);
// The layer's channels `names` of `img` shown as `d` says.
[[nodiscard]] RgbImage displayImage(const Image& img, const std::vector<std::string>& names,
                                    const LayerDisplay& d);

struct HtmlOptions {
    double heatmapMax = 0.0; // > 0: the top of every heat map's scale, else robustScale
};

// The HTML report of `r` (compared with keepMaps, so that Report::diff and the FLIP maps are
// there). `ref` and `test` are the images compared (the test after --flip-y). Per layer: the
// reference, the test, the heat map with its colour bar, and the FLIP map where FLIP was
// computed; the metrics table; the worst regions and pixels with their probe command lines.
// Images are encoded on the worker threads.
[[nodiscard]] std::string reportHtml(const Report& r, const Image& ref, const Image& test,
                                     const HtmlOptions& opt);

// JUnit XML: one testsuite "sandref diff", one testcase per layer, a <failure> whose message is
// the layer's reasons for a failing layer, warnings and notes in <system-out>.
[[nodiscard]] std::string reportJunit(const Report& r);

// `text` with &, <, >, " and ' escaped for XML and HTML (text and attribute values), characters
// XML 1.0 does not allow (controls other than tab, newline and return) and invalid UTF-8
// replaced by U+FFFD.
[[nodiscard]] std::string xmlEscape(std::string_view text);

// Standard base64 (RFC 4648, with padding) of `bytes`.
[[nodiscard]] std::string base64(std::string_view bytes);

} // namespace sandref::compare
