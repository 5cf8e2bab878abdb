// Float pixels of a single-part EXR through OpenEXR's frame buffer (exr_read.h).
#include "sandref/image/exr_read.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <thread>
#include <vector>

#include <sys/mman.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfTestFile.h>
#include <OpenEXR/ImfThreading.h>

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

} // namespace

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
        const std::size_t count =
            static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * nc;
        // Allocated first, its pages mapped on the decoding threads, then zero-filled: a full
        // frame of every layer is hundreds of MB, and in 2 MB pages instead of 4 kB ones that
        // costs a few hundred page faults instead of some hundred thousand.
        values.reserve(count);
        adviseHugePages(values.data(), count * sizeof(float));
        prefault(values.data(), count * sizeof(float), want);
        values.resize(count);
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
