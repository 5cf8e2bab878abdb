// readExrHeader, exrPresentationOrder and readExrWindow (exr_read.h): an EXR's windows, channels
// and attributes, the order the plugin presents its channels in, and its data window's pixels at
// their place in the display window, through OpenEXR.
#include <algorithm>
#include <array>
#include <cstddef>
#include <exception>
#include <span>
#include <string_view>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfMatrixAttribute.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfTestFile.h>
#include <OpenEXR/ImfThreading.h>

#include "exr_internal.h"
#include "sandref/core/error.h"
#include "sandref/image/exr_read.h"

namespace sandref {

namespace {

// The attributes every OpenEXR header has, or that a writer adds by itself.
bool standardAttribute(const std::string& name) {
    static constexpr std::array<const char*, 9> kNames = {
        "channels",         "compression",        "dataWindow",        "displayWindow", "lineOrder",
        "pixelAspectRatio", "screenWindowCenter", "screenWindowWidth", "Software"};
    return std::any_of(kNames.begin(), kNames.end(), [&](const char* n) { return name == n; });
}

ExrCompression compressionOf(Imf::Compression c) {
    switch (c) {
    case Imf::ZIP_COMPRESSION: return ExrCompression::Zip;
    case Imf::ZIPS_COMPRESSION: return ExrCompression::Zips;
    case Imf::PIZ_COMPRESSION: return ExrCompression::Piz;
    case Imf::NO_COMPRESSION: return ExrCompression::None;
    default: return ExrCompression::Rle;
    }
}

// Equal ASCII names, case aside: how OpenImageIO matches the reserved channel names.
bool sameLetters(std::string_view a, std::string_view b) {
    const auto lower = [](char c) {
        return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
    };
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(),
                                              [&](char x, char y) { return lower(x) == lower(y); });
}

// Where the reserved name `suffix` comes in its layer (the list's length for any other name).
template <std::size_t N>
std::size_t reservedRank(std::string_view suffix, const std::array<std::string_view, N>& list) {
    for (std::size_t i = 0; i < N; ++i) {
        if (sameLetters(suffix, list[i])) {
            return i;
        }
    }
    return N;
}

// A channel name split at its last dot: the layer keeps the dot, so "N.X" is layer "N." and
// suffix "X"; `rank` is its place among its layer's names, `index` its place in the input.
struct ChannelName {
    std::string_view layer, suffix;
    std::size_t rank = 0, index = 0;
};

bool hasSuffix(std::span<const ChannelName> names, std::string_view s) {
    return std::any_of(names.begin(), names.end(),
                       [&](const ChannelName& n) { return sameLetters(n.suffix, s); });
}

std::vector<ChannelName> splitChannelNames(const std::vector<std::string>& names) {
    std::vector<ChannelName> out;
    for (std::size_t i = 0; i < names.size(); ++i) {
        const std::string_view n = names[i];
        const std::size_t dot = n.find_last_of('.');
        const bool layered = dot != std::string_view::npos;
        out.push_back({layered ? n.substr(0, dot + 1) : std::string_view{},
                       layered ? n.substr(dot + 1) : n, 0, i});
    }
    return out;
}

} // namespace

bool isLuminanceChroma(const std::vector<std::string>& names) {
    const std::vector<ChannelName> split = splitChannelNames(names);
    return names.size() >= 3 && names.size() <= 4 && hasSuffix(split, "Y") &&
           hasSuffix(split, "BY") && hasSuffix(split, "RY");
}

std::vector<std::string> exrPresentationOrder(const std::vector<std::string>& names) {
    static constexpr std::array<std::string_view, 20> kUsual = {
        "R",     "Red", "G",  "Green", "B",  "Blue", "Y",  "real", "imag",  "A",
        "Alpha", "AR",  "RA", "AG",    "GA", "AB",   "BA", "Z",    "Depth", "Zback"};
    static constexpr std::array<std::string_view, 21> kPositions = {
        "R", "Red",   "G",  "Green", "B",  "Blue", "X",  "Y",  "Z",     "real", "imag",
        "A", "Alpha", "AR", "RA",    "AG", "GA",   "AB", "BA", "Depth", "Zback"};
    std::vector<ChannelName> e = splitChannelNames(names);
    std::sort(e.begin(), e.end(),
              [](const ChannelName& a, const ChannelName& b) { return a.layer < b.layer; });
    for (auto first = e.begin(); first != e.end();) {
        const auto last = std::find_if(
            first, e.end(), [&](const ChannelName& x) { return x.layer != first->layer; });
        const std::span<const ChannelName> layer(first, last);
        const bool positions =
            hasSuffix(layer, "X") && (hasSuffix(layer, "Y") || hasSuffix(layer, "Z"));
        for (auto it = first; it != last; ++it) {
            it->rank =
                positions ? reservedRank(it->suffix, kPositions) : reservedRank(it->suffix, kUsual);
        }
        std::sort(first, last, [](const ChannelName& a, const ChannelName& b) {
            return a.rank != b.rank ? a.rank < b.rank : a.suffix < b.suffix;
        });
        first = last;
    }
    std::vector<std::string> out;
    out.reserve(e.size());
    for (const ChannelName& x : e) {
        out.push_back(names[x.index]);
    }
    return out;
}

const std::string* ExrHeader::text(const std::string& name) const noexcept {
    for (const ExrAttribute& a : attributes) {
        if (a.name == name) {
            return std::get_if<std::string>(&a.value);
        }
    }
    return nullptr;
}

ExrHeader readExrHeader(const std::string& path) {
    ExrHeader out;
    try {
        bool tiled = false, deep = false, multiPart = false;
        if (!Imf::isOpenExrFile(path.c_str(), tiled, deep, multiPart)) {
            throw InputError(path + ": cannot read as EXR: not an OpenEXR file");
        }
        out.singlePart = !deep && !multiPart;
        Imf::InputFile file(path.c_str());
        const Imf::Header& h = file.header();
        const Imath::Box2i disp = h.displayWindow(), data = h.dataWindow();
        out.width = disp.max.x - disp.min.x + 1;
        out.height = disp.max.y - disp.min.y + 1;
        out.displayAtOrigin = disp.min.x == 0 && disp.min.y == 0;
        out.dataWindow = Rect{data.min.x, data.min.y, data.max.x + 1, data.max.y + 1};
        for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
            out.channels.emplace_back(it.name());
            const Imf::Channel& c = it.channel();
            out.allFloat =
                out.allFloat && c.type == Imf::FLOAT && c.xSampling == 1 && c.ySampling == 1;
        }
        out.compression = compressionOf(h.compression());
        for (auto it = h.begin(); it != h.end(); ++it) {
            const std::string name = it.name();
            if (standardAttribute(name)) {
                continue;
            }
            const Imf::Attribute& a = it.attribute();
            if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&a)) {
                out.attributes.push_back({name, s->value()});
            } else if (const auto* f = dynamic_cast<const Imf::FloatAttribute*>(&a)) {
                out.attributes.push_back({name, f->value()});
            } else if (const auto* m = dynamic_cast<const Imf::M44fAttribute*>(&a)) {
                ExrMatrix v{};
                for (int r = 0; r < 4; ++r) {
                    for (int c = 0; c < 4; ++c) {
                        v[static_cast<std::size_t>(4 * r + c)] = m->value()[r][c];
                    }
                }
                out.attributes.push_back({name, v});
            }
        }
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        throw InputError(path + ": cannot read as EXR: " + e.what());
    }
    return out;
}

void readExrWindow(const std::string& path, const std::vector<std::string>& names, int width,
                   float* frame, int threads) {
    try {
        const int want = std::max(1, threads);
        if (Imf::globalThreadCount() != want) {
            Imf::setGlobalThreadCount(want);
        }
        Imf::InputFile file(path.c_str());
        const Imath::Box2i dw = file.header().dataWindow();
        const std::size_t nc = names.size();
        const std::size_t xs = nc * sizeof(float);
        const std::size_t ys = xs * static_cast<std::size_t>(width);
        // Pixel (x, y) of the display window (origin 0, 0) is base + x * xs + y * ys.
        char* base = reinterpret_cast<char*>(frame);
        Imf::FrameBuffer fb;
        for (std::size_t c = 0; c < nc; ++c) {
            fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xs, ys));
        }
        file.setFrameBuffer(fb);
        if (!file.isComplete()) {
            throw InputError(path + ": cannot read as EXR: the file is incomplete");
        }
        file.readPixels(dw.min.y, dw.max.y);
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        throw InputError(path + ": cannot read as EXR: " + e.what());
    }
}

} // namespace sandref
