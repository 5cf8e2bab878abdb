// Float pixels of a single-part EXR through OpenEXR's frame buffer (exr_read.h).
#include "sandref/image/exr_read.h"

#include <algorithm>
#include <cstddef>
#include <exception>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfTestFile.h>
#include <OpenEXR/ImfThreading.h>

namespace sandref {

bool readExrFloatPixels(const std::string& path, const std::vector<std::string>& names, int width,
                        int height, int threads, std::vector<float>& values) {
    values.clear();
    try {
        bool tiled = false, deep = false, multiPart = false;
        if (!Imf::isOpenExrFile(path.c_str(), tiled, deep, multiPart) || deep || multiPart) {
            return false;
        }
        const int want = std::max(1, threads);
        if (Imf::globalThreadCount() != want) {
            Imf::setGlobalThreadCount(want);
        }
        Imf::InputFile file(path.c_str());
        const Imf::Header& h = file.header();
        const Imath::Box2i dw = h.dataWindow();
        if (dw.max.x - dw.min.x + 1 != width || dw.max.y - dw.min.y + 1 != height ||
            names.empty()) {
            return false;
        }
        const Imf::ChannelList& list = h.channels();
        std::size_t stored = 0;
        for (auto it = list.begin(); it != list.end(); ++it) {
            ++stored;
            const Imf::PixelType t = it.channel().type;
            if ((t != Imf::HALF && t != Imf::FLOAT) || it.channel().xSampling != 1 ||
                it.channel().ySampling != 1) {
                return false;
            }
        }
        if (stored != names.size()) {
            return false;
        }
        const std::size_t nc = names.size();
        const std::size_t xs = nc * sizeof(float);
        const std::size_t ys = xs * static_cast<std::size_t>(width);
        values.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * nc);
        // The slices address pixel (x, y) of the data window as base + x * xs + y * ys.
        char* base = reinterpret_cast<char*>(values.data()) -
                     static_cast<std::ptrdiff_t>(dw.min.x) * static_cast<std::ptrdiff_t>(xs) -
                     static_cast<std::ptrdiff_t>(dw.min.y) * static_cast<std::ptrdiff_t>(ys);
        Imf::FrameBuffer fb;
        for (std::size_t c = 0; c < nc; ++c) {
            if (list.findChannel(names[c]) == nullptr) {
                values.clear();
                return false;
            }
            fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xs, ys));
        }
        file.setFrameBuffer(fb);
        if (!file.isComplete()) {
            values.clear();
            return false;
        }
        file.readPixels(dw.min.y, dw.max.y);
        return true;
    } catch (const std::exception&) {
        values.clear();
        return false;
    }
}

} // namespace sandref
