// A rendered frame as EXR and PNG files: which channels and header attributes a frame and its
// scene give; the files themselves are written by the image module (sandref/image/image_files.h).
// Files are written under a temporary name in the destination folder and renamed into place
// (sandref/core/output_files.h), so a failed write never leaves a partial file or clobbers an
// existing one.
#pragma once

#include <string>
#include <vector>

#include "sandref/image/image_files.h"
#include "sandref/passes/frame.h"

namespace sandref {

// The channels a frame provides, in write order: R,G,B,A, Z, N.*, albedo.*, roughness,
// metalness, uv.*, <layer>.R/G/B, Nshade.*, windowDepth, P.*, materialId, sparkleValue,
// sandMask, compose.R/G/B (each only when allocated and requested).
[[nodiscard]] std::vector<ExrChannel> exrChannels(const Scene& scene, const Frame& frame);

// Layer names as used in EXR channels and on the command line.
[[nodiscard]] const char* layerName(Layer l) noexcept;

// The header attributes of a frame's EXR, in write order: sandref:version, sandref:scene,
// sandref:sceneSha256, sandref:settings (resolved scene JSON), renderTimeSeconds,
// worldToCamera, worldToNDC.
[[nodiscard]] std::vector<ExrAttribute> exrAttributes(const Scene& scene, const Frame& frame);

// What sandref's own renders add to exrAttributes: sandref:renderKey (renderKey(scene), the key
// of the frame's pixels) and, for a region render, sandref:region = "x0,y0,x1,y1" (half-open,
// y from the top; docs/regions.md).
[[nodiscard]] std::vector<ExrAttribute> renderExrAttributes(const Scene& scene, const Frame& frame,
                                                            const Rect& region = {});

// The text of a region attribute, "x0,y0,x1,y1".
[[nodiscard]] std::string regionText(const Rect& r);

// exrChannels and renderExrAttributes through the image module's writeExrFile (FLOAT, the
// scene's compression, single part, scanline, plus the Software attribute), compressed on
// frame.stats.threads threads. With a region, the data window is the region and the display
// window the frame (docs/regions.md).
// writeExrFile writes `file` directly (a temporary of an OutputSet) and names `display` in
// errors; writeExr writes `path` all or nothing on its own. Both throw RenderError on failure
// (every write checked, docs/reliability.md), and when the scene requests no channels.
void writeExrFile(const std::string& file, const std::string& display, const Scene& scene,
                  const Frame& frame, const Rect& region = {});
void writeExr(const std::string& path, const Scene& scene, const Frame& frame);

// 8-bit sRGB RGB PNG of frame.srgb8, in the same two forms; with a region, only its pixels (a
// region-sized PNG).
void writePngFile(const std::string& file, const std::string& display, const Frame& frame,
                  const Rect& region = {});
void writePng(const std::string& path, const Frame& frame);

} // namespace sandref
