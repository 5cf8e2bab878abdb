// A compared layer's statistics: its summed rows as means, its FLIP, its verdict and reasons
// (docs/compare.md, "Metrics" and "The pass rule"), and the thresholds they are judged by.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "compare_internal.h"
#include "sandref/core/error.h"
#include "sandref/core/parallel.h"
#include "sandref/core/srgb.h"

namespace sandref::compare {

const char* statusName(Status s) noexcept {
    switch (s) {
    case Status::Pass: return "PASS";
    case Status::Warn: return "WARNING";
    case Status::Fail: return "FAIL";
    }
    return "?";
}

namespace {

std::string fmt(double v) {
    char b[64];
    std::snprintf(b, sizeof b, "%.6g", v);
    return b;
}

// The layer's R, G, B, three floats per pixel (every value written, so not zero-filled first).
std::unique_ptr<float[]> rgbPlane(const Image& img, const std::vector<int>& idx, const int rgb[3],
                                  bool decode) {
    const std::size_t n = img.pixels(), nch = img.channels.size();
    auto out = std::make_unique_for_overwrite<float[]>(3 * n);
    std::size_t c[3];
    for (int k = 0; k < 3; ++k) {
        c[k] = static_cast<std::size_t>(idx[static_cast<std::size_t>(rgb[k])]);
    }
    parallelFor(tbb::blocked_range<std::size_t>(0, n, 4096),
                [&](const tbb::blocked_range<std::size_t>& range) {
                    for (std::size_t p = range.begin(); p != range.end(); ++p) {
                        for (std::size_t k = 0; k < 3; ++k) {
                            float v = img.values[p * nch + c[k]];
                            if (!std::isfinite(v)) {
                                v = 0.0f; // NaN/Inf fail the layer anyway; FLIP shows the rest
                            }
                            out[3 * p + k] = decode ? srgbEotf(v) : v;
                        }
                    }
                });
    return out;
}

} // namespace

namespace detail {

// `rgbEqual`: the layer's R, G, B have the same bits in both images at every judged pixel, so
// (with the same encoding) the test's plane is the reference's.
void computeFlip(const Image& ref, const Image& test, const LayerPlan& plan, const int rgb[3],
                 bool rgbEqual, const CompareOptions& opt, LayerStats& ls,
                 std::vector<float>* map) {
    const FlipSettings& fs = opt.flip;
    const bool hdr =
        fs.mode == FlipMode::Hdr || (fs.mode == FlipMode::Auto && !(ref.encoded && test.encoded));
    const std::unique_ptr<float[]> r = rgbPlane(ref, plan.ref, rgb, ref.encoded);
    std::unique_ptr<float[]> tPlane;
    const float* t = r.get();
    if (!rgbEqual || ref.encoded != test.encoded) {
        tPlane = rgbPlane(test, plan.test, rgb, test.encoded);
        // Pixels that are not judged show the reference in both images: they add no error.
        for (std::size_t p = 0; p < opt.judged.size(); ++p) {
            if (opt.judged[p] == 0) {
                std::copy_n(r.get() + 3 * p, 3, tPlane.get() + 3 * p);
            }
        }
        t = tPlane.get();
    }
    FlipStats st;
    st.hdr = hdr;
    std::vector<float> m;
    if (hdr) {
        ExposureRange range;
        if (fs.exposureStart && fs.exposureStop) {
            range.start = *fs.exposureStart;
            range.stop = *fs.exposureStop;
        } else {
            const auto a = autoExposureRange(r.get(), ref.pixels(), fs.toneMapper);
            if (!a) {
                const std::string why = "HDR-FLIP needs an exposure range: the reference's median "
                                        "or largest luminance is 0 (a black background); give "
                                        "--flip-exposure START:STOP";
                if (ls.thresholds.flipMean || ls.thresholds.flipMax) {
                    throw InputError(ref.file + ": layer '" + plan.name + "': " + why);
                }
                ls.notes.push_back("FLIP not computed: " + why);
                return;
            }
            range = *a;
        }
        range.count = fs.exposures > 0
                          ? fs.exposures
                          : static_cast<int>(std::max(2.0f, std::ceil(range.stop - range.start)));
        st.range = range;
        m = hdrFlip(r.get(), t, ref.width, ref.height, fs.ppd, range, fs.toneMapper);
    } else {
        m = ldrFlip(r.get(), t, ref.width, ref.height, fs.ppd);
    }
    st.pooled = poolFlip(m);
    ls.flip = st;
    if (map) {
        *map = std::move(m);
    }
}

void decide(LayerStats& ls) {
    const Thresholds& th = ls.thresholds;
    auto pct = [&](std::size_t k) {
        return ls.values == 0 ? 0.0
                              : 100.0 * static_cast<double>(k) / static_cast<double>(ls.values);
    };
    const std::size_t bad = ls.nanRef + ls.infRef + ls.nanTest + ls.infTest;
    if (bad > 0) {
        ls.reasons.push_back(std::to_string(ls.nanTest) + " NaN and " + std::to_string(ls.infTest) +
                             " Inf values in the test, " + std::to_string(ls.nanRef) + " and " +
                             std::to_string(ls.infRef) + " in the reference");
    }
    // Compared as counts (100 * failed > failpercent * values) so that a boundary given in
    // whole percent is exact.
    if (100.0 * static_cast<double>(ls.failed) > th.failpercent * static_cast<double>(ls.values)) {
        ls.reasons.push_back(std::to_string(ls.failed) + " of " + std::to_string(ls.values) +
                             " values (" + fmt(pct(ls.failed)) +
                             " %) fail, more than --failpercent " + fmt(th.failpercent));
    }
    if (th.inrowMean && ls.within > 0 && !(ls.meanAbsWithin < *th.inrowMean)) {
        ls.reasons.push_back("mean |d| over the " + std::to_string(ls.within) +
                             " values that pass is " + fmt(ls.meanAbsWithin) +
                             ", not below inrow-mean " + fmt(*th.inrowMean));
    }
    if (ls.hardFailed) {
        ls.reasons.push_back("a value differs by more than --hardfail " + fmt(th.hardfail) +
                             (th.hardScalesWithReference ? " * max(1, |ref|)" : ""));
    }
    if (ls.flip && th.flipMean && ls.flip->pooled.mean > *th.flipMean) {
        ls.reasons.push_back("FLIP mean " + fmt(ls.flip->pooled.mean) + " exceeds --flip-mean " +
                             fmt(*th.flipMean));
    }
    if (ls.flip && th.flipMax && static_cast<double>(ls.flip->pooled.max) > *th.flipMax) {
        ls.reasons.push_back("FLIP max " + fmt(static_cast<double>(ls.flip->pooled.max)) +
                             " exceeds --flip-max " + fmt(*th.flipMax));
    }
    if (!ls.reasons.empty()) {
        ls.status = Status::Fail;
        return;
    }
    if (100.0 * static_cast<double>(ls.warned) > th.warnpercent * static_cast<double>(ls.values)) {
        ls.reasons.push_back(std::to_string(ls.warned) + " of " + std::to_string(ls.values) +
                             " values (" + fmt(pct(ls.warned)) + " %) exceed --warn, more than " +
                             "--warnpercent " + fmt(th.warnpercent));
    }
    if (ls.hardWarned) {
        ls.reasons.push_back("a value differs by more than --hardwarn " + fmt(th.hardwarn));
    }
    ls.status = ls.reasons.empty() ? Status::Pass : Status::Warn;
}

void finish(LayerStats& ls, const Acc& a, const std::vector<std::string>& names) {
    ls.failed = a.failed;
    ls.warned = a.warned;
    ls.nanRef = a.nanRef;
    ls.infRef = a.infRef;
    ls.nanTest = a.nanTest;
    ls.infTest = a.infTest;
    ls.hardFailed = a.hardFailed;
    ls.hardWarned = a.hardWarned;
    if (a.finite > 0) {
        ls.meanAbs = a.sumAbs / static_cast<double>(a.finite);
        ls.rmse = std::sqrt(a.sumSq / static_cast<double>(a.finite));
    }
    ls.within = a.within;
    if (a.within > 0) {
        ls.meanAbsWithin = a.sumAbsWithin / static_cast<double>(a.within);
    }
    ls.max = a.max;
    if (a.maxChannel >= 0) {
        ls.max.channel = names[static_cast<std::size_t>(a.maxChannel)];
    }
}

std::string defaultRule(const Thresholds& t) {
    return std::string(t.rule == ValueRule::Row ? "row rule" : "idiff rule") +
           ": a value fails when |d| > " + fmt(t.fail) +
           (t.rule == ValueRule::Row ? " + " : " and |d| > ") + fmt(t.failrelative) +
           " |ref|; a layer fails when more than " + fmt(t.failpercent) +
           " % of its values fail, or on NaN/Inf";
}

} // namespace detail

void ThresholdPatch::applyTo(Thresholds& t) const {
    auto set = [](auto& dst, const auto& src) {
        if (src) {
            dst = *src;
        }
    };
    set(t.fail, fail);
    set(t.failrelative, failrelative);
    set(t.failpercent, failpercent);
    set(t.hardfail, hardfail);
    set(t.warn, warn);
    set(t.warnrelative, warnrelative);
    set(t.warnpercent, warnpercent);
    set(t.hardwarn, hardwarn);
    set(t.hardScalesWithReference, hardScalesWithReference);
    set(t.shift, shift);
    if (flipMean) {
        t.flipMean = flipMean;
    }
    if (flipMax) {
        t.flipMax = flipMax;
    }
    set(t.rule, rule);
    if (inrowMean) {
        t.inrowMean = inrowMean;
    }
    if (where) {
        t.where = where;
    }
}

} // namespace sandref::compare
