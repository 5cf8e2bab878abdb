// Float pixels of a single-part EXR through OpenEXR's frame buffer, and such a file's header as
// the plugin describes it (exr_read.h).
#include "sandref/image/exr_read.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <memory>
#include <thread>
#include <vector>

#include <sys/mman.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfTestFile.h>
#include <OpenEXR/ImfThreading.h>

#include "exr_internal.h"

namespace sandref {

namespace {

// Asks for transparent huge pages over the whole 2 MB pages of [data, data + bytes) (ignored
// where the kernel does not offer them).
void adviseHugePages(void* data, std::size_t bytes) {
    constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
    const auto first = (reinterpret_cast<std::uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
    const auto last = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kHuge - 1);
    if (last > first) {
        (void)madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
    }
}

// Maps the pages of [data, data + bytes) now, on `threads` threads. The kernel zeroes every
// fresh page on its first touch, which is most of what filling a large new buffer costs; the
// fill std::vector::resize does would leave it all to one thread. (A no-op where the kernel has
// no MADV_POPULATE_WRITE: the fill then maps the pages.)
void prefault(void* data, std::size_t bytes, int threads) {
#ifdef MADV_POPULATE_WRITE
    constexpr std::uintptr_t kPage = 4096;
    const auto first = (reinterpret_cast<std::uintptr_t>(data) + kPage - 1) & ~(kPage - 1);
    const auto last = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kPage - 1);
    if (last <= first || threads < 2) {
        return;
    }
    const std::uintptr_t pages = (last - first) / kPage;
    const auto parts = static_cast<std::uintptr_t>(threads);
    const auto populate = [&](std::uintptr_t i) {
        const std::uintptr_t a = first + pages * i / parts * kPage;
        const std::uintptr_t b = first + pages * (i + 1) / parts * kPage;
        if (b > a) {
            (void)madvise(reinterpret_cast<void*>(a), b - a, MADV_POPULATE_WRITE);
        }
    };
    std::vector<std::thread> pool;
    for (std::uintptr_t i = 1; i < parts; ++i) {
        pool.emplace_back(populate, i);
    }
    populate(0);
    for (std::thread& t : pool) {
        t.join();
    }
#else
    (void)data;
    (void)bytes;
    (void)threads;
#endif
}

// Opens `path` when it is a single-part, non-deep EXR; nullptr otherwise. OpenEXR decodes on
// `threads` threads (0: its pool is left as it is).
std::unique_ptr<Imf::InputFile> openExr(const std::string& path, int threads) {
    bool tiled = false, deep = false, multiPart = false;
    if (!Imf::isOpenExrFile(path.c_str(), tiled, deep, multiPart) || deep || multiPart) {
        return nullptr;
    }
    if (threads > 0 && Imf::globalThreadCount() != threads) {
        Imf::setGlobalThreadCount(threads);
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

bool readExrFloatInfo(const std::string& path, ImageFileInfo& info) {
    try {
        // Only the header is read: the decoding pool is set when the pixels are.
        const std::unique_ptr<Imf::InputFile> file = openExr(path, 0);
        if (!file || !allFloat(file->header().channels())) {
            return false;
        }
        const Imf::Header& h = file->header();
        std::vector<std::string> names;
        bool allHalf = true;
        for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
            allHalf = allHalf && it.channel().type == Imf::HALF;
            names.emplace_back(it.name());
        }
        if (names.empty() || isLuminanceChroma(names)) {
            return false;
        }
        const Imath::Box2i disp = h.displayWindow(), data = h.dataWindow();
        ImageFileInfo r;
        r.width = data.max.x - data.min.x + 1;
        r.height = data.max.y - data.min.y + 1;
        r.x = data.min.x - disp.min.x;
        r.y = data.min.y - disp.min.y;
        r.fullWidth = disp.max.x - disp.min.x + 1;
        r.fullHeight = disp.max.y - disp.min.y + 1;
        r.depth = 1;
        r.channels = static_cast<int>(names.size());
        r.channelNames = exrPresentationOrder(names);
        r.stored = allHalf ? SampleType::Half : SampleType::Float;
        r.floating = true;
        r.multiPart = false;
        info = std::move(r);
        return true;
    } catch (const std::exception&) {
        return false;
    }
}

bool readExrFloatPixels(const std::string& path, const std::vector<std::string>& names, int width,
                        int height, int threads, std::vector<float>& values) {
    values.clear();
    try {
        const std::unique_ptr<Imf::InputFile> file = openExr(path, std::max(1, threads));
        if (!file) {
            return false;
        }
        const Imath::Box2i dw = file->header().dataWindow();
        if (dw.max.x - dw.min.x + 1 != width || dw.max.y - dw.min.y + 1 != height ||
            names.empty() || !allFloat(file->header().channels())) {
            return false;
        }
        const std::size_t count =
            static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * names.size();
        // Allocated first, its pages mapped on the decoding threads, then zero-filled: a full
        // frame of every layer is hundreds of MB, and in 2 MB pages instead of 4 kB ones that
        // costs a few hundred page faults instead of some hundred thousand.
        values.reserve(count);
        adviseHugePages(values.data(), count * sizeof(float));
        prefault(values.data(), count * sizeof(float), std::max(1, threads));
        values.resize(count);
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
        const std::unique_ptr<Imf::InputFile> file = openExr(path, std::max(1, threads));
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
        const Imath::Box2i disp = h.displayWindow();
        out.x0 = dw.min.x - disp.min.x;
        out.y0 = dw.min.y - disp.min.y;
        out.fullWidth = disp.max.x - disp.min.x + 1;
        out.fullHeight = disp.max.y - disp.min.y + 1;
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
