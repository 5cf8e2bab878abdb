#include "sandref/compare/image_io.h"

#include <algorithm>
#include <cstring>

#include "sandref/core/error.h"
#include "sandref/core/files.h"
#include "sandref/image/image_read.h"

namespace sandref::compare {

int Image::channelIndex(const std::string& name) const noexcept {
    const auto it = std::find(channels.begin(), channels.end(), name);
    return it == channels.end() ? -1 : static_cast<int>(it - channels.begin());
}

namespace {

// OIIO's messages may span lines; an error is one line.
std::string oneLine(std::string s) {
    std::replace(s.begin(), s.end(), '\n', ' ');
    while (!s.empty() && s.back() == ' ') {
        s.pop_back();
    }
    return s.empty() ? std::string("cannot be decoded") : s;
}

} // namespace

Image readImage(const std::string& path) {
    // The file system's reason first: OIIO says only "could not find a format reader" for a
    // missing file or a folder.
    if (const std::string p = fileProblem(path, true); !p.empty()) {
        throw InputError(path + ": " + p);
    }
    ImageReadOptions opt;
    opt.onlyNamedReader = false; // any image a GPU port wrote, whatever its extension says
    opt.type = SampleType::Float;
    DecodedImage d;
    std::string refused; // the header's problem, when it is ours and not the decoder's
    const std::string why = decodeImageFile(path, opt, d, [&](const ImageFileInfo& info) {
        if (info.multiPart) {
            refused = "has several parts (subimages); only single-part images can be compared";
        } else if (info.width <= 0 || info.height <= 0 || info.channels <= 0 || info.depth != 1) {
            refused = "has no 2D pixels to compare";
        }
        return refused;
    });
    if (!why.empty()) {
        throw InputError(path + ": " +
                         (refused.empty() ? "cannot read image: " + oneLine(why) : refused));
    }
    Image img;
    img.file = path;
    img.width = d.info.width;
    img.height = d.info.height;
    img.channels = d.info.channelNames;
    // Integer formats hold display-encoded values; the reader maps them onto [0, 1] as float.
    img.encoded = !d.info.floating;
    img.values.resize(img.pixels() * img.channels.size());
    std::memcpy(img.values.data(), d.data.data(), img.values.size() * sizeof(float));
    return img;
}

void flipVertically(Image& img) {
    const std::size_t row = static_cast<std::size_t>(img.width) * img.channels.size();
    for (int y = 0; y < img.height / 2; ++y) {
        auto a =
            img.values.begin() + static_cast<std::ptrdiff_t>(row * static_cast<std::size_t>(y));
        auto b = img.values.begin() +
                 static_cast<std::ptrdiff_t>(row * static_cast<std::size_t>(img.height - 1 - y));
        std::swap_ranges(a, a + static_cast<std::ptrdiff_t>(row), b);
    }
}

} // namespace sandref::compare
