// Comparing two images (compare.h): one walk over the pixels judges every value of every
// layer, then each layer is finished and the report assembled (regions, worst pixels, maps).
#include "sandref/compare/compare.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <memory>
#include <new>
#include <string_view>

#include "compare_internal.h"
#include "sandref/core/error.h"
#include "sandref/core/math.h"
#include "sandref/core/parallel.h"
#include "sandref/core/srgb.h"

namespace sandref::compare {

using namespace detail; // the steps of compareImages in layer_plan.cpp and layer_stats.cpp

namespace {

inline bool exceeds(double d, double absTol, double relTol, float ref, ValueRule rule) {
    const double r = relTol * static_cast<double>(std::fabs(ref));
    return rule == ValueRule::Row ? d > absTol + r : d > absTol && d > r;
}

// The display value used for PSNR: encoded files as they are, linear values clamped and
// sRGB-encoded (the PNG tone map of `sandref render` without Compose).
inline double ldrValue(float v, bool encoded) {
    const float c = sat(v);
    return encoded ? static_cast<double>(c) : static_cast<double>(srgbOetf(c));
}

// A path for a shell command line: quoted when it holds anything but safe characters.
std::string shellWord(const std::string& s) {
    const bool safe = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) != 0 ||
               std::string_view("/._-+=:,@%").find(c) != std::string_view::npos;
    });
    if (safe) {
        return s;
    }
    std::string q = "'";
    for (const char c : s) {
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    }
    return q + "'";
}

// The probe of one pixel of the pair (docs/probe.md).
std::string probeCommand(const std::string& ref, const std::string& test, int x, int y) {
    return "sandref probe --like " + shellWord(ref) + " " + std::to_string(x) + " " +
           std::to_string(y) + " --test " + shellWord(test);
}

// n zeroed values from calloc: the pages of a large array are mapped only when first written,
// so the failure masks of a layer without failures cost nothing.
template <typename T>
class ZeroedArray {
public:
    ZeroedArray() = default;
    explicit ZeroedArray(std::size_t n)
        : mData(static_cast<T*>(std::calloc(std::max<std::size_t>(n, 1), sizeof(T)))) {
        if (!mData) {
            throw std::bad_alloc();
        }
    }
    T& operator[](std::size_t i) noexcept { return mData[i]; }
    const T& operator[](std::size_t i) const noexcept { return mData[i]; }
    [[nodiscard]] const T* get() const noexcept { return mData.get(); }
    [[nodiscard]] std::vector<T> vector(std::size_t n) const { return {get(), get() + n}; }

private:
    struct Free {
        void operator()(T* p) const noexcept { std::free(p); }
    };
    std::unique_ptr<T[], Free> mData;
};

// One layer's comparison: its settings, per-row sums and per-pixel failures.
struct LayerWork {
    const LayerPlan* plan = nullptr;
    LayerStats ls;
    Thresholds th;
    std::size_t base = 0; // index of its first channel in the report's list of every channel
    // The channel that selects the `where` thresholds (-1: none) and its image.
    int whereChannel = -1;
    const Image* whereImage = nullptr;
    std::size_t whereStride = 0;
    std::size_t nc = 0;
    int rgb[3] = {-1, -1, -1};
    bool color = false;
    std::vector<std::uint8_t> isRgb; // per channel of the plan: one of rgb

    // Per pixel: a value fails; the largest failing |d| and its channel (index into the plan).
    ZeroedArray<std::uint8_t> failMask;
    ZeroedArray<float> failErr;
    ZeroedArray<std::uint8_t> failChannel;
    std::vector<Acc> rows;
};

} // namespace

Report compareImages(const Image& ref, const Image& test, const CompareOptions& opt) {
    checkSameWindow(ref, test);
    if (ref.width != test.width || ref.height != test.height) {
        throw InputError(test.file + ": is " + std::to_string(test.width) + "x" +
                         std::to_string(test.height) + " but the reference " + ref.file + " is " +
                         std::to_string(ref.width) + "x" + std::to_string(ref.height));
    }
    const std::vector<LayerPlan> plans = planLayers(ref, test, opt);
    Report rep;
    rep.ref = ref.file;
    rep.test = test.file;
    rep.width = ref.width;
    rep.height = ref.height;
    rep.profile = opt.profile;
    rep.rule = opt.rule.empty() ? defaultRule(opt.thresholds) : opt.rule;
    const int W = ref.width, H = ref.height;
    const std::size_t n = ref.pixels(), rch = ref.channels.size(), tch = test.channels.size();
    const bool masked = !opt.judged.empty();
    if (masked && opt.judged.size() != n) {
        throw InputError(ref.file + ": the mask has " + std::to_string(opt.judged.size()) +
                         " pixels, the image " + std::to_string(n));
    }
    const auto judged = [&](std::size_t p) { return !masked || opt.judged[p] != 0; };
    rep.covered =
        masked ? static_cast<std::size_t>(std::count_if(opt.judged.begin(), opt.judged.end(),
                                                        [](std::uint8_t v) { return v != 0; }))
               : n;
    // Per pixel, over every layer: the largest |d| of a judged value (-1: none), and where.
    std::vector<float> pixErr(n, -1.0f);
    std::vector<std::uint16_t> pixChannel(n, 0); // index into allNames
    std::vector<std::uint8_t> pixFails(n, 0);
    Acc all;
    std::vector<std::string> allNames;
    std::vector<std::pair<std::size_t, std::size_t>> allIdx; // (ref, test) channel per name
    // Every layer is set up first, then one walk over the pixels compares them all (each block of
    // pixels is read from memory once, not once per layer), then each layer is finished in
    // order. A layer whose setup throws ends the setup; its error is thrown after the layers
    // before it are finished (their FLIP may throw first), as when layers were walked one by one.
    std::vector<LayerWork> work;
    std::exception_ptr setupError;
    const auto setupLayer = [&](const LayerPlan& plan) {
        LayerWork w;
        w.plan = &plan;
        w.whereImage = &ref;
        LayerStats& ls = w.ls;
        ls.name = plan.name;
        ls.thresholds = opt.thresholds;
        for (const auto& [layer, patch] : opt.patches) {
            if (layer.empty() || layer == plan.name) {
                patch.applyTo(ls.thresholds);
            }
        }
        if (const auto it = opt.layerThresholds.find(plan.name); it != opt.layerThresholds.end()) {
            it->second.applyTo(ls.thresholds);
        }
        w.th = ls.thresholds;
        const Thresholds& th = w.th;
        w.base = allNames.size();
        for (std::size_t k = 0; k < plan.ref.size(); ++k) {
            ls.channels.push_back(ref.channels[static_cast<std::size_t>(plan.ref[k])]);
            ls.testChannels.push_back(test.channels[static_cast<std::size_t>(plan.test[k])]);
            allIdx.emplace_back(static_cast<std::size_t>(plan.ref[k]),
                                static_cast<std::size_t>(plan.test[k]));
        }
        allNames.insert(allNames.end(), ls.channels.begin(), ls.channels.end());
        // The channel that selects the `where` thresholds: the reference's, else the test's (a
        // relit reference has no G-buffer planes; the test's are those it was relit from).
        if (th.where) {
            w.whereChannel = ref.channelIndex(th.where->channel);
            if (w.whereChannel < 0) {
                w.whereImage = &test;
                w.whereChannel = test.channelIndex(th.where->channel);
            }
            if (w.whereChannel < 0) {
                throw InputError(ref.file + ": has no channel '" + th.where->channel +
                                 "' (nor has " + test.file + "), which the thresholds of layer '" +
                                 plan.name + "' read");
            }
        }
        w.whereStride = w.whereImage->channels.size();
        w.nc = plan.ref.size();
        ls.values = rep.covered * w.nc;
        w.color = isColorLayer(ref, plan, w.rgb);
        w.isRgb.assign(w.nc, 0);
        for (const int k : w.rgb) {
            if (w.color) {
                w.isRgb[static_cast<std::size_t>(k)] = 1;
            }
        }
        w.failMask = ZeroedArray<std::uint8_t>(n);
        w.failErr = ZeroedArray<float>(n);
        w.failChannel = ZeroedArray<std::uint8_t>(n);
        w.rows.resize(static_cast<std::size_t>(H));
        return w;
    };
    for (const LayerPlan& plan : plans) {
        try {
            work.push_back(setupLayer(plan));
        } catch (...) {
            setupError = std::current_exception();
            break;
        }
    }
    // Each layer's sums of a row run over x in order, block after block, so they are the sums
    // of a walk of that layer alone; per pixel the layers come in order, as pixErr needs.
    const auto walk = [&](LayerWork& L, int y, int x0, int x1) {
        const Thresholds& th = L.th;
        const LayerPlan& plan = *L.plan;
        const int whereChannel = L.whereChannel;
        const Image* whereImage = L.whereImage;
        const std::size_t whereStride = L.whereStride, nc = L.nc, base = L.base;
        const bool color = L.color;
        ZeroedArray<std::uint8_t>& failMask = L.failMask;
        ZeroedArray<float>& failErr = L.failErr;
        ZeroedArray<std::uint8_t>& failChannel = L.failChannel;
        Acc& a = L.rows[static_cast<std::size_t>(y)];
        for (int x = x0; x < x1; ++x) {
            const std::size_t p = static_cast<std::size_t>(y) * static_cast<std::size_t>(W) +
                                  static_cast<std::size_t>(x);
            if (!judged(p)) {
                continue;
            }
            double fail = th.fail, failrel = th.failrelative, warn = th.warn,
                   warnrel = th.warnrelative;
            if (whereChannel >= 0 &&
                static_cast<double>(
                    whereImage->values[p * whereStride + static_cast<std::size_t>(whereChannel)]) >=
                    th.where->atLeast) {
                fail = warn = th.where->fail;
                failrel = warnrel = th.where->failrelative;
            }
            for (std::size_t k = 0; k < nc; ++k) {
                const auto ci = static_cast<std::size_t>(plan.ref[k]);
                const auto ti = static_cast<std::size_t>(plan.test[k]);
                const float r = ref.values[p * rch + ci], v = test.values[p * tch + ti];
                const bool same =
                    std::bit_cast<std::uint32_t>(r) == std::bit_cast<std::uint32_t>(v);
                const bool rf = std::isfinite(r);
                if (same && rf) {
                    // The general steps below with |d| = 0, less those that add 0 to a sum or
                    // cannot change anything: no NaN or Inf, no square, no shift (the window's
                    // best |d| is at most this 0), no larger failing |d|.
                    if (0.0f > pixErr[p]) {
                        pixErr[p] = 0.0f;
                        pixChannel[p] = static_cast<std::uint16_t>(base + k);
                    }
                    ++a.finite;
                    if (a.maxChannel < 0) {
                        a.max = {x, y, "", r, v, 0.0};
                        a.maxChannel = static_cast<int>(k);
                    }
                    const double scale = th.hardScalesWithReference
                                             ? std::max(1.0, static_cast<double>(std::fabs(r)))
                                             : 1.0;
                    const bool fails = exceeds(0.0, fail, failrel, r, th.rule);
                    a.failed += fails ? 1u : 0u;
                    a.warned += exceeds(0.0, warn, warnrel, r, th.rule) ? 1u : 0u;
                    a.hardFailed = a.hardFailed || 0.0 > th.hardfail * scale;
                    a.hardWarned = a.hardWarned || 0.0 > th.hardwarn * scale;
                    if (fails) {
                        failMask[p] = 1;
                        pixFails[p] = 1;
                    } else {
                        ++a.within;
                    }
                    continue;
                }
                a.rgbDiffers = a.rgbDiffers || (!same && L.isRgb[k] != 0);
                const bool vf = std::isfinite(v);
                a.nanRef += std::isnan(r) ? 1u : 0u;
                a.infRef += std::isinf(r) ? 1u : 0u;
                a.nanTest += std::isnan(v) ? 1u : 0u;
                a.infTest += std::isinf(v) ? 1u : 0u;
                const float e0 =
                    rf && vf ? std::fabs(v - r) : std::numeric_limits<float>::infinity();
                if (e0 > pixErr[p]) {
                    pixErr[p] = e0;
                    pixChannel[p] = static_cast<std::uint16_t>(base + k);
                }
                if (!rf || !vf) {
                    ++a.failed;
                    ++a.warned;
                    failMask[p] = 1;
                    pixFails[p] = 1;
                    if (!(failErr[p] >= e0)) {
                        failErr[p] = e0;
                        failChannel[p] = static_cast<std::uint8_t>(k);
                    }
                    continue;
                }
                const double d0 = static_cast<double>(e0);
                a.sumAbs += d0;
                a.sumSq += d0 * d0;
                // Equal values add 0 to the sum of squares: their sRGB encodings are not needed.
                if (color && v != r) {
                    const double e = ldrValue(v, test.encoded) - ldrValue(r, ref.encoded);
                    a.sumSqLdr += e * e;
                }
                ++a.finite;
                if (a.maxChannel < 0 || d0 > a.max.error) {
                    a.max = {x, y, "", r, v, d0};
                    a.maxChannel = static_cast<int>(k);
                }
                // With a shift radius, the best-matching test value in the window around the
                // pixel stands for it (the window includes the pixel itself).
                double d = d0;
                if (th.shift > 0 &&
                    exceeds(d, std::min(fail, warn), std::min(failrel, warnrel), r, th.rule)) {
                    for (int dy = -th.shift; dy <= th.shift; ++dy) {
                        for (int dx = -th.shift; dx <= th.shift; ++dx) {
                            const int xx = x + dx, yy = y + dy;
                            if (xx < 0 || yy < 0 || xx >= W || yy >= H) {
                                continue;
                            }
                            const std::size_t q =
                                static_cast<std::size_t>(yy) * static_cast<std::size_t>(W) +
                                static_cast<std::size_t>(xx);
                            const float vq = test.values[q * tch + ti];
                            if (std::isfinite(vq)) {
                                d = std::min(d, static_cast<double>(std::fabs(vq - r)));
                            }
                        }
                    }
                }
                const double scale = th.hardScalesWithReference
                                         ? std::max(1.0, static_cast<double>(std::fabs(r)))
                                         : 1.0;
                const bool fails = exceeds(d, fail, failrel, r, th.rule);
                a.failed += fails ? 1u : 0u;
                a.warned += exceeds(d, warn, warnrel, r, th.rule) ? 1u : 0u;
                a.hardFailed = a.hardFailed || d > th.hardfail * scale;
                a.hardWarned = a.hardWarned || d > th.hardwarn * scale;
                if (fails) {
                    failMask[p] = 1;
                    pixFails[p] = 1;
                    if (e0 > failErr[p]) {
                        failErr[p] = e0;
                        failChannel[p] = static_cast<std::uint8_t>(k);
                    }
                } else {
                    a.sumAbsWithin += d0;
                    ++a.within;
                }
            }
        }
    };
    constexpr int kBlock = 64; // pixels: a block of both images stays in the first-level cache
    parallelFor(0, H, [&](int y) {
        for (int x0 = 0; x0 < W; x0 += kBlock) {
            const int x1 = std::min(W, x0 + kBlock);
            for (LayerWork& L : work) {
                walk(L, y, x0, x1);
            }
        }
    });
    // The regions of the failing layers, each a single-threaded scan, side by side.
    std::vector<std::optional<RegionSummary>> regions(work.size());
    parallelFor(std::size_t(0), work.size(), [&](std::size_t li) {
        LayerWork& w = work[li];
        const bool failed =
            std::any_of(w.rows.begin(), w.rows.end(), [](const Acc& a) { return a.failed > 0; });
        if (failed) {
            const std::vector<float> failErr(w.failErr.get(), w.failErr.get() + n);
            regions[li] = findRegions(w.failMask.vector(n), W, H, failErr, opt.topRegions);
        }
    });
    for (std::size_t li = 0; li < work.size(); ++li) {
        LayerWork& w = work[li];
        const LayerPlan& plan = *w.plan;
        LayerStats& ls = w.ls;
        const bool color = w.color;
        Acc la;
        for (const Acc& a : w.rows) {
            la.add(a);
        }
        finish(ls, la, ls.channels);
        if (color && la.finite > 0) {
            const double mse = la.sumSqLdr / static_cast<double>(la.finite);
            ls.psnr =
                mse > 0.0 ? 10.0 * std::log10(1.0 / mse) : std::numeric_limits<double>::infinity();
        }
        if (color && opt.flip.mode != FlipMode::Off) {
            computeFlip(ref, test, plan, w.rgb, !la.rgbDiffers, opt, ls,
                        opt.keepMaps ? &ls.flipMap : nullptr);
            if (!ls.flipMap.empty() && (rep.flipMap.empty() || plan.name == "beauty")) {
                rep.flipMap = ls.flipMap;
                rep.flipMapLayer = plan.name;
            }
        }
        decide(ls);
        if (la.failed > 0) {
            RegionSummary rs = std::move(*regions[li]);
            // A region pixel's failing channel (the one of its largest failing |d|) and values.
            const auto fill = [&](ValueAt& v) {
                const std::size_t p = static_cast<std::size_t>(v.y) * static_cast<std::size_t>(W) +
                                      static_cast<std::size_t>(v.x);
                const std::size_t k = w.failChannel[p];
                v.channel = ls.channels[k];
                v.ref = ref.values[p * rch + static_cast<std::size_t>(plan.ref[k])];
                v.test = test.values[p * tch + static_cast<std::size_t>(plan.test[k])];
            };
            for (Region& g : rs.top) {
                fill(g.worst);
                fill(g.typical);
                g.probe = probeCommand(ref.file, test.file, g.typical.x, g.typical.y);
            }
            ls.regions = std::move(rs);
        }
        if (opt.keepMaps) {
            ls.failMask = w.failMask.vector(n);
        }
        // The overall maximum names its channel; keep the channel's index in allNames.
        if (la.maxChannel >= 0) {
            la.maxChannel += static_cast<int>(w.base);
        }
        all.add(la);
        rep.overall.values += ls.values;
        if (ls.status == Status::Fail ||
            (ls.status == Status::Warn && rep.status == Status::Pass)) {
            rep.status = ls.status;
        }
        rep.layers.push_back(std::move(ls));
    }
    if (setupError) {
        std::rethrow_exception(setupError);
    }
    rep.overall.name = "overall";
    rep.overall.channels = allNames;
    finish(rep.overall, all, allNames);
    rep.overall.thresholds = opt.thresholds;
    for (const LayerStats& ls : rep.layers) {
        for (const std::string& why : ls.reasons) {
            rep.overall.reasons.push_back(ls.name + ": " + why);
        }
    }
    if (opt.maxCoverageDiffers) {
        const int ar = ref.channelIndex("A");
        int at = -1;
        for (std::size_t c = 0; c < allNames.size(); ++c) {
            if (allNames[c] == "A") {
                at = static_cast<int>(allIdx[c].second);
            }
        }
        if (at < 0) {
            at = test.channelIndex("A");
        }
        if (ar < 0 || at < 0) {
            throw InputError((ar < 0 ? ref.file : test.file) +
                             ": has no channel A, so its coverage cannot be checked");
        }
        std::size_t differ = 0;
        for (std::size_t p = 0; p < n; ++p) {
            differ += ref.values[p * rch + static_cast<std::size_t>(ar)] !=
                              test.values[p * tch + static_cast<std::size_t>(at)]
                          ? 1u
                          : 0u;
        }
        rep.coverageDiffers = differ;
        if (differ > *opt.maxCoverageDiffers) {
            rep.status = Status::Fail;
            rep.overall.reasons.push_back("coverage: A differs on " + std::to_string(differ) +
                                          " pixels, more than " +
                                          std::to_string(*opt.maxCoverageDiffers));
        }
    }
    rep.overall.status = rep.status;
    // The worst pixels: the largest |d| of a judged value, each pixel once, first in row order
    // on ties.
    std::vector<std::size_t> order;
    for (std::size_t p = 0; p < n; ++p) {
        if (pixErr[p] >= 0.0f) {
            order.push_back(p);
        }
    }
    const std::size_t k = std::min(opt.worst, order.size());
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k), order.end(),
                      [&](std::size_t a, std::size_t b) {
                          return pixErr[a] != pixErr[b] ? pixErr[a] > pixErr[b] : a < b;
                      });
    for (std::size_t i = 0; i < k; ++i) {
        const std::size_t p = order[i];
        WorstPixel w;
        w.x = static_cast<int>(p % static_cast<std::size_t>(W));
        w.y = static_cast<int>(p / static_cast<std::size_t>(W));
        w.error = static_cast<double>(pixErr[p]);
        w.channel = allNames[pixChannel[p]];
        w.fails = pixFails[p] != 0;
        for (std::size_t c = 0; c < allNames.size(); ++c) {
            WorstValue v;
            v.channel = allNames[c];
            v.layer = layerOf(v.channel);
            v.ref = ref.values[p * rch + allIdx[c].first];
            v.test = test.values[p * tch + allIdx[c].second];
            if (c == pixChannel[p]) {
                w.layer = v.layer;
            }
            w.values.push_back(v);
        }
        // The layer as compared (a channel of "beauty" is R, G, B or A).
        for (const LayerStats& ls : rep.layers) {
            if (std::find(ls.channels.begin(), ls.channels.end(), w.channel) != ls.channels.end()) {
                w.layer = ls.name;
            }
        }
        w.probe = probeCommand(ref.file, test.file, w.x, w.y);
        rep.worst.push_back(std::move(w));
    }
    if (opt.keepMaps) {
        rep.errorMap.assign(n, 0.0f);
        for (std::size_t p = 0; p < n; ++p) {
            rep.errorMap[p] = std::max(pixErr[p], 0.0f);
        }
        rep.diffChannels = allNames;
        const std::size_t dc = opt.keepDiff ? rep.diffChannels.size() : 0;
        resizeForOverwrite(rep.diff, n * dc); // every value written below, in parallel
        parallelFor(std::size_t(0), dc > 0 ? n : 0, [&](std::size_t p) {
            for (std::size_t c = 0; c < dc; ++c) {
                rep.diff[p * dc + c] =
                    test.values[p * tch + allIdx[c].second] - ref.values[p * rch + allIdx[c].first];
            }
        });
    }
    return rep;
}

CoveredReport compareCovered(const Image& ref, Image test, const CompareOptions& opt) {
    checkSameWindow(ref, test);
    const int ar = ref.channelIndex("A");
    const int at = test.channelIndex("A");
    if (ar < 0 || at < 0) {
        throw InputError((ar < 0 ? ref.file : test.file) +
                         ": has no channel A, so its coverage is unknown");
    }
    if (ref.width != test.width || ref.height != test.height) {
        return {compareImages(ref, test, opt), 0}; // throws the size mismatch
    }
    const std::size_t nr = ref.channels.size(), nt = test.channels.size();
    std::vector<int> fromRef(nt); // the reference's index of each test channel (by name), or -1
    for (std::size_t c = 0; c < nt; ++c) {
        fromRef[c] = ref.channelIndex(test.channels[c]);
    }
    CoveredReport out;
    for (std::size_t p = 0; p < ref.pixels(); ++p) {
        if (ref.values[p * nr + static_cast<std::size_t>(ar)] == 1.0f &&
            test.values[p * nt + static_cast<std::size_t>(at)] == 1.0f) {
            ++out.covered;
            continue;
        }
        for (std::size_t c = 0; c < nt; ++c) {
            if (fromRef[c] >= 0) {
                test.values[p * nt + c] = ref.values[p * nr + static_cast<std::size_t>(fromRef[c])];
            }
        }
    }
    out.report = compareImages(ref, test, opt);
    return out;
}

} // namespace sandref::compare
