// EXR and PNG files through OpenImageIO, written with every byte checked (image_write.h). These
// writers know nothing of frames or scenes: the caller names the channels and header attributes
// (passes/frame_output.h maps a rendered frame onto them).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <variant>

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

// writeExrFile interleaves and writes this many scanlines at a time (a multiple of ZIP's 16-line
// blocks), so it holds width * kExrBandRows * channels floats, never a copy of the whole image.
inline constexpr int kExrBandRows = 128;

// Writes `channels` (in this order) as FLOAT + ZIP, single part, scanline, with `attributes` and
// "Software" = "sandref <version>" in the header. A channel named "A" is the alpha channel, one
// named "Z" the depth channel. OpenEXR compresses on `threads` threads (values below 1 mean 1).
// Writes `file` directly (typically a temporary of an OutputSet) and names `display` in errors:
// RenderError "<display>: ..." when `channels` is empty or any write fails.
void writeExrFile(const std::string& file, const std::string& display, int width, int height,
                  std::span<const ExrChannel> channels, std::span<const ExrAttribute> attributes,
                  int threads);

// Writes `rgb` (3 bytes per pixel, row-major, top row first, sRGB-encoded) as an 8-bit RGB PNG
// tagged sRGB, with "Software" = "sandref <version>". Errors as writeExrFile.
void writePngFile(const std::string& file, const std::string& display, int width, int height,
                  const std::uint8_t* rgb);

} // namespace sandref
