// EXR and PNG writers on top of writeImageChecked.
#include "sandref/image/image_files.h"

#include <algorithm>
#include <cstddef>

#include <OpenImageIO/imageio.h>

#include "sandref/core/buffer.h"
#include "sandref/core/error.h"
#include "sandref/image/image_write.h"

namespace sandref {

namespace {

const std::string& softwareName() {
    static const std::string name = std::string("sandref ") + SANDREF_VERSION;
    return name;
}

void setAttribute(OIIO::ImageSpec& spec, const ExrAttribute& a) {
    if (const auto* s = std::get_if<std::string>(&a.value)) {
        spec.attribute(a.name, *s);
    } else if (const auto* f = std::get_if<float>(&a.value)) {
        spec.attribute(a.name, *f);
    } else if (const auto* m = std::get_if<ExrMatrix>(&a.value)) {
        spec.attribute(a.name, OIIO::TypeMatrix44, m->data());
    }
}

} // namespace

void writeExrFile(const std::string& file, const std::string& display, int width, int height,
                  std::span<const ExrChannel> channels, std::span<const ExrAttribute> attributes,
                  int threads) {
    if (channels.empty()) {
        throw RenderError(display + ": no channels to write");
    }
    const int nch = static_cast<int>(channels.size());
    OIIO::ImageSpec spec(width, height, nch, OIIO::TypeDesc::FLOAT);
    spec.channelnames.clear();
    for (const ExrChannel& c : channels) {
        spec.channelnames.push_back(c.name);
    }
    spec.alpha_channel = -1;
    spec.z_channel = -1;
    for (int i = 0; i < nch; ++i) {
        if (channels[static_cast<std::size_t>(i)].name == "A") {
            spec.alpha_channel = i;
        } else if (channels[static_cast<std::size_t>(i)].name == "Z") {
            spec.z_channel = i;
        }
    }
    spec.attribute("compression", "zip");
    spec.attribute("Software", softwareName());
    for (const ExrAttribute& a : attributes) {
        setAttribute(spec, a);
    }

    // OpenEXR compresses blocks of 16 scanlines in parallel on its own thread pool.
    OIIO::attribute("threads", std::max(1, threads));
    OIIO::attribute("exr_threads", std::max(1, threads));
    // Interleave a band of scanlines at a time (never the whole image: at 1080p with every
    // channel a full copy would be ~250 MB). A band is a multiple of ZIP's 16-line blocks.
    const int band = std::min(height, kExrBandRows);
    const std::size_t rowValues = static_cast<std::size_t>(width) * channels.size();
    Buffer<float> pixels(rowValues * static_cast<std::size_t>(band));
    writeImageChecked(file, display, "EXR", spec, [&](OIIO::ImageOutput& out) {
        for (int y0 = 0; y0 < height; y0 += band) {
            const int y1 = std::min(height, y0 + band);
            const std::size_t p0 = static_cast<std::size_t>(y0) * static_cast<std::size_t>(width);
            const std::size_t p1 = static_cast<std::size_t>(y1) * static_cast<std::size_t>(width);
            for (std::size_t p = p0; p < p1; ++p) {
                float* dst = pixels.data() + (p - p0) * channels.size();
                for (std::size_t c = 0; c < channels.size(); ++c) {
                    dst[c] = channels[c].plane[p * static_cast<std::size_t>(channels[c].stride)];
                }
            }
            if (!out.write_scanlines(y0, y1, 0, OIIO::TypeDesc::FLOAT, pixels.data())) {
                return false;
            }
        }
        return true;
    });
}

void writePngFile(const std::string& file, const std::string& display, int width, int height,
                  const std::uint8_t* rgb) {
    OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    spec.attribute("Software", softwareName());
    writeImageChecked(file, display, "PNG", spec, [&](OIIO::ImageOutput& out) {
        return out.write_image(OIIO::TypeDesc::UINT8, rgb);
    });
}

} // namespace sandref
