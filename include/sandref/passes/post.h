// The post-processing pass over a whole image (spec §11): the bloom blur and
// Compose (or Copy) per pixel, with the terms of shading/compose.h.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "sandref/core/types.h"
#include "sandref/shading/compose.h"
#include "sandref/shading/compose_params.h"

namespace sandref {

// Normalised 1D Gaussian weights w[0..r] (w[k] for offsets +-k) of standard deviation sigma
// pixels, r = ceil(3 sigma); computed in double, rounded to float once. sigma <= 0 gives {1}.
[[nodiscard]] std::vector<float> bloomKernel(float sigma);

// The pixels postProcess reads: R, G, B of pixel i are data[stride * i + 0..2] (stride 3: RGB
// triples; 4: RGBA, e.g. the beauty buffer, whose alpha is ignored). Read by bloomImage and
// postProcess.
template <typename T>
struct PostInputT {
    const T* data = nullptr;
    std::size_t stride = 3;
};
using PostInput = PostInputT<float>;

// The pixels bloom reaches across: its kernel's half-width r = ceil(3 sigma) (bloomKernel's size
// - 1) when bloom is on, else 0. A region's bloom reads the region grown by r (docs/regions.md).
[[nodiscard]] int bloomHalo(const BloomParams& b);

// strength * separable Gaussian blur of the bright pass of w*h pixels read from `in`, into w*h
// RGB triples (bloomOut). Edges clamp to the border pixel. Rows are processed in parallel;
// every output value is one fixed-order sum, so the result does not depend on the thread count.
void bloomImage(const BloomParams& b, int w, int h, const PostInput& in, float* bloomOut);
// The same from w*h RGB triples.
void bloomImage(const BloomParams& b, int w, int h, const float* rgbIn, float* bloomOut);

// A pixel whose Compose (or Copy) steps postProcess should record.
struct ComposeProbe {
    int x = 0, y = 0;
    bool filled = false; // set when (x, y) was inside the image
    ComposeTrace<float> trace;
};

// Image-level post-processing: rgbOut = Compose(rgbIn + bloom) when p.enabled, else
// Copy(rgbIn + bloom); bloom is added only when p.bloom.enabled (in either mode). Both buffers
// hold w*h RGB float triples (row 0 at the top); rgbOut is display-referred linear, before the
// sRGB OETF, and may alias rgbIn.
void postProcess(const ComposeParams& p, int w, int h, const float* rgbIn, float* rgbOut,
                 ComposeProbe* probe = nullptr);

// The same from `in` (any stride; rgbOut may alias in.data only for stride 3, or be null when
// srgb8Out is not), and when srgb8Out is not null also the 8-bit encode of rgbOut into it (3 bytes
// per pixel, encodeSrgb8's values), fused so each row is encoded while it is in the cache. The
// per-pixel pass runs on the dispatched SIMD target (core/simd.h), rows in parallel; the result is
// bit-identical for every target and thread count.
void postProcess(const ComposeParams& p, int w, int h, const PostInput& in, float* rgbOut,
                 std::uint8_t* srgb8Out, ComposeProbe* probe = nullptr);

// The same chain in double (the double pipeline, docs/accuracy.md): bloom and Compose or Copy
// in double lanes from a double image; the display image is rounded to float once, and the 8-bit
// encode reads that float value, as it does in float.
void postProcess(const ComposeParams& p, int w, int h, const PostInputT<double>& in, float* rgbOut,
                 std::uint8_t* srgb8Out);

// postProcess of the pixels `rect` of a w*h image only: `in`, rgbOut and srgb8Out (either may be
// null) address pixel (x, y) at y * w + x, and only rect's pixels of the outputs are written.
// Bloom reads `in` over rect grown by bloomHalo (clamped to the image), which must hold the
// frame's values there. Every written value is bit-identical to postProcess of the whole image
// (docs/regions.md).
void postProcessRect(const ComposeParams& p, int w, int h, const Rect& rect, const PostInput& in,
                     float* rgbOut, std::uint8_t* srgb8Out);
void postProcessRect(const ComposeParams& p, int w, int h, const Rect& rect,
                     const PostInputT<double>& in, float* rgbOut, std::uint8_t* srgb8Out);

} // namespace sandref
