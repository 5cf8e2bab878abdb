// Reading the float pixels of a single-part EXR with OpenEXR directly, straight into one
// interleaved array. OpenImageIO decodes into a buffer of its own and copies; a full-frame EXR of
// every layer is about 0.7 GB, so the copy and the first touch of that second buffer cost more
// than the decoding. OpenEXR decodes blocks of scanlines in parallel on its own thread pool.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "sandref/core/buffer.h"
#include "sandref/core/types.h"
#include "sandref/image/image_files.h"
#include "sandref/image/image_read.h"

namespace sandref {

// Reads the channels `names` of the EXR `path`, whose data window must be width x height and
// whose every channel must be HALF or FLOAT, into `values` (width * height * names.size()
// floats, row-major, top row first, channels in the order of `names`), with up to `threads`
// decoding threads. Returns true on success; false, with `values` empty, for anything else
// (another format, several parts, deep or integer data, a damaged file): the caller then reads
// the file the general way, which reports the problem.
[[nodiscard]] bool readExrFloatPixels(const std::string& path,
                                      const std::vector<std::string>& names, int width, int height,
                                      int threads, std::vector<float>& values);

// What an EXR's header says about its pixels and sandref's attributes (a region render's part,
// docs/regions.md).
struct ExrHeader {
    int width = 0, height = 0; // the display window (the frame); its origin is (0, 0)
    bool displayAtOrigin = true;
    Rect dataWindow;                   // the pixels stored, in display coordinates, half-open
    std::vector<std::string> channels; // as stored (OpenEXR keeps them sorted by name)
    bool allFloat = true;              // every channel 32-bit float, sampled 1x1
    bool singlePart = true;            // one part, scanline or tiled, not deep
    ExrCompression compression = ExrCompression::Rle;
    // The string, float and matrix attributes other than OpenEXR's standard ones and
    // "Software", by name (sorted, as OpenEXR stores them).
    std::vector<ExrAttribute> attributes;
    // The string attribute `name`, or null.
    [[nodiscard]] const std::string* text(const std::string& name) const noexcept;
};

// The header of the EXR `path`; InputError "<path>: cannot read as EXR: <reason>".
[[nodiscard]] ExrHeader readExrHeader(const std::string& path);

// The channels `names` of `path`'s data window into `frame`: names.size() floats per pixel,
// pixel (x, y) of the display window at frame[(y * width + x) * names.size() + c], where width is
// the display window's; the other pixels are left as they are. InputError on a damaged or
// incomplete file.
void readExrWindow(const std::string& path, const std::vector<std::string>& names, int width,
                   float* frame, int threads);

// The names of an EXR's channels in the order OpenImageIO's reader presents them: grouped by
// layer (the name up to and with its last dot), layers in name order; within a layer the
// colour, alpha and depth names first, in a fixed order (R, Red, G, Green, B, Blue, Y, real,
// imag, A, Alpha, AR, RA, AG, GA, AB, BA, Z, Depth, Zback; a layer with X and Y or Z puts X, Y,
// Z after the colours), compared without case, then the others by name. readImage reads EXRs
// without the plugin and must give the channels in the order it always has (docs/compare.md,
// "Inputs and channel matching").
[[nodiscard]] std::vector<std::string> exrPresentationOrder(const std::vector<std::string>& names);

// The header of `path`, as the OpenImageIO plugin describes it (channels in
// exrPresentationOrder), when it is a single-part, non-deep EXR whose channels are all half or
// float, sampled 1x1, and not a luminance-chroma image; false, `info` untouched, for any other
// file, which is then left to the plugin. Reads the header only, without loading the plugin.
[[nodiscard]] bool readExrFloatInfo(const std::string& path, ImageFileInfo& info);

// Some channels of a float EXR, read without OpenImageIO (which `sandref relight` then never
// loads) into a plane set that is not zero-filled first: the decoding threads are the first to
// touch its pages, in parallel.
struct ExrChannelRead {
    int width = 0, height = 0;             // the data window's size
    int x0 = 0, y0 = 0;                    // its origin in the display window
    int fullWidth = 0, fullHeight = 0;     // the display window's size (the frame)
    std::vector<std::string> fileChannels; // every channel of the file (sorted by name)
    std::vector<std::string> channels;     // those read, in the same order
    Buffer<float> values;                  // width * height * channels.size(), pixel by pixel
};

// Reads the channels of the EXR `path` that `wanted` names (at least one) into `out`, under the
// conditions of readExrFloatPixels, with `threads` decoding threads. Returns false, with `out`
// empty, where readExrFloatPixels would, or when the file has none of `wanted`.
[[nodiscard]] bool readExrFloatChannels(const std::string& path,
                                        const std::vector<std::string>& wanted, int threads,
                                        ExrChannelRead& out);

} // namespace sandref
