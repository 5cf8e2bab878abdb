// EXR and PNG output through OpenImageIO. Files are written under a temporary name in the
// destination folder and renamed into place, so a failed write never leaves a partial file or
// clobbers an existing one.
#pragma once

#include <string>
#include <vector>

#include "sandref/render/renderer.h"

namespace sandref {

// One named EXR channel and where its values come from (plane with `stride` floats per pixel).
struct ExrChannel {
    std::string name;
    const float* plane = nullptr;
    int stride = 1;
};

// The channels a frame provides, in write order: R,G,B,A, Z, N.*, albedo.*, roughness,
// metalness, uv.*, <layer>.R/G/B, Nshade.* (each only when allocated and requested).
[[nodiscard]] std::vector<ExrChannel> exrChannels(const Scene& scene, const Frame& frame);

// Layer names as used in EXR channels and on the command line.
[[nodiscard]] const char* layerName(ELayer l) noexcept;

// FLOAT + ZIP, single part, scanline; header attributes: sandref:version, sandref:scene,
// sandref:sceneSha256, sandref:settings (resolved scene JSON), renderTimeSeconds,
// worldToCamera, worldToNDC, Software. Throws RenderError on failure.
void writeExr(const std::string& path, const Scene& scene, const Frame& frame);

// 8-bit sRGB RGB PNG of frame.srgb8. Throws RenderError on failure.
void writePng(const std::string& path, const Frame& frame);

// Writes `bytes` of an image through a temporary file in the same folder, then renames it.
// `write(tmpPath)` must create the file; on any exception the temporary file is removed.
template <typename F>
void writeAtomically(const std::string& path, F&& write);

} // namespace sandref

#include "sandref/io/image_output_impl.h"
