// Images read for comparison (docs/compare.md, "Inputs"): any file OpenImageIO reads, as float
// values interleaved by pixel with the file's channel names, row 0 at the top.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace sandref::compare {

struct Image {
    std::string file; // the name used in messages
    int width = 0, height = 0;
    std::vector<std::string> channels;
    std::vector<float> values; // width * height * channels.size(), pixel by pixel
    // The file stores integers (8- or 16-bit PNG, TIFF, ...): the values are display-encoded
    // (sRGB) in [0, 1], not linear radiance. Decides LDR-FLIP and the PSNR tone map.
    bool encoded = false;

    [[nodiscard]] std::size_t pixels() const noexcept {
        return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    }
    // Index of the channel called `name`, or -1.
    [[nodiscard]] int channelIndex(const std::string& name) const noexcept;
};

// Reads the first (and only) part of `path`. Throws InputError "<path>: <reason>" when the file
// cannot be opened or decoded, has several parts or no pixels.
[[nodiscard]] Image readImage(const std::string& path);

// Reverses the row order (an OpenGL readback has row 0 at the bottom).
void flipVertically(Image& img);

} // namespace sandref::compare
