// FLIP, the perceptual error metric of Andersson et al. (LDR-FLIP, HPG 2020; HDR-FLIP, EG 2021),
// implemented from the published algorithm (docs/compare.md, "FLIP"). Inputs are linear RGB,
// interleaved, three floats per pixel; outputs are per-pixel errors in [0, 1].
#pragma once

#include <cstddef>
#include <numbers>
#include <optional>
#include <vector>

namespace sandref::compare {

// Pixels per degree of visual angle for a 0.7 m wide, 3840 pixel wide screen seen from 0.7 m:
// distance * (pixels / width) * pi / 180, FLIP's default viewing condition (~67.02).
inline constexpr float kDefaultPpd =
    static_cast<float>(0.7 * (3840.0 / 0.7) * std::numbers::pi / 180.0);

enum class ToneMapper { Aces, Reinhard };

// The exposures HDR-FLIP evaluates: `count` stops from `start` to `stop`, both included.
struct ExposureRange {
    float start = 0.0f, stop = 0.0f;
    int count = 0;
};

struct FlipPooled {
    double mean = 0.0;
    float weightedMedian = 0.0f, weightedQ1 = 0.0f, weightedQ3 = 0.0f;
    float min = 0.0f, max = 0.0f;
};

// LDR-FLIP of two linear RGB images in [0, 1] (values outside are clamped), `pixels` =
// width * height. Returns the error map, row by row.
[[nodiscard]] std::vector<float> ldrFlip(const float* refRgb, const float* testRgb, int width,
                                         int height, float ppd);

// The exposure range HDR-FLIP derives from the reference: from where the brightest pixel, to
// where the median pixel reaches 0.85 after the tone curve. Empty when it is not finite (a
// reference whose median or maximum luminance is 0, e.g. a black background): the range must
// then be given explicitly.
[[nodiscard]] std::optional<ExposureRange> autoExposureRange(const float* refRgb,
                                                             std::size_t pixels, ToneMapper tm);

// HDR-FLIP: LDR-FLIP of the two images exposed by 2^c, tone-mapped and clamped, for every
// exposure c of `range` (count >= 2), keeping each pixel's maximum. `exposureIndex`, when given,
// receives the normalised index (0..1) of the exposure that gave the maximum.
[[nodiscard]] std::vector<float> hdrFlip(const float* refRgb, const float* testRgb, int width,
                                         int height, float ppd, const ExposureRange& range,
                                         ToneMapper tm,
                                         std::vector<float>* exposureIndex = nullptr);

// Mean, min, max and the error-weighted quartiles: the errors are sorted and each weighted by
// itself; the p-quantile is the first error where the running sum exceeds p * total.
[[nodiscard]] FlipPooled poolFlip(const std::vector<float>& map);

// The pieces, exposed for tests: the FLIP colour distance of two constant colours (linear RGB
// in [0, 1]) after the Hunt adjustment, HyAB^0.7 and the remap to [0, 1].
[[nodiscard]] float flipColorError(const float ref[3], const float test[3]);
// The cube root CIELAB's f(t) takes in FLIP (positive, normal, finite x): the same bits as
// glibc's cbrtf, in operations a loop over pixels vectorises.
[[nodiscard]] float flipCubeRoot(float x);

} // namespace sandref::compare
