// The film of a supersampled or double frame (docs/sampling.md): the double sums every view's
// tiles are added to with the view's filter weight (SampleSums), and their means rounded once
// into the frame's float layer buffers.
#pragma once

#include "sandref/passes/frame.h"

namespace sandref::detail {

// sums (+)= w * (beauty and layers of `layers`) inside `r`, right after the tile is shaded
// (its values are in the cache). Each value's sum is taken in sample order, whatever the
// threads and tiles. `layers` is the frame's buffers (float) or a tile window of the double
// pipeline; the sums are the whole image, `width` pixels wide.
template <typename T>
void addTile(const LayerBuffersT<T>& layers, const Rect& r, int width, SampleSums& sums);

// Sizes the sums for the beauty and the layer planes `layers` has (keeping an earlier frame's
// memory, not filled: the first view stores into them).
void sizeSums(SampleSums& sums, const LayerBuffers& layers);

// layers = sums / wsum, each value rounded to float once. With `keepMeans` (the double
// pipeline, whose post reads them) the sums are replaced by the means as well. With a
// `window`, only its pixels (RenderOptions::window).
void storeSums(SampleSums& sums, double wsum, LayerBuffers& layers, bool keepMeans = false,
               const Rect& window = Rect{});

} // namespace sandref::detail
