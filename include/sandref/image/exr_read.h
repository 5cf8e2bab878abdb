// Reading the float pixels of a single-part EXR with OpenEXR directly, straight into one
// interleaved array. OpenImageIO decodes into a buffer of its own and copies; a full-frame EXR of
// every layer is about 0.7 GB, so the copy and the first touch of that second buffer cost more
// than the decoding. OpenEXR decodes blocks of scanlines in parallel on its own thread pool.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "sandref/core/buffer.h"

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

// Some channels of a float EXR, read without OpenImageIO (which `sandref relight` then never
// loads) into a plane set that is not zero-filled first: the decoding threads are the first to
// touch its pages, in parallel.
struct ExrChannelRead {
    int width = 0, height = 0;             // the data window's size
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
