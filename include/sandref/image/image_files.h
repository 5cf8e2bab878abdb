// EXR and PNG files, written with every byte checked (docs/reliability.md): EXR through
// OpenEXR, PNG through libpng, both straight from the caller's planes. These writers know
// nothing of frames or scenes: the caller names the channels and header attributes
// (passes/frame_output.h maps a rendered frame onto them). Reading images of any format is
// image_read.h.
//
// Neither writer loads OpenImageIO, whose start-up (it links a few hundred libraries) would
// cost more than a whole frame (docs/performance.md, "Start-up and output").
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <variant>

#include "sandref/core/exr_compression.h"
#include "sandref/core/types.h"

namespace sandref {

// One named EXR channel and where its values come from: pixel p (row-major, top row first) is
// plane[p * stride].
struct ExrChannel {
    std::string name;
    const float* plane = nullptr;
    int stride = 1;
};

// A 4x4 matrix attribute (EXR m44f), 16 floats in Imath's row-vector order: element [4 r + c]
// is row r, column c.
using ExrMatrix = std::array<float, 16>;

// One EXR header attribute: a string, a float or a matrix.
struct ExrAttribute {
    std::string name;
    std::variant<std::string, float, ExrMatrix> value;
};

// The zlib level of Zip and Zips: 1, the fastest (the file is lossless at any level; at 1080p
// with every channel it is 0.7 % larger than at the library's default level 4).
inline constexpr int kExrZipLevel = 1;

// Writes `channels` (in this order) as 32-bit float, single part, scanline, with `attributes`
// and "Software" = "sandref <version>" in the header. The display window is width x height; the
// data window is `dataWindow` (empty: the whole image), whose pixel (x, y) is read from
// plane[(y * width + x) * stride] (the planes are whole images either way). OpenEXR compresses
// blocks of scanlines on `threads` threads (values below 1 mean 1). Writes `file` directly
// (typically a temporary of an OutputSet) and names `display` in errors: RenderError "<display>:
// ..." when `channels` is empty or any write fails (the system's reason, e.g. "No space left on
// device", first).
void writeExrFile(const std::string& file, const std::string& display, int width, int height,
                  std::span<const ExrChannel> channels, std::span<const ExrAttribute> attributes,
                  int threads, ExrCompression compression = ExrCompression::Rle,
                  const Rect& dataWindow = {});

// One level of a mipmapped EXR: RGBA float texels, 4 per texel, row-major, top row first.
struct ExrMipLevel {
    int width = 0;
    int height = 0;
    const float* rgba = nullptr;
};

// Writes a tiled RGBA float EXR (64x64 tiles, ZIP) holding `levels` as its mip chain: OpenEXR's
// MIPMAP_LEVELS with ROUND_DOWN, whose level l is max(1, floor(w / 2^l)) x max(1, floor(h / 2^l)),
// down to 1x1. Every level must have exactly that size and the chain must be complete; one level
// writes a ONE_LEVEL tiled file. RenderError "<display>: ..." otherwise and on write errors.
void writeMipmappedExrFile(const std::string& file, const std::string& display,
                           std::span<const ExrMipLevel> levels,
                           std::span<const ExrAttribute> attributes);

// One PNG tEXt chunk.
struct PngText {
    std::string key;
    std::string value;
};

// An image for writePngFile: `channels` (1 grey, 2 grey + alpha, 3 RGB, 4 RGBA) samples of
// `bitDepth` bits (8: bytes, 16: native-endian uint16) per pixel, row-major, top row first,
// alpha unassociated. `srgb` tags the file sRGB (sRGB, gAMA and cHRM chunks); `linear` (with
// srgb false) tags it as linear data with a gAMA chunk of 1.0 (100000) and nothing else; with
// neither the file has no colour chunk.
struct PngImage {
    int width = 0;
    int height = 0;
    int channels = 3;
    int bitDepth = 8;
    const void* pixels = nullptr;
    bool srgb = true;
    bool linear = false;
    std::span<const PngText> text{};
    const char* what = "PNG"; // what errors say could not be written
    int zlibLevel = 3;        // 1 (fastest) to 9 (smallest)
    bool rowFilters = true;   // the Sub and Up row filters, libpng choosing; false: none
};

// Writes `image` with "Software" = "sandref <version>" and its text chunks. Errors as
// writeExrFile.
void writePngFile(const std::string& file, const std::string& display, const PngImage& image);

// The bytes of the PNG file writePngFile would write (for data: URIs). Throws RenderError
// "<display>: ..." on an invalid image or an encoder error.
[[nodiscard]] std::string encodePng(const std::string& display, const PngImage& image);

// An 8-bit sRGB-encoded RGB image (3 bytes per pixel).
void writePngFile(const std::string& file, const std::string& display, int width, int height,
                  const std::uint8_t* rgb);

} // namespace sandref
