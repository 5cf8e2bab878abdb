// Comparing two images layer by layer (docs/compare.md): channel matching, per-layer error
// statistics, FLIP, and idiff's pass/fail rule with per-layer thresholds.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sandref/compare/flip.h"
#include "sandref/core/buffer.h"
#include "sandref/core/color_ramp.h"
#include "sandref/image/image.h"

namespace sandref::compare {

// How `fail` and `failrelative` combine into a value's test (docs/compare.md, "The pass rule").
enum class ValueRule : std::uint8_t {
    Idiff, // fails when |d| > fail AND |d| > failrelative |ref| (idiff's rule)
    Row,   // fails when |d| > fail + failrelative |ref| (a row of spec §12.3, the profiles')
};

// Other thresholds for the pixels where the reference's `channel` is >= `atLeast` (the beauty
// of sand pixels under a glint lobe: sandMask >= 0.5 takes the loose row).
struct WhereThresholds {
    std::string channel;
    double atLeast = 0.5;
    double fail = 0.0, failrelative = 0.0;
    bool operator==(const WhereThresholds&) const = default;
};

// The thresholds of one layer. A value *fails* when |test - ref| > fail AND
// |test - ref| > failrelative * |ref| (rule Idiff; rule Row: > fail + failrelative |ref|); a
// layer fails when more than failpercent % of its values fail, when one value differs by more
// than hardfail, when either image has a NaN or Inf in it, when the mean |d| over its values
// that pass is not below inrowMean, or when a FLIP limit is exceeded. The warn* options are the
// same test for a warning, which is reported but never changes the outcome. Defaults are idiff's.
struct Thresholds {
    ValueRule rule = ValueRule::Idiff;
    double fail = 1e-6;
    double failrelative = 0.0;
    double failpercent = 0.0;
    double hardfail = std::numeric_limits<double>::infinity();
    double warn = 1e-6;
    double warnrelative = 0.0;
    double warnpercent = 0.0;
    double hardwarn = std::numeric_limits<double>::infinity();
    // hardfail and hardwarn are multiplied by max(1, |ref|): a limit on the relative error of
    // large values (radiance, depth) and on the absolute error of small ones.
    bool hardScalesWithReference = false;
    // A value also passes when a test pixel within `shift` pixels (a square window) matches it.
    int shift = 0;
    std::optional<double> flipMean, flipMax;
    std::optional<double> inrowMean;
    std::optional<WhereThresholds> where;
};

// The per-value tolerance of two implementations or machines on the same frame: libm
// differences in pow / exp2 / log2, amplified by lobe exponents up to 512 (docs/compare.md,
// "Tolerances in the library"). Shared by the golden-image test and the shading tests.
inline constexpr double kPixelAbsTol = 1e-4;
inline constexpr double kPixelRelTol = 2e-3;

// The golden-image profile: a fresh render against reference_images/golden. At most 0.2 % of a
// layer's values may fail, and no value may be off by more than half its magnitude.
inline constexpr Thresholds kGoldenTolerance = [] {
    Thresholds t;
    t.fail = t.warn = kPixelAbsTol;
    t.failrelative = t.warnrelative = kPixelRelTol;
    t.failpercent = t.warnpercent = 0.2;
    t.hardfail = t.hardwarn = 0.5;
    t.hardScalesWithReference = true;
    return t;
}();

// Thresholds given in part (a tolerance file's entry, the options given on a command line).
struct ThresholdPatch {
    std::optional<double> fail, failrelative, failpercent, hardfail;
    std::optional<double> warn, warnrelative, warnpercent, hardwarn;
    std::optional<bool> hardScalesWithReference;
    std::optional<int> shift;
    std::optional<double> flipMean, flipMax;
    std::optional<ValueRule> rule;
    std::optional<double> inrowMean;
    std::optional<WhereThresholds> where;
    void applyTo(Thresholds& t) const;
};

// A tolerance file: {"default": {...}, "layers": {"<layer>": {...}}}, each entry with the keys
// fail, failrelative, failpercent, hardfail, warn, warnrelative, warnpercent, hardwarn,
// hardscale (bool), shift, flip-mean, flip-max, rule ("idiff" or "row"), inrow-mean, where
// ({"channel", "atLeast", "row"} or {"channel", "atLeast", "fail", "failrelative"}) and row
// (a name of the file's "rows"). A profile (compare/profile.h) is a tolerance file with more
// top-level keys; readToleranceFile accepts those keys and ignores them.
struct ToleranceFile {
    ThresholdPatch defaults;
    std::map<std::string, ThresholdPatch> layers;
};
// Throws InputError "<path>: <json path>: <problem>".
[[nodiscard]] ToleranceFile readToleranceFile(const std::string& path);

enum class FlipMode { Off, Auto, Ldr, Hdr };

struct FlipSettings {
    FlipMode mode = FlipMode::Auto; // Auto: LDR-FLIP when both files are display-encoded
    float ppd = kDefaultPpd;
    ToneMapper toneMapper = ToneMapper::Aces;
    std::optional<float> exposureStart, exposureStop; // HDR-FLIP; both or neither
    int exposures = 0;                                // 0: max(2, ceil(stop - start))
};

struct CompareOptions {
    // Layers to compare (names as layerOf() gives them); empty = every channel.
    std::vector<std::string> layers;
    // Reference channels left out of their layers (a profile leaves out A, which its coverage
    // check judges).
    std::vector<std::string> skipChannels;
    // Test channel -> reference channel, for test images that name channels differently.
    std::vector<std::pair<std::string, std::string>> channelMap;
    Thresholds thresholds; // every layer's
    // Applied on top of `thresholds` in order: a patch for one layer (first = its name) or for
    // every layer (first = ""). The profile's entries, then a tolerance file's and the options.
    std::vector<std::pair<std::string, ThresholdPatch>> patches;
    std::map<std::string, ThresholdPatch> layerThresholds; // applied last, per layer
    FlipSettings flip;
    bool keepMaps = false; // fill Report::errorMap / flipMap / diff, LayerStats::failMask
    // With keepMaps, whether Report::diff is filled too (0.7 GB at 1080p with every layer):
    // the heat-map folder and --diff-exr read it; the HTML report needs only the images.
    bool keepDiff = true;
    // The pixels judged (row-major, top-down; nonzero = judged); empty: every pixel. Pixels not
    // judged add to no count or sum, and FLIP sees the reference's values there in both images.
    std::vector<std::uint8_t> judged;
    // Fail when the test's channel A differs from the reference's on more than this many pixels
    // (both images must have A); unset: not checked.
    std::optional<std::size_t> maxCoverageDiffers;
    std::size_t worst = 10;      // Report::worst: the pixels of the largest |d|
    std::size_t topRegions = 10; // RegionSummary::top
    std::string profile, rule;   // copied to the report
};

// The layer a channel belongs to: the name up to its last dot ("diffuse.R" -> "diffuse");
// R, G, B and A -> "beauty"; any other name without a dot is a layer of its own ("Z").
[[nodiscard]] std::string layerOf(const std::string& channel);

// "A=B,C=D" -> {{A,B},{C,D}}; a text without '=' is a JSON file {"A": "B", ...}. Throws
// InputError naming the option (or file) and the problem.
[[nodiscard]] std::vector<std::pair<std::string, std::string>>
parseChannelMap(const std::string& text);

struct ValueAt {
    int x = -1, y = -1;
    std::string channel; // the reference's name
    float ref = 0.0f, test = 0.0f;
    double error = 0.0; // |test - ref|
};

enum class Status { Pass, Warn, Fail };
[[nodiscard]] const char* statusName(Status s) noexcept;

struct FlipStats {
    bool hdr = false;
    ExposureRange range; // HDR only
    FlipPooled pooled;
};

// One 8-connected region of failing pixels of a layer.
struct Region {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0; // bounding box, inclusive, y from the top
    std::size_t pixels = 0;             // failing pixels in the region
    ValueAt worst;                      // its largest failing |test - ref| (first in row order)
    // The pixel at the region's median failing |test - ref| (the lower median; among equal errors
    // the first in row order): a pixel that shows what the region is made of, where the worst
    // pixel of a term bug's region is often a texel flip inside it.
    ValueAt typical;
    std::string probe; // sandref probe --like REF X Y --test TEST at the typical pixel
};
struct RegionSummary {
    std::size_t failingPixels = 0, regions = 0;
    std::size_t isolated = 0; // regions of exactly one pixel (texel flips)
    std::size_t inAreas = 0;  // failing pixels in regions of two pixels or more
    std::size_t largest = 0;  // pixels of the largest region
    std::vector<Region> top;  // the largest first; equal sizes in row order of their first pixel
};

// The 8-connected regions of the nonzero pixels of `fail` (width x height, row-major), the
// `top` largest in RegionSummary::top. `error` (per pixel) picks each region's worst pixel (the
// first in row order on ties) and its typical one (Region::typical): their x, y and error are
// set; the caller fills channel and values.
// One raster scan with union-find on a single thread, so the result is the same for any thread
// count.
[[nodiscard]] RegionSummary findRegions(const std::vector<std::uint8_t>& fail, int width,
                                        int height, const std::vector<float>& error,
                                        std::size_t top);

struct WorstValue {
    std::string layer, channel;
    float ref = 0.0f, test = 0.0f;
};
struct WorstPixel {
    int x = 0, y = 0;
    double error = 0.0; // the largest |test - ref| of the pixel's judged values
    std::string layer, channel;
    bool fails = false;             // one of its values fails
    std::vector<WorstValue> values; // every compared channel's values there
    std::string probe;              // sandref probe --like REF X Y --test TEST
};

struct LayerStats {
    std::string name;
    std::vector<std::string> channels;     // reference names
    std::vector<std::string> testChannels; // the test file's names for them
    std::size_t values = 0, failed = 0, warned = 0;
    std::size_t nanRef = 0, infRef = 0, nanTest = 0, infTest = 0;
    double meanAbs = 0.0, rmse = 0.0;
    double meanAbsWithin = 0.0; // mean |d| over the finite values that pass
    std::size_t within = 0;     // those values
    std::optional<double> psnr; // colour layers: on the tone-mapped 8-bit-range values
    ValueAt max;
    bool hardFailed = false, hardWarned = false;
    std::optional<FlipStats> flip; // layers with R, G, B channels
    Thresholds thresholds;
    Status status = Status::Pass;
    std::vector<std::string> reasons;     // why it failed or warned, one line each
    std::vector<std::string> notes;       // what was not computed, and why
    std::optional<RegionSummary> regions; // when a value fails
    std::vector<std::uint8_t> failMask;   // per pixel, 1 where a value fails (with keepMaps)
    std::vector<float> flipMap;           // the layer's FLIP map (keepMaps, FLIP computed)
};

struct Report {
    std::string ref, test;
    int width = 0, height = 0;
    std::vector<LayerStats> layers;
    LayerStats overall; // every compared value; status = the worst layer's
    Status status = Status::Pass;
    // With keepMaps: per pixel, the largest |test - ref| over the compared channels; the FLIP
    // map of the first layer that has one ("beauty" when compared).
    std::vector<float> errorMap, flipMap;
    std::string flipMapLayer;
    // Signed differences test - ref, per compared channel, pixel by pixel (with keepMaps).
    std::vector<std::string> diffChannels;
    Buffer<float> diff; // in huge pages, not zero-filled before it is written (0.7 GB at 1080p)
    std::vector<WorstPixel> worst; // the CompareOptions::worst pixels of the largest |d|
    std::string profile;           // "" without a profile
    std::string rule;              // one line: what decided
    std::size_t covered = 0;       // pixels judged
    std::optional<std::size_t> coverageDiffers; // pixels whose A differs, when checked
};

// Images compare pixel by pixel only when they hold the same pixels of the same frame: throws
// InputError naming both files and windows when either is a region (isRegion) and their windows
// differ. A region is compared with the same region; a whole frame with the merged regions
// (`sandref merge`, docs/regions.md).
void checkSameWindow(const Image& ref, const Image& test);

// Encodings are never mixed (docs/compare.md, "Encodings"). Throws InputError for an integer
// reference against a float test image, or two integer images of different encodings. For an
// integer test image against a float reference, maps the test's R, G, B onto compose.* (unless
// `opt` has a channel map) and compares the layer compose (unless `opt` names layers), and
// returns true: the reference is then to be replaced by displayCodes(ref, test), after anything
// that reads its float channels (a profile's coverage and switches).
[[nodiscard]] bool reconcileEncodings(const Image& ref, const Image& test, CompareOptions& opt);
// The float image's display values compose.R/G/B encoded as `like`'s codes (8-bit sRGB exactly
// as sandref's PNG writer encodes; linear or 16-bit rounded to the codes). Throws InputError when
// `img` has no compose.* or `like` is neither 8- nor 16-bit.
[[nodiscard]] Image displayCodes(const Image& img, const Image& like);
// --mask FILE: the pixels judged (nonzero) from a one-channel image or its channel A, of the
// reference's size. Throws InputError naming the file otherwise.
[[nodiscard]] std::vector<std::uint8_t> readMask(const std::string& path, const Image& ref);

// Compares `test` with `ref`. Throws InputError (naming the file) on a size mismatch, a channel
// that one image lacks, an unknown layer or an HDR-FLIP exposure range that cannot be derived.
[[nodiscard]] Report compareImages(const Image& ref, const Image& test, const CompareOptions& opt);

// The q-quantile (0 < q <= 1) of `values` by nearest rank: the ceil(q n)-th smallest, 0 when
// there are none (the 99.9th percentile of |d| that `bench --sweep` and tools/frame_accuracy
// report). Reorders `values`.
template <typename T>
[[nodiscard]] T nearestRankQuantile(std::vector<T>& values, double q) {
    if (values.empty()) {
        return T(0);
    }
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
    const std::size_t k = std::clamp<std::size_t>(rank, 1, values.size()) - 1;
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
    return values[k];
}

// Spec §12.3, full renders: compares only the pixels both images cover (channel "A" equal to 1
// in both); every other pixel of `test` takes the reference's values (channels matched by name)
// first, so it neither fails nor adds to an error sum. `covered` is the number of pixels compared;
// a layer's fraction of failing values over them is failed / (covered * channels). Throws
// InputError as compareImages, and when either image has no channel "A".
struct CoveredReport {
    Report report;
    std::size_t covered = 0;
};
[[nodiscard]] CoveredReport compareCovered(const Image& ref, Image test, const CompareOptions& opt);

// Outputs (docs/compare.md, "Outputs"). Each writes `file` (a temporary of an OutputSet) and
// names `display` in errors. Heat maps: compare/heatmap.h.
// EXR (FLOAT, ZIP) of the signed differences, channels named as in the reference.
void writeDiffExr(const std::string& file, const std::string& display, const Report& r);
// The JSON report (schema in docs/compare.md).
[[nodiscard]] std::string reportJson(const Report& r);
// The short table printed on stdout.
[[nodiscard]] std::string reportTable(const Report& r);

// The colour ramp of the heat maps at t in [0, 1], 8-bit sRGB (core/color_ramp.h).
using sandref::heatColor;

} // namespace sandref::compare
