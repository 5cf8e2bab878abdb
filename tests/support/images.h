// Hand-made images for the comparison tests: an image of one value, and a value by pixel and
// channel index.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "sandref/image/image.h"

namespace sandref::test {

// A w x h image whose channels all hold `value`.
inline Image flatImage(int w, int h, std::vector<std::string> channels, float value,
                       const char* file = "img") {
    Image img;
    img.file = file;
    img.width = w;
    img.height = h;
    img.channels = std::move(channels);
    img.values.assign(img.pixels() * img.channels.size(), value);
    return img;
}

// The value of channel index c at pixel (x, y).
inline float& valueAt(Image& img, int x, int y, int c) {
    return img.values[(static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) +
                       static_cast<std::size_t>(x)) *
                          img.channels.size() +
                      static_cast<std::size_t>(c)];
}

} // namespace sandref::test
