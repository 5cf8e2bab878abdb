// FLIP's filters (flip_filter.cpp): each image's colour planes filtered by the contrast
// sensitivity functions and its feature magnitudes (edges and points), on a set of rows.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace sandref::compare::detail {

// Feature detector: Gaussian width in degrees, exponent of the feature difference.
constexpr float kFeatureWidthDeg = 0.082f, kQf = 0.5f;

// A plane of w*h floats, left uninitialised: every value is written before it is read.
using Plane = std::unique_ptr<float[]>;
Plane plane(std::size_t n);

// The row loops of FLIP are compiled for these CPU targets. Each lane does the scalar
// operations of its own pixel, so every target gives the same bits (no FMA: the build contracts
// nothing); the wider targets only do more pixels at once.
#define SANDREF_FLIP_TARGETS __attribute__((target_clones("avx512f", "avx2", "default")))

// The rows a filter computes: rows[y] != 0, or every row when `rows` is empty.
using RowSet = std::vector<std::uint8_t>;

// One image's planes after the colour and feature filters.
struct Filtered {
    Plane y, cx, cz;   // CSF-filtered YyCxCz
    Plane edge, point; // feature magnitudes
};

// The radii of the colour filters and of the feature filters at `ppd`.
int csfRadius(float ppd);
int featureRadius(float ppd);

// The filtered planes on the rows of `out` (every row when empty); `in` must hold every row
// within the filters' radius of those (the rows the row passes compute).
Filtered filterImage(const float* rgb, int w, int h, float ppd, bool clampInput, const RowSet& in,
                     const RowSet& out);

} // namespace sandref::compare::detail
