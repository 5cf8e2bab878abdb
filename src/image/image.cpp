// Reading an image file into an Image (image.h; docs/compare.md, "Inputs", "Encodings").
#include "sandref/image/image.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <utility>

#include "sandref/core/error.h"
#include "sandref/core/files.h"
#include "sandref/core/parallel.h"
#include "sandref/image/exr_read.h"
#include "sandref/image/image_read.h"
#include "sandref/image/image_tags.h"

namespace sandref {

int Image::channelIndex(const std::string& name) const noexcept {
    const auto it = std::find(channels.begin(), channels.end(), name);
    return it == channels.end() ? -1 : static_cast<int>(it - channels.begin());
}

std::string windowText(const Image& img) {
    const std::string frame = std::to_string(img.fullWidth > 0 ? img.fullWidth : img.width) + "x" +
                              std::to_string(img.fullHeight > 0 ? img.fullHeight : img.height);
    if (!img.isRegion()) {
        return "the whole " + frame + " image";
    }
    return "pixels (" + std::to_string(img.x0) + ", " + std::to_string(img.y0) + ")-(" +
           std::to_string(img.x0 + img.width) + ", " + std::to_string(img.y0 + img.height) +
           ") of a " + frame + " frame";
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

// Decides img.encoded and img.encoding from the file's tags (image.h).
void decideEncoding(Image& img, const ImageTags& tags, EncodingOverride over, const char* option) {
    const std::string& path = img.file;
    if (img.bits == 0) {
        if (over != EncodingOverride::FromFile) {
            throw InputError(path + ": " + option +
                             ": a float image is linear (only integer images, PNG, JPEG, ..., "
                             "hold display-encoded values)");
        }
        img.encoded = false;
        img.encoding = tags.container == ImageContainer::Exr ? "EXR: linear" : "float: linear";
        return;
    }
    if (over != EncodingOverride::FromFile) {
        img.encoded = over == EncodingOverride::Srgb;
        img.encoding = std::string(option) + (img.encoded ? " srgb" : " linear");
        return;
    }
    img.encoded = true;
    if (tags.container != ImageContainer::Png) {
        img.encoding =
            tags.container == ImageContainer::Jpeg ? "JPEG: sRGB" : "integer pixels: sRGB";
        return;
    }
    if (tags.pngSrgb) {
        img.encoding = "PNG sRGB chunk";
        return;
    }
    if (tags.pngIccName) {
        std::string n = *tags.pngIccName;
        for (char& c : n) {
            c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        }
        if (n.find("srgb") != std::string::npos) {
            img.encoding = "PNG iCCP profile '" + *tags.pngIccName + "': sRGB";
        } else if (n.find("linear") != std::string::npos) {
            img.encoded = false;
            img.encoding = "PNG iCCP profile '" + *tags.pngIccName + "': linear";
        } else {
            throw InputError(path + ": has the ICC profile '" + *tags.pngIccName +
                             "', which names neither sRGB nor linear; say which with " + option +
                             " linear|srgb");
        }
        return;
    }
    if (tags.pngGamma) {
        // The sRGB curve is close to gamma 2.2: gAMA 0.45455. A file gamma of 1 is linear.
        const double g = *tags.pngGamma;
        if (std::fabs(g - 1.0) < 0.01) {
            img.encoded = false;
            img.encoding = "PNG gAMA 1.0: linear";
        } else if (std::fabs(g - 1.0 / 2.2) < 0.01) {
            img.encoding = "PNG gAMA 0.45455: sRGB";
        } else {
            char b[32];
            std::snprintf(b, sizeof b, "%.5g", g);
            throw InputError(path + ": has the PNG gamma " + b +
                             ", neither sRGB (0.45455) nor linear (1); say which with " + option +
                             " linear|srgb");
        }
        return;
    }
    img.encoding = "PNG without colour chunks: sRGB";
}

} // namespace

Image readImage(const std::string& path, EncodingOverride encoding, const char* option,
                const std::vector<std::string>* only) {
    // The file system's reason first: OIIO says only "could not find a format reader" for a
    // missing file or a folder.
    if (const std::string p = fileProblem(path, true); !p.empty()) {
        throw InputError(path + ": " + p);
    }
    ImageReadOptions opt;
    opt.onlyNamedReader = false; // any image a GPU port wrote, whatever its extension says
    opt.type = SampleType::Float;
    DecodedImage d;
    // A float EXR is read by OpenEXR straight into the final array (exr_read.h), its header
    // too, so that the plugin (some 250 libraries, about 0.35 s of CPU to load) is not loaded
    // for it; anything else, and any EXR OpenEXR will not read that way, is decoded as before,
    // which reports the problem.
    std::vector<float> exrValues;
    std::vector<std::string> fileChannels;
    ImageFileInfo h;
    const bool exr = (readExrFloatInfo(path, h) || readImageFileInfo(path, false, h).empty()) &&
                     !h.multiPart && h.width > 0 && h.height > 0 && h.channels > 0 &&
                     h.depth == 1 && h.floating;
    std::vector<std::string> wanted = exr ? h.channelNames : std::vector<std::string>{};
    if (exr && only != nullptr) {
        std::erase_if(wanted, [&](const std::string& c) {
            return std::find(only->begin(), only->end(), c) == only->end();
        });
    }
    if (exr && !wanted.empty() &&
        readExrFloatPixels(path, wanted, h.width, h.height, activeThreadCount(), exrValues)) {
        if (wanted.size() != h.channelNames.size()) {
            fileChannels = h.channelNames;
        }
        d.info = h;
        d.info.channelNames = wanted;
        d.info.channels = static_cast<int>(wanted.size());
    } else {
        std::string refused; // the header's problem, when it is ours and not the decoder's
        const std::string why = decodeImageFile(path, opt, d, [&](const ImageFileInfo& info) {
            if (info.multiPart) {
                refused = "has several parts (subimages); only single-part images can be compared";
            } else if (info.width <= 0 || info.height <= 0 || info.channels <= 0 ||
                       info.depth != 1) {
                refused = "has no 2D pixels to compare";
            }
            return refused;
        });
        if (!why.empty()) {
            throw InputError(path + ": " +
                             (refused.empty() ? "cannot read image: " + oneLine(why) : refused));
        }
    }
    Image img;
    img.file = path;
    img.width = d.info.width;
    img.height = d.info.height;
    img.x0 = d.info.x;
    img.y0 = d.info.y;
    img.fullWidth = d.info.fullWidth > 0 ? d.info.fullWidth : d.info.width;
    img.fullHeight = d.info.fullHeight > 0 ? d.info.fullHeight : d.info.height;
    img.channels = d.info.channelNames;
    img.fileChannels = std::move(fileChannels);
    // Integer formats hold display-encoded values; the reader maps them onto [0, 1] as float.
    img.bits = d.info.floating                       ? 0
               : d.info.stored == SampleType::UInt8  ? 8
               : d.info.stored == SampleType::UInt16 ? 16
                                                     : 32;
    ImageTags tags;
    if (const std::string t = readImageTags(path, tags); !t.empty()) {
        throw InputError(path + ": cannot read its header: " + oneLine(t));
    }
    decideEncoding(img, tags, encoding, option);
    if (const auto it = tags.exrStrings.find("sandref:settings"); it != tags.exrStrings.end()) {
        img.settings = it->second;
    }
    if (!exrValues.empty()) {
        img.values = std::move(exrValues);
    } else {
        // Copied straight from the decoded bytes (no zero fill first), which are then let go.
        const std::size_t count = img.pixels() * img.channels.size();
        const auto* first = reinterpret_cast<const float*>(d.data.data());
        img.values.assign(first, first + count);
        d.data = {};
    }
    if (img.bits == 8 || img.bits == 16) {
        // The reader's own integer-to-float conversion may differ from code / (2^bits - 1) by
        // an ulp; back to the code and through codeValue, so that equal codes compare equal.
        const double top = img.bits == 16 ? 65535.0 : 255.0;
        for (float& v : img.values) {
            v = codeValue(std::round(static_cast<double>(v) * top), img.bits);
        }
    }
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

} // namespace sandref
