// How the HTML report shows a layer (report_html.h, LayerDisplay): colour layers as colour,
// other layers' values over the range of both images, every layer's images made in one pass
// over each image's rows.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "report_display.h"
#include "sandref/core/parallel.h"
#include "sandref/core/srgb.h"

namespace sandref::compare {

namespace {

// The channel's last name component: "diffuse.R" -> "R", "Z" -> "Z".
std::string suffixOf(const std::string& channel) {
    const auto dot = channel.rfind('.');
    return dot == std::string::npos ? channel : channel.substr(dot + 1);
}

// The positions in `names` of the R, G and B channels; false when one is missing.
bool rgbChannels(const std::vector<std::string>& names, int rgb[3]) {
    static const char* const kRgb[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
        rgb[c] = -1;
        for (std::size_t k = 0; k < names.size(); ++k) {
            if (suffixOf(names[k]) == kRgb[c]) {
                rgb[c] = static_cast<int>(k);
            }
        }
        if (rgb[c] < 0) {
            return false;
        }
    }
    return true;
}

// The columns of `img` a layer's display reads: R, G, B of a colour layer; else its first three
// channels (one channel repeated), -1 for none.
std::array<int, 3> displayColumns(const Image& img, const std::vector<std::string>& names,
                                  bool color) {
    std::array<int, 3> src = {-1, -1, -1};
    int rgb[3];
    if (color && rgbChannels(names, rgb)) {
        for (int c = 0; c < 3; ++c) {
            src[static_cast<std::size_t>(c)] =
                img.channelIndex(names[static_cast<std::size_t>(rgb[c])]);
        }
    } else if (!names.empty()) {
        for (std::size_t c = 0; c < 3; ++c) {
            src[c] = img.channelIndex(names[std::min(c, names.size() - 1)]);
        }
    }
    return src;
}

// Row y of a layer's display image.
void displayRow(const Image& img, const std::array<int, 3>& src, const LayerDisplay& d, int y,
                RgbImage& out) {
    const std::size_t nc = img.channels.size();
    const double span = d.hi > d.lo ? d.hi - d.lo : 1.0;
    for (int x = 0; x < img.width; ++x) {
        const std::size_t p = static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) +
                              static_cast<std::size_t>(x);
        std::uint8_t* o = out.at(x, y);
        for (std::size_t c = 0; c < 3; ++c) {
            const float v =
                src[c] < 0 ? 0.0f : img.values[p * nc + static_cast<std::size_t>(src[c])];
            if (!std::isfinite(v)) {
                o[0] = 255, o[1] = 0, o[2] = 255;
                break;
            }
            if (!d.color) {
                const double t = std::clamp((static_cast<double>(v) - d.lo) / span, 0.0, 1.0);
                o[c] = static_cast<std::uint8_t>(255.0 * t + 0.5);
            } else if (img.encoded) {
                o[c] = static_cast<std::uint8_t>(
                    255.0 * std::clamp(static_cast<double>(v), 0.0, 1.0) + 0.5);
            } else {
                o[c] = encodeSrgb8Table(v);
            }
        }
    }
}

// The columns of `img` that `names` has.
std::vector<std::size_t> columnsOf(const Image& img, const std::vector<std::string>& names) {
    std::vector<std::size_t> cols;
    for (const std::string& name : names) {
        if (const int c = img.channelIndex(name); c >= 0) {
            cols.push_back(static_cast<std::size_t>(c));
        }
    }
    return cols;
}

// Widens lo[i], hi[i] to the range of the finite values of the columns cols[i] of `img`, every
// layer's in one pass over the rows (each row's ranges kept, then combined: min and max do not
// depend on the order).
void widenRanges(const Image& img, const std::vector<std::vector<std::size_t>>& cols,
                 std::vector<float>& lo, std::vector<float>& hi) {
    const std::size_t nc = img.channels.size(), L = cols.size();
    const std::size_t w = static_cast<std::size_t>(img.width);
    const float inf = std::numeric_limits<float>::infinity();
    std::vector<float> rowLo(static_cast<std::size_t>(img.height) * L, inf);
    std::vector<float> rowHi(rowLo.size(), -inf);
    parallelFor(0, img.height, [&](int y) {
        const float* row = img.values.data() + static_cast<std::size_t>(y) * w * nc;
        for (std::size_t i = 0; i < L; ++i) {
            float l = inf, h = -inf;
            for (std::size_t x = 0; x < w; ++x) {
                for (const std::size_t c : cols[i]) {
                    const float v = row[x * nc + c];
                    if (std::isfinite(v)) {
                        l = std::min(l, v);
                        h = std::max(h, v);
                    }
                }
            }
            rowLo[static_cast<std::size_t>(y) * L + i] = l;
            rowHi[static_cast<std::size_t>(y) * L + i] = h;
        }
    });
    for (std::size_t k = 0; k < rowLo.size(); ++k) {
        lo[k % L] = std::min(lo[k % L], rowLo[k]);
        hi[k % L] = std::max(hi[k % L], rowHi[k]);
    }
}

} // namespace

namespace detail {

// Every layer's display image of `img` (names[i] and d[i] for layer i), in one pass over the
// rows: a row of every channel stays in cache while each layer reads its channels, instead of
// each layer streaming the whole interleaved image (300 MB at 1080p with every layer).
std::vector<RgbImage> displayImages(const Image& img,
                                    const std::vector<const std::vector<std::string>*>& names,
                                    const std::vector<LayerDisplay>& d) {
    std::vector<RgbImage> out;
    std::vector<std::array<int, 3>> src;
    for (std::size_t i = 0; i < names.size(); ++i) {
        out.push_back(RgbImage::forOverwrite(img.width, img.height)); // displayRow writes all
        src.push_back(displayColumns(img, *names[i], d[i].color));
    }
    parallelFor(0, img.height, [&](int y) {
        for (std::size_t i = 0; i < out.size(); ++i) {
            displayRow(img, src[i], d[i], y, out[i]);
        }
    });
    return out;
}

// layerDisplay of every layer of `layers`, the ranges of all of them found in one pass over
// each image.
std::vector<LayerDisplay> layerDisplays(const Image& ref, const Image& test,
                                        const std::vector<const LayerStats*>& layers) {
    std::vector<LayerDisplay> d(layers.size());
    std::vector<std::size_t> ranged; // the layers that are not colour layers
    std::vector<std::vector<std::size_t>> refCols, testCols;
    for (std::size_t i = 0; i < layers.size(); ++i) {
        int rgb[3];
        d[i].color = rgbChannels(layers[i]->channels, rgb);
        if (!d[i].color) {
            ranged.push_back(i);
            refCols.push_back(columnsOf(ref, layers[i]->channels));
            testCols.push_back(columnsOf(test, layers[i]->testChannels));
        }
    }
    const float inf = std::numeric_limits<float>::infinity();
    std::vector<float> lo(ranged.size(), inf), hi(ranged.size(), -inf);
    if (!ranged.empty()) {
        widenRanges(ref, refCols, lo, hi);
        widenRanges(test, testCols, lo, hi);
    }
    for (std::size_t k = 0; k < ranged.size(); ++k) {
        LayerDisplay& di = d[ranged[k]];
        if (lo[k] <= hi[k]) {
            di.lo = static_cast<double>(lo[k]);
            di.hi = static_cast<double>(hi[k]);
        } else {
            di.lo = 0.0, di.hi = 1.0; // no finite value
        }
    }
    return d;
}

} // namespace detail

using namespace detail; // every layer's displays at once (report_display.h)

LayerDisplay layerDisplay(const Image& ref, const Image& test, const LayerStats& layer) {
    return layerDisplays(ref, test, {&layer}).front();
}

RgbImage displayImage(const Image& img, const std::vector<std::string>& names,
                      const LayerDisplay& d) {
    return std::move(displayImages(img, {&names}, {d}).front());
}

} // namespace sandref::compare
