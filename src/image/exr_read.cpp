// Float pixels of a single-part EXR through OpenEXR's frame buffer (exr_read.h).
#include "sandref/image/exr_read.h"

#include <algorithm>
#include <cstddef>
#include <exception>
#include <memory>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfTestFile.h>
#include <OpenEXR/ImfThreading.h>

namespace sandref {

namespace {

// Opens `path` when it is a single-part, non-deep EXR; nullptr otherwise. OpenEXR decodes on
// `threads` threads.
std::unique_ptr<Imf::InputFile> openExr(const std::string& path, int threads) {
    bool tiled = false, deep = false, multiPart = false;
    if (!Imf::isOpenExrFile(path.c_str(), tiled, deep, multiPart) || deep || multiPart) {
        return nullptr;
    }
    const int want = std::max(1, threads);
    if (Imf::globalThreadCount() != want) {
        Imf::setGlobalThreadCount(want);
    }
    return std::make_unique<Imf::InputFile>(path.c_str());
}

// Whether every channel, read or not, is one this reader decodes: a file with another is read
// the general way, which reports or converts it.
bool allFloat(const Imf::ChannelList& list) {
    for (auto it = list.begin(); it != list.end(); ++it) {
        const Imf::PixelType t = it.channel().type;
        if ((t != Imf::HALF && t != Imf::FLOAT) || it.channel().xSampling != 1 ||
            it.channel().ySampling != 1) {
            return false;
        }
    }
    return true;
}

// Decodes the channels `names` of `file` (a width x height data window) into `values`, which
// holds width * height * names.size() floats. False when a name is not in the file or the file
// is incomplete.
bool decodeInto(Imf::InputFile& file, const std::vector<std::string>& names, int width,
                float* values) {
    const Imath::Box2i dw = file.header().dataWindow();
    const std::size_t nc = names.size();
    const std::size_t xs = nc * sizeof(float);
    const std::size_t ys = xs * static_cast<std::size_t>(width);
    // The slices address pixel (x, y) of the data window as base + x * xs + y * ys.
    char* base = reinterpret_cast<char*>(values) -
                 static_cast<std::ptrdiff_t>(dw.min.x) * static_cast<std::ptrdiff_t>(xs) -
                 static_cast<std::ptrdiff_t>(dw.min.y) * static_cast<std::ptrdiff_t>(ys);
    Imf::FrameBuffer fb;
    for (std::size_t c = 0; c < nc; ++c) {
        if (file.header().channels().findChannel(names[c]) == nullptr) {
            return false;
        }
        fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xs, ys));
    }
    file.setFrameBuffer(fb);
    if (!file.isComplete()) {
        return false;
    }
    file.readPixels(dw.min.y, dw.max.y);
    return true;
}

} // namespace

bool readExrFloatPixels(const std::string& path, const std::vector<std::string>& names, int width,
                        int height, int threads, std::vector<float>& values) {
    values.clear();
    try {
        const std::unique_ptr<Imf::InputFile> file = openExr(path, threads);
        if (!file) {
            return false;
        }
        const Imath::Box2i dw = file->header().dataWindow();
        if (dw.max.x - dw.min.x + 1 != width || dw.max.y - dw.min.y + 1 != height ||
            names.empty() || !allFloat(file->header().channels())) {
            return false;
        }
        values.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
                      names.size());
        if (!decodeInto(*file, names, width, values.data())) {
            values.clear();
            return false;
        }
        return true;
    } catch (const std::exception&) {
        values.clear();
        return false;
    }
}

bool readExrFloatChannels(const std::string& path, const std::vector<std::string>& wanted,
                          int threads, ExrChannelRead& out) {
    out = ExrChannelRead{};
    try {
        const std::unique_ptr<Imf::InputFile> file = openExr(path, threads);
        if (!file) {
            return false;
        }
        const Imf::Header& h = file->header();
        if (!allFloat(h.channels())) {
            return false;
        }
        const Imath::Box2i dw = h.dataWindow();
        out.width = dw.max.x - dw.min.x + 1;
        out.height = dw.max.y - dw.min.y + 1;
        for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
            out.fileChannels.emplace_back(it.name());
            if (std::find(wanted.begin(), wanted.end(), out.fileChannels.back()) != wanted.end()) {
                out.channels.push_back(out.fileChannels.back());
            }
        }
        if (out.width <= 0 || out.height <= 0 || out.channels.empty()) {
            out = ExrChannelRead{};
            return false;
        }
        resizeForOverwrite(out.values, static_cast<std::size_t>(out.width) *
                                           static_cast<std::size_t>(out.height) *
                                           out.channels.size());
        if (!decodeInto(*file, out.channels, out.width, out.values.data())) {
            out = ExrChannelRead{};
            return false;
        }
        return true;
    } catch (const std::exception&) {
        out = ExrChannelRead{};
        return false;
    }
}

} // namespace sandref
