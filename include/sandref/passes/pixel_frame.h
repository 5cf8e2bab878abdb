// One pixel of a frame, computed from only what its 2x2 quad needs (`sandref probe`): every
// triangle is set up as in the full frame (same ids, same planes), but only the quad is binned,
// rasterized and resolved, only the textures of the materials visible there are prepared, and
// only the pixel is lit and post-processed. The values equal the full frame's bit for bit.
// Bloom spreads light across the image, so with bloom on the whole frame is rendered.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "sandref/core/types.h"
#include "sandref/gbuffer/gbuffer.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/post.h"
#include "sandref/scene/scene.h"

namespace sandref {

// prepareFrame restricted to the pixels of `scissor`: visibility inside it only (elsewhere
// cleared), textures only for the materials of the triangles visible inside it (or, with
// `everyMaterial`, for every material, as prepareFrame).
[[nodiscard]] PreparedFrame prepareFrameFor(const Scene& scene, const Rect& scissor,
                                            RenderStats& stats, bool everyMaterial = false);

struct PixelFrame {
    PreparedFrame prepared; // the pixel-centre view's
    // The pixel-centre view's float G-buffer of the pixel's quad (a window: GBuffer::originX/Y).
    GBuffer gbuffer;
    std::array<float, 4> beauty{};  // the EXR's R, G, B, A
    std::array<float, 3> display{}; // after post, before the sRGB OETF
    std::array<std::uint8_t, 3> srgb8{};
    // The value at the pixel of every channel the frame's EXR holds (exrChannels' names and
    // order): the values `sandref render` writes there, bit for bit.
    std::vector<std::pair<std::string, float>> channels;
    // How they were computed: "quad" (one float view: only the quad), "window" (several
    // samples or double: every view, only inside the quad, RenderOptions::window) or "frame"
    // (bloom: the whole frame).
    std::string method;
};

// Pixel (x, y) (inside the image) of `scene`'s frame, at its samples per pixel and precision;
// `probe` (optional) records its Compose steps as postProcess does (its x, y are the pixel's;
// float post only: the double pipeline's post is not traced).
[[nodiscard]] PixelFrame renderPixel(const Scene& scene, int x, int y,
                                     ComposeProbe* probe = nullptr);

} // namespace sandref
