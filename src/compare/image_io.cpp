#include "sandref/compare/image_io.h"

#include <algorithm>

#include <OpenImageIO/imageio.h>

#include "sandref/core/error.h"
#include "sandref/core/files.h"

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
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        throw InputError(path + ": cannot read image: " + oneLine(OIIO::geterror()));
    }
    if (in->seek_subimage(1, 0)) {
        throw InputError(path + ": has several parts (subimages); only single-part images can be "
                                "compared");
    }
    in->seek_subimage(0, 0);
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth != 1) {
        throw InputError(path + ": has no 2D pixels to compare");
    }
    Image img;
    img.file = path;
    img.width = spec.width;
    img.height = spec.height;
    img.channels = spec.channelnames;
    // Integer formats hold display-encoded values; OIIO maps them onto [0, 1] when reading
    // them as float.
    img.encoded = !spec.format.is_floating_point();
    img.values.resize(img.pixels() * img.channels.size());
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.values.data())) {
        throw InputError(path + ": cannot read image: " + oneLine(in->geterror()));
    }
    in->close();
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
