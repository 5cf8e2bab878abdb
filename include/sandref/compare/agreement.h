// The GPU agreement figures of spec §12.3 for two renders of one scene (docs/gpu-agreement.md):
// coverage differences, and per layer over the pixels both images cover the fraction of values
// beyond the per-pixel tolerance |test - ref| <= abs + rel |ref| (the rule of spec §12.3, not
// the compare library's idiff rule), the largest error, the mean absolute error over all
// covered values and over the values within the tolerance. One definition for the GL tests
// (tests/unit/gl) and tools/gl_measure.cpp.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "sandref/image/image.h"

namespace sandref::compare {

// A per-value tolerance |test - ref| <= abs + rel |ref| (spec §12.3).
struct Tolerance {
    double abs = 0.0, rel = 0.0;
    [[nodiscard]] bool passes(double ref, double test) const noexcept;
};
inline constexpr Tolerance kStrictTolerance{1e-5, 1e-4}; // every lobe exponent <= 64
inline constexpr Tolerance kLooseTolerance{1e-4, 2e-3};  // a lobe exponent > 64 (glint 512)

// One layer to judge: its channels are "<name>.R/G/B" ("beauty": R, G, B). `tolerance` holds
// for every pixel, except that with `looseWhereSand` a pixel whose reference sandMask is >= 0.5
// is judged by the loose row (the beauty of a frame whose sand materials have a glint lobe).
struct LayerRule {
    std::string name;
    Tolerance tolerance = kStrictTolerance;
    bool looseWhereSand = false;
};

struct LayerAgreement {
    std::string name;
    std::size_t values = 0;   // compared values: pixels both cover x channels
    std::size_t outliers = 0; // values beyond the tolerance
    double maxAbs = 0.0;
    double meanAbs = 0.0;        // over every compared value
    double meanAbsInliers = 0.0; // over the values within the tolerance
    [[nodiscard]] double outlierFraction() const noexcept {
        return values == 0 ? 0.0 : static_cast<double>(outliers) / static_cast<double>(values);
    }
};

struct Agreement {
    std::size_t pixels = 0;
    std::size_t coveredBoth = 0;     // A = 1 in both
    std::size_t coverageDiffers = 0; // A differs
    std::vector<LayerAgreement> layers;
};

// Throws InputError when the sizes differ or a channel a rule names (or "A", or "sandMask" for
// looseWhereSand) is missing from either image.
[[nodiscard]] Agreement measureAgreement(const Image& ref, const Image& test,
                                         const std::vector<LayerRule>& rules);

// The rules for the layer planes `ref` holds of beauty, diffuse, ocean, glint, sparkle and rim:
// glint loose; ocean and sparkle loose when `highExponentOceanSparkle`, else strict; diffuse and
// rim strict; the beauty strict, loose where sand when the image has a glint layer.
[[nodiscard]] std::vector<LayerRule> layerRules(const Image& ref,
                                                bool highExponentOceanSparkle = false);

} // namespace sandref::compare
