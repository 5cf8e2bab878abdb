// The post-processing pass over a whole image (spec §11): the bloom blur and
// Compose (or Copy) per pixel, with the terms of shading/compose.h.
#pragma once

#include <vector>

#include "sandref/shading/compose.h"
#include "sandref/shading/compose_params.h"

namespace sandref {

// Normalised 1D Gaussian weights w[0..r] (w[k] for offsets +-k) of standard deviation sigma
// pixels, r = ceil(3 sigma); computed in double, rounded to float once. sigma <= 0 gives {1}.
[[nodiscard]] std::vector<float> bloomKernel(float sigma);

// strength * separable Gaussian blur of the bright pass, w*h RGB triples in and out.
// Edges clamp to the border pixel. Rows are processed in parallel; every output value is one
// fixed-order sum, so the result does not depend on the thread count.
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

} // namespace sandref
