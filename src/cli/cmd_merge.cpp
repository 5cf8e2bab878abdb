// `sandref merge`: the region EXRs of one frame (`sandref render --region`) joined into the
// frame's EXR and PNG, bit-identical to a one-process render (docs/regions.md).
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <optional>

#include "cli_common.h"
#include "sandref/core/error.h"
#include "sandref/core/output_files.h"
#include "sandref/core/parallel.h"
#include "sandref/image/exr_read.h"
#include "sandref/image/image_files.h"
#include "sandref/image/image_read.h"
#include "sandref/passes/frame_output.h"

namespace sandref::cli {

namespace {

namespace fs = std::filesystem;

// One part: its file, header and region.
struct Part {
    std::string file;
    ExrHeader header;
    Rect region;
};

std::string windowText(const Rect& r) {
    return "(" + regionText(r) + ")";
}

// The region of a part's sandref:region text, if it is "x0,y0,x1,y1".
std::optional<Rect> regionOf(const std::string& text) {
    try {
        return parseRegion(text);
    } catch (const InputError&) {
        return std::nullopt;
    }
}

Part readPart(const std::string& file) {
    Part p{file, readExrHeader(file), {}};
    const ExrHeader& h = p.header;
    const std::string* region = h.text("sandref:region");
    const std::string* key = h.text("sandref:renderKey");
    if (region == nullptr || key == nullptr || !h.singlePart || !h.displayAtOrigin) {
        throw InputError(file + ": is not a sandref region (no sandref:" +
                         (region == nullptr ? "region" : "renderKey") +
                         " attribute; make the parts with sandref render --region)");
    }
    const std::optional<Rect> r = regionOf(*region);
    if (!r || r->x0 != h.dataWindow.x0 || r->y0 != h.dataWindow.y0 || r->x1 != h.dataWindow.x1 ||
        r->y1 != h.dataWindow.y1 || r->x1 > h.width || r->y1 > h.height) {
        throw InputError(file + ": is not a sandref region (its sandref:region '" + *region +
                         "' is not its data window " + windowText(h.dataWindow) + " inside the " +
                         std::to_string(h.width) + "x" + std::to_string(h.height) + " frame)");
    }
    if (!h.allFloat) {
        throw InputError(file + ": is not a sandref region (a channel is not 32-bit float)");
    }
    p.region = *r;
    return p;
}

// Refuses parts that are not regions of one frame: another renderKey, frame size or channels.
void checkSameFrame(const Part& a, const Part& b) {
    const std::string& ka = *a.header.text("sandref:renderKey");
    const std::string& kb = *b.header.text("sandref:renderKey");
    if (ka != kb) {
        throw InputError(b.file + ": has sandref:renderKey " + kb + " but " + a.file + " has " +
                         ka + " (another scene, settings or sandref version)");
    }
    if (a.header.width != b.header.width || a.header.height != b.header.height) {
        throw InputError(b.file + ": is a region of a " + std::to_string(b.header.width) + "x" +
                         std::to_string(b.header.height) + " frame but " + a.file + " of a " +
                         std::to_string(a.header.width) + "x" + std::to_string(a.header.height) +
                         " one");
    }
    if (a.header.channels != b.header.channels) {
        throw InputError(b.file + ": has other channels than " + a.file);
    }
}

bool overlap(const Rect& a, const Rect& b) {
    return a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
}

// Refuses overlapping parts (naming both) and a frame they do not cover (naming the first pixel
// no part holds, in row order, and how many there are).
void checkCoverage(const std::vector<Part>& parts) {
    for (std::size_t i = 0; i < parts.size(); ++i) {
        for (std::size_t j = i + 1; j < parts.size(); ++j) {
            const Rect &a = parts[i].region, &b = parts[j].region;
            if (overlap(a, b)) {
                const Rect both{std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::min(a.x1, b.x1),
                                std::min(a.y1, b.y1)};
                throw InputError(parts[j].file + ": its region " + windowText(b) +
                                 " overlaps the region " + windowText(a) + " of " + parts[i].file +
                                 " in " + windowText(both));
            }
        }
    }
    const int W = parts[0].header.width, H = parts[0].header.height;
    std::vector<std::uint8_t> covered(static_cast<std::size_t>(W) * static_cast<std::size_t>(H));
    for (const Part& p : parts) {
        for (int y = p.region.y0; y < p.region.y1; ++y) {
            std::fill_n(covered.begin() + static_cast<std::ptrdiff_t>(y) * W + p.region.x0,
                        p.region.width(), std::uint8_t{1});
        }
    }
    const auto first = std::find(covered.begin(), covered.end(), std::uint8_t{0});
    if (first != covered.end()) {
        const auto at = first - covered.begin();
        const auto missing = std::count(covered.begin(), covered.end(), std::uint8_t{0});
        throw InputError(parts[0].file + ": the parts do not cover the " + std::to_string(W) + "x" +
                         std::to_string(H) + " frame: no part holds pixel (" +
                         std::to_string(at % W) + ", " + std::to_string(at / W) + ") (" +
                         std::to_string(missing) + " pixels are missing)");
    }
}

// The PNG beside a part (its path with .png), checked to be the region's size, into the frame's
// 8-bit RGB image.
void stitchPng(const Part& p, int width, std::vector<std::uint8_t>& rgb) {
    const std::string png = fs::path(p.file).replace_extension(".png").string();
    std::error_code ec;
    if (!fs::is_regular_file(png, ec)) {
        throw InputError(png +
                         ": missing: --png stitches the PNG sandref render --region wrote "
                         "beside each part (" +
                         p.file + ")");
    }
    ImageReadOptions opt;
    opt.type = SampleType::UInt8;
    DecodedImage d;
    const std::string why = decodeImageFile(png, opt, d, [&](const ImageFileInfo& info) {
        if (info.width != p.region.width() || info.height != p.region.height() ||
            info.channels != 3 || info.stored != SampleType::UInt8) {
            return "is " + std::to_string(info.width) + "x" + std::to_string(info.height) +
                   " with " + std::to_string(info.channels) +
                   " channels, not the 8-bit RGB image of " + p.file + "'s region " +
                   windowText(p.region);
        }
        return std::string();
    });
    if (!why.empty()) {
        throw InputError(png + ": " + why);
    }
    const std::size_t rw = 3 * static_cast<std::size_t>(p.region.width());
    for (int y = p.region.y0; y < p.region.y1; ++y) {
        std::copy_n(d.data.data() + rw * static_cast<std::size_t>(y - p.region.y0), rw,
                    rgb.data() +
                        3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                             static_cast<std::size_t>(p.region.x0)));
    }
}

} // namespace

void mergeRegionFiles(const std::vector<std::string>& files, const std::string& exr,
                      const std::string& png) {
    if (files.empty()) {
        throw InputError("merge: no parts given");
    }
    checkOutputExtension(exr, ".exr", "the frame's EXR (-o)");
    if (!png.empty()) {
        checkOutputExtension(png, ".png", "the frame's PNG (--png)");
    }
    std::vector<Part> parts;
    for (const std::string& f : files) {
        parts.push_back(readPart(f));
        checkSameFrame(parts.front(), parts.back());
    }
    checkCoverage(parts);
    const ExrHeader& h0 = parts.front().header;
    const int W = h0.width, H = h0.height;
    const std::size_t nc = h0.channels.size();
    const int threads = activeThreadCount();
    std::vector<std::uint8_t> rgb;
    if (!png.empty()) {
        rgb.resize(3 * static_cast<std::size_t>(W) * static_cast<std::size_t>(H));
        for (const Part& p : parts) {
            stitchPng(p, W, rgb);
        }
    }
    std::vector<float> values(nc * static_cast<std::size_t>(W) * static_cast<std::size_t>(H));
    float renderSeconds = 0.0f;
    for (const Part& p : parts) {
        readExrWindow(p.file, h0.channels, W, values.data(), threads);
        for (const ExrAttribute& a : p.header.attributes) {
            if (a.name == "renderTimeSeconds") {
                if (const float* s = std::get_if<float>(&a.value)) {
                    renderSeconds += *s;
                }
            }
        }
    }
    // The parts' header, less the region; the render time is the parts' sum.
    std::vector<ExrAttribute> attributes;
    for (const ExrAttribute& a : h0.attributes) {
        if (a.name == "sandref:region") {
            continue;
        }
        attributes.push_back(a.name == "renderTimeSeconds" ? ExrAttribute{a.name, renderSeconds}
                                                           : a);
    }
    std::vector<ExrChannel> channels;
    for (std::size_t c = 0; c < nc; ++c) {
        channels.push_back({h0.channels[c], values.data() + c, static_cast<int>(nc)});
    }
    OutputSet outs;
    const std::string exrTmp = outs.add(exr);
    const std::string pngTmp = png.empty() ? std::string() : outs.add(png);
    writeExrFile(exrTmp, exr, W, H, channels, attributes, threads, h0.compression);
    if (!png.empty()) {
        writePngFile(pngTmp, png, W, H, rgb.data());
    }
    outs.commit();
}

int runMerge(const std::vector<std::string>& parts, const std::string& exr, const std::string& png,
             bool quiet) {
    mergeRegionFiles(parts, exr, png);
    if (!quiet) {
        std::cout << "wrote " << exr << (png.empty() ? "" : " and " + png) << " (" << parts.size()
                  << " part" << (parts.size() == 1 ? "" : "s") << ")\n";
    }
    return kExitOk;
}

} // namespace sandref::cli
