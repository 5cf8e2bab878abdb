// The windows and encodings of a comparison's two images (docs/compare.md, "Encodings") and the
// masks of the pixels judged: what every client of the compare library gets the same way.
#include <cmath>

#include "sandref/compare/compare.h"
#include "sandref/core/error.h"
#include "sandref/core/math.h"
#include "sandref/core/srgb.h"

namespace sandref::compare {

void checkSameWindow(const Image& ref, const Image& test) {
    if (!ref.isRegion() && !test.isRegion()) {
        return; // whole images: their sizes are checked where they are compared
    }
    if (windowText(ref) != windowText(test)) {
        throw InputError(test.file + ": holds " + windowText(test) + " but the reference " +
                         ref.file + " holds " + windowText(ref) +
                         "; compare the same window (sandref merge joins regions into the frame)");
    }
}

bool reconcileEncodings(const Image& ref, const Image& test, CompareOptions& opt) {
    if (ref.bits != 0 && test.bits == 0) {
        throw InputError(ref.file +
                         ": an integer reference cannot be compared with the float image " +
                         test.file + "; give the float image as the reference");
    }
    if (ref.bits != 0 && ref.encoded != test.encoded) {
        throw InputError(test.file + ": is " + test.encoding + " but the reference " + ref.file +
                         " is " + ref.encoding +
                         "; say which is right with --test-encoding or --ref-encoding");
    }
    const bool codes = ref.bits == 0 && test.bits != 0;
    if (codes) {
        if (opt.channelMap.empty()) {
            for (const char* c : {"R", "G", "B"}) {
                if (test.channelIndex(c) >= 0) {
                    opt.channelMap.emplace_back(c, std::string("compose.") + c);
                }
            }
        }
        if (opt.layers.empty()) {
            opt.layers = {"compose"};
        }
    }
    return codes;
}

// An integer (display-encoded) image against a float one: the float image's display values
// compose.R/G/B, encoded as `like` is (sRGB: encodeSrgb8Value, the PNG writer's encode; linear:
// rounded to its codes), so that codes are compared with codes. Throws when it has none.
Image displayCodes(const Image& img, const Image& like) {
    const char* names[3] = {"compose.R", "compose.G", "compose.B"};
    int c[3];
    for (int k = 0; k < 3; ++k) {
        c[k] = img.channelIndex(names[k]);
        if (c[k] < 0) {
            throw InputError(img.file + ": has no display values compose.R/G/B, which the " +
                             std::to_string(like.bits) + "-bit image " + like.file + " (" +
                             like.encoding +
                             ") is compared with; render it with compose in render.outputs");
        }
    }
    if (like.bits != 8 && like.bits != 16) {
        throw InputError(like.file + ": " + std::to_string(like.bits) +
                         "-bit integer images cannot be compared with a float image (8 or 16)");
    }
    Image out;
    out.file = img.file;
    out.width = img.width;
    out.height = img.height;
    out.channels = {names[0], names[1], names[2]};
    out.encoded = like.encoded;
    out.bits = like.bits;
    out.encoding = std::string("compose.* encoded as ") + (like.encoded ? "sRGB" : "linear") + " " +
                   std::to_string(like.bits) + "-bit codes";
    out.settings = img.settings;
    const double top = like.bits == 8 ? 255.0 : 65535.0;
    const std::size_t nc = img.channels.size();
    out.values.resize(3 * img.pixels());
    for (std::size_t p = 0; p < img.pixels(); ++p) {
        for (std::size_t k = 0; k < 3; ++k) {
            const float x = img.values[p * nc + static_cast<std::size_t>(c[k])];
            double code = 0.0;
            if (like.encoded && like.bits == 8) {
                code = encodeSrgb8Value(x); // the PNG writer's encode, byte for byte
            } else {
                const double v = static_cast<double>(sat(x));
                code = std::floor(top * (like.encoded ? srgbOetf(v) : v) + 0.5);
            }
            out.values[3 * p + k] = codeValue(code, like.bits);
        }
    }
    return out;
}

// --mask FILE: one channel, or the channel A; nonzero = judged.
std::vector<std::uint8_t> readMask(const std::string& path, const Image& ref) {
    const Image m = readImage(path);
    int c = m.channels.size() == 1 ? 0 : m.channelIndex("A");
    if (c < 0) {
        throw InputError(path + ": a mask has one channel or a channel A (it has " +
                         std::to_string(m.channels.size()) + " and no A)");
    }
    if (m.width != ref.width || m.height != ref.height) {
        throw InputError(path + ": the mask is " + std::to_string(m.width) + "x" +
                         std::to_string(m.height) + " but the reference " + ref.file + " is " +
                         std::to_string(ref.width) + "x" + std::to_string(ref.height));
    }
    std::vector<std::uint8_t> judged(m.pixels());
    for (std::size_t p = 0; p < m.pixels(); ++p) {
        judged[p] = m.values[p * m.channels.size() + static_cast<std::size_t>(c)] != 0.0f ? 1 : 0;
    }
    return judged;
}

} // namespace sandref::compare
