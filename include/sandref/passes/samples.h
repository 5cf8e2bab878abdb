// The sample positions and weights of render.samplesPerPixel and render.pixelFilter
// (docs/sampling.md). Every pixel uses the same positions: sample s of a frame is one whole
// rasterization with the camera shifted by the sample's offset, as supersampling with a
// jittered projection does on a GPU.
#pragma once

#include <vector>

#include "sandref/scene/scene.h"

namespace sandref {

struct PixelSample {
    double dx = 0.0, dy = 0.0; // offset from the pixel centre in pixels (x right, y down)
    double weight = 1.0;       // filter weight (before normalisation by the sum)
};

// The unit-square positions of n samples (n a power of two, 1 ... 1024), in order: the centre
// for 1, the rotated grid for 4, otherwise the first n points of the Sobol' (0,2)-sequence
// (radical inverse in x, the second Sobol' dimension in y) moved to the centres of their
// 1/(2n) cells, so the n points are a (0, log2 n, 2)-net.
[[nodiscard]] std::vector<DVec2> unitSamplePositions(int n);

// The offsets and weights of a frame's samples: box: the unit positions minus 0.5, weight 1;
// gaussian: the unit positions spread over [-radius, radius]^2, weight g(dx) g(dy) with
// g(t) = exp(-t^2 / (2 sigma^2)) - exp(-radius^2 / (2 sigma^2)), sigma = radius / 2.
[[nodiscard]] std::vector<PixelSample> pixelSamples(int n, const PixelFilter& filter);

// The factor on every quad derivative of a supersampled frame: the spacing of its samples in
// pixels, extent / sqrt(n) with extent 1 (box) or 2 radius (gaussian), at most 1. Texture LOD
// follows the samples, so a map's detail converges instead of being blurred away.
[[nodiscard]] float sampleDerivativeScale(int n, const PixelFilter& filter);

} // namespace sandref
