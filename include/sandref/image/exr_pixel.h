// One pixel of an EXR file and its header's text attributes, read straight through OpenEXR
// (only the scanlines that hold the pixel are decoded, and OpenImageIO is not loaded): what
// `sandref probe --like` reads of a reference render (its `sandref:settings` etc.) and
// `--test` of a GPU frame.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace sandref {

struct ExrPixel {
    int width = 0, height = 0;         // the data window's size
    std::vector<std::string> channels; // the header's channel list (sorted by name)
    std::vector<float> values;         // pixel (x, y) of each channel; empty: not read
    std::vector<std::pair<std::string, std::string>> text; // every string attribute
    // The string attribute `name`, or nullptr.
    [[nodiscard]] const std::string* attribute(const std::string& name) const noexcept;
};

// Reads `path`'s header and, when x >= 0, the values of pixel (x, y) (0, 0 = the display
// window's top-left pixel: the frame's, also in a region's file, docs/regions.md) of every
// channel as float. Throws InputError "<path>: <reason>" when the file is not a readable EXR or
// the pixel lies outside the data window.
[[nodiscard]] ExrPixel readExrPixel(const std::string& path, int x = -1, int y = -1);

} // namespace sandref
