// The images of the HTML report's layers as shown (report_display.cpp; LayerDisplay in
// report_html.h): what report_html.cpp needs for every layer at once.
#pragma once

#include <vector>

#include "sandref/compare/report_html.h"

namespace sandref::compare::detail {

// Every layer's display image of `img` (names[i] and d[i] for layer i), in one pass over the
// rows: a row of every channel stays in cache while each layer reads its channels, instead of
// each layer streaming the whole interleaved image (300 MB at 1080p with every layer).
std::vector<RgbImage> displayImages(const Image& img,
                                    const std::vector<const std::vector<std::string>*>& names,
                                    const std::vector<LayerDisplay>& d);

// layerDisplay of every layer of `layers`, the ranges of all of them found in one pass over
// each image.
std::vector<LayerDisplay> layerDisplays(const Image& ref, const Image& test,
                                        const std::vector<const LayerStats*>& layers);

} // namespace sandref::compare::detail
