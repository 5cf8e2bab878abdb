// readExrHeader and readExrWindow (exr_read.h): an EXR's windows, channels and attributes, and
// its data window's pixels at their place in the display window, through OpenEXR.
#include <algorithm>
#include <array>
#include <cstddef>
#include <exception>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfMatrixAttribute.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfTestFile.h>
#include <OpenEXR/ImfThreading.h>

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

} // namespace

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
