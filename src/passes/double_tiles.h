// The double pipeline's tile adapters (docs/accuracy.md, "The double pipeline"): the
// per-thread double windows a tile is resolved and shaded into, a stored float G-buffer's tile
// widened to double, and the rounding of a double tile's G-buffer and position back into the
// frame's float buffers.
#pragma once

#include <cstdint>
#include <vector>

#include "sandref/passes/lighting.h"

namespace sandref::detail {

// The double pipeline's buffers of one thread: the G-buffer and layer buffers of one tile, as
// windows at the tile's position.
struct DoubleTile {
    GBufferT<double> gbuffer;
    LayerBuffersT<double> layers;
};

// Sizes l as the window r of layer buffers with the planes `like` has (keeping its memory).
void sizeLayerWindow(LayerBuffersT<double>& l, const Rect& r, const LayerBuffers& like);

// Sizes t for tile r with the frame's G-buffer planes and layer planes (keeping its memory).
void sizeDoubleTile(DoubleTile& t, const Rect& r, const GBufferLayout& layout,
                    const LayerBuffers& like);

// The shading position of a double layer window, rounded into the frame's position plane
// inside r (when the frame stores one).
void roundPosition(const LayerBuffersT<double>& from, const Rect& r, LayerBuffers& to);

// A stored G-buffer's tile widened to double for the double lighting pass (`sandref relight`
// of a double scene): every present channel of window r copied into `values`, the material ids
// into `material`; the view reads them with r's origin.
struct WidenedTile {
    std::vector<double> values;
    std::vector<std::uint16_t> material;
    LayerBuffersT<double> layers;
};

// The view of tile r of `v` widened into `t`.
[[nodiscard]] GBufferViewT<double> widenTile(const GBufferView& v, const Rect& r, WidenedTile& t);

// The double tile's G-buffer planes and shading position, rounded to float once, into the
// frame's buffers inside r (the G-buffer outputs of the double pipeline).
void roundDoubleTile(const DoubleTile& t, const Rect& r, Frame& frame);

} // namespace sandref::detail
