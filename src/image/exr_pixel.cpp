// readExrPixel (image/exr_pixel.h): the header and one scanline of an EXR through OpenEXR.
#include "sandref/image/exr_pixel.h"

#include <exception>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfStringAttribute.h>

#include "sandref/core/error.h"

namespace sandref {

const std::string* ExrPixel::attribute(const std::string& name) const noexcept {
    for (const auto& [k, v] : text) {
        if (k == name) {
            return &v;
        }
    }
    return nullptr;
}

ExrPixel readExrPixel(const std::string& path, int x, int y) {
    ExrPixel out;
    try {
        Imf::InputFile in(path.c_str());
        const Imf::Header& h = in.header();
        const Imath::Box2i dw = h.dataWindow(), disp = h.displayWindow();
        out.width = dw.max.x - dw.min.x + 1;
        out.height = dw.max.y - dw.min.y + 1;
        for (auto it = h.begin(); it != h.end(); ++it) {
            if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute())) {
                out.text.emplace_back(it.name(), s->value());
            }
        }
        for (auto c = h.channels().begin(); c != h.channels().end(); ++c) {
            out.channels.emplace_back(c.name());
        }
        if (x < 0) {
            return out;
        }
        // (x, y) is a pixel of the display window (the frame); a region's file (a data window
        // inside it, docs/regions.md) holds only some of them.
        const int fx = disp.min.x + x, fy = disp.min.y + y;
        if (dw != disp && (fx < dw.min.x || fx > dw.max.x || fy < dw.min.y || fy > dw.max.y)) {
            throw InputError(path + ": pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                             ") is not in the pixels (" + std::to_string(dw.min.x - disp.min.x) +
                             ", " + std::to_string(dw.min.y - disp.min.y) + ")-(" +
                             std::to_string(dw.max.x + 1 - disp.min.x) + ", " +
                             std::to_string(dw.max.y + 1 - disp.min.y) + ") this region holds");
        }
        if (dw == disp && (x >= out.width || y < 0 || y >= out.height)) {
            throw InputError(path + ": pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                             ") is outside the " + std::to_string(out.width) + "x" +
                             std::to_string(out.height) + " image");
        }
        // One row per channel, its origin the scanline read.
        const std::size_t w = static_cast<std::size_t>(out.width);
        std::vector<float> rows(out.channels.size() * w, 0.0f);
        Imf::FrameBuffer fb;
        for (std::size_t k = 0; k < out.channels.size(); ++k) {
            fb.insert(out.channels[k],
                      Imf::Slice::Make(Imf::FLOAT, rows.data() + k * w, Imath::V2i(dw.min.x, fy),
                                       out.width, 1, sizeof(float), sizeof(float) * w));
        }
        in.setFrameBuffer(fb);
        in.readPixels(fy, fy);
        for (std::size_t k = 0; k < out.channels.size(); ++k) {
            out.values.push_back(rows[k * w + static_cast<std::size_t>(fx - dw.min.x)]);
        }
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        throw InputError(path + ": cannot read as EXR: " + e.what());
    }
    return out;
}

} // namespace sandref
