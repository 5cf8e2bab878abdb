// The lossless EXR compressions sandref writes (render.exrCompression, docs/scene-format.md): a
// setting of the scene, carried out by the image module's EXR writer (image/image_files.h).
// Here, below both, so that the scene does not depend on the writer to name it.
#pragma once

#include <cstdint>

namespace sandref {

// Run-length (the renderer's default: the fastest, about half PIZ's CPU time at 1080p with
// every channel, for a file about 1.6x PIZ's), PIZ wavelet (the smallest file), ZIP over
// blocks of 16 scanlines, ZIP per scanline, or none (docs/performance.md, "Start-up and
// output").
enum class ExrCompression : std::uint8_t { Zip, Zips, Piz, None, Rle };

// "zip", "zips", "piz", "none", "rle".
[[nodiscard]] constexpr const char* exrCompressionName(ExrCompression c) noexcept {
    switch (c) {
    case ExrCompression::Zip: return "zip";
    case ExrCompression::Zips: return "zips";
    case ExrCompression::Piz: return "piz";
    case ExrCompression::None: return "none";
    case ExrCompression::Rle: return "rle";
    }
    return "zip";
}

} // namespace sandref
