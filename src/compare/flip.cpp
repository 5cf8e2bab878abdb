// FLIP from the published description (docs/compare.md, "How FLIP is computed"): the error of
// every pixel from the filtered planes, LDR-FLIP, and HDR-FLIP's exposures and tone curves.
// Arithmetic is float, as in the reference implementation, so that means agree to about six
// decimals; every output pixel depends only on its inputs, never on the thread count.
#include "sandref/compare/flip.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "flip_color.h"
#include "flip_filter.h"
#include "sandref/core/parallel.h"

namespace sandref::compare {

using namespace detail; // the colour pipeline and the filters (flip_color.h, flip_filter.h)

namespace {

// body(p) for every pixel index in [0, n), in blocks spread over the threads.
template <typename Body>
void forPixels(std::size_t n, const Body& body) {
    parallelFor(tbb::blocked_range<std::size_t>(0, n, 4096),
                [&](const tbb::blocked_range<std::size_t>& r) {
                    for (std::size_t p = r.begin(); p != r.end(); ++p) {
                        body(p);
                    }
                });
}

// hyabOfFiltered of pixels [0, w) of a row, planes of the reference then of the test.
SANDREF_FLIP_TARGETS
void hyabRow(const float* __restrict y0, const float* __restrict cx0, const float* __restrict cz0,
             const float* __restrict y1, const float* __restrict cx1, const float* __restrict cz1,
             float* __restrict out, int w) {
    const Color k = color();
    for (int x = 0; x < w; ++x) {
        const float a[3] = {y0[x], cx0[x], cz0[x]}, b[3] = {y1[x], cx1[x], cz1[x]};
        out[x] = hyabOfFiltered(k, a, b);
    }
}

// The FLIP error of every pixel p, handed to sink(p, error).
//
// Where the two images are equal, so is everything filtered from them, and the error is exactly
// 0: equal filtered values give a colour distance of 0 and feature differences of 0, and
// 0^(1 - 0) = 0 (clamped inputs are finite unless NaN, and a NaN row is never taken as equal).
// So only the rows within the filters' radius of a row where the images differ are filtered
// (twice the radius for the row passes), and a pixel whose filtered values are equal is given
// 0 without the colour pipeline.
template <typename Sink>
void flipOfLinear(const float* refRgb, const float* testRgb, int w, int h, float ppd,
                  const Sink& sink) {
    const auto W = static_cast<std::size_t>(w);
    const int reach = std::max(csfRadius(ppd), featureRadius(ppd));
    RowSet differs(static_cast<std::size_t>(h), 0);
    parallelFor(0, h, [&](int y) {
        const std::size_t row = static_cast<std::size_t>(y) * W * 3;
        bool d = std::memcmp(refRgb + row, testRgb + row, 3 * W * sizeof(float)) != 0;
        for (std::size_t i = 0; i < 3 * W && !d; ++i) {
            d = std::isnan(refRgb[row + i]);
        }
        differs[static_cast<std::size_t>(y)] = d ? 1 : 0;
    });
    const auto dilate = [&](const RowSet& s) {
        RowSet o(s.size(), 0);
        for (int y = 0; y < h; ++y) {
            if (s[static_cast<std::size_t>(y)] != 0) {
                const int y0 = std::max(0, y - reach), y1 = std::min(h - 1, y + reach);
                std::fill(o.begin() + y0, o.begin() + y1 + 1, std::uint8_t(1));
            }
        }
        return o;
    };
    const RowSet out = dilate(differs), in = dilate(out);
    const Filtered r = filterImage(refRgb, w, h, ppd, true, in, out);
    const Filtered t = filterImage(testRgb, w, h, ppd, true, in, out);
    const float invSqrt2 = 1.0f / std::sqrt(2.0f);
    parallelFor(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& range) {
        std::vector<float> hy(W);
        for (int y = range.begin(); y != range.end(); ++y) {
            const std::size_t row = static_cast<std::size_t>(y) * W;
            if (out[static_cast<std::size_t>(y)] == 0) {
                for (std::size_t p = row; p < row + W; ++p) {
                    sink(p, 0.0f);
                }
                continue;
            }
            // The colour distances of the row first (vectorised), then the powers.
            hyabRow(r.y.get() + row, r.cx.get() + row, r.cz.get() + row, t.y.get() + row,
                    t.cx.get() + row, t.cz.get() + row, hy.data(), w);
            for (std::size_t p = row; p < row + W; ++p) {
                if (r.y[p] == t.y[p] && r.cx[p] == t.cx[p] && r.cz[p] == t.cz[p] &&
                    r.edge[p] == t.edge[p] && r.point[p] == t.point[p]) {
                    sink(p, 0.0f);
                    continue;
                }
                const float dc = remapColor(std::pow(hy[p - row], kQc));
                const float de = std::fabs(r.edge[p] - t.edge[p]),
                            dp = std::fabs(r.point[p] - t.point[p]);
                const float df = std::pow(invSqrt2 * std::max(de, dp), kQf);
                sink(p, std::pow(dc, 1.0f - df));
            }
        }
    });
}

// Tone curves as rationals (c0 x^2 + c1 x + c2) / (c3 x^2 + c4 x + c5). ACES: Narkowicz's fit
// x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14) applied to 0.6 x, cancelling the fit's own
// pre-exposure. Reinhard: x / (1 + x), applied to luminance.
constexpr float kAces[6] = {0.6f * 0.6f * 2.51f, 0.6f * 0.03f, 0.0f,
                            0.6f * 0.6f * 2.43f, 0.6f * 0.59f, 0.14f};
constexpr float kReinhard[6] = {0.0f, 1.0f, 0.0f, 0.0f, 1.0f, 1.0f};

inline float luminance(const float* rgb) {
    return 0.2126f * rgb[0] + 0.7152f * rgb[1] + 0.0722f * rgb[2];
}

// The ACES curve of `count` values, each exposed by m first, clamped to [0, 1].
SANDREF_FLIP_TARGETS
void acesRow(const float* __restrict in, float* __restrict out, std::size_t count, float m) {
    const float* k = kAces;
    for (std::size_t i = 0; i < count; ++i) {
        const float v = in[i] * m;
        out[i] = clamp01((v * v * k[0] + v * k[1] + k[2]) / (v * v * k[3] + v * k[4] + k[5]));
    }
}

#undef SANDREF_FLIP_TARGETS

void toneMap(const float* in, float* out, std::size_t pixels, float exposure, ToneMapper tm) {
    const float m = std::exp2(exposure);
    if (tm == ToneMapper::Aces) {
        // Every channel on its own, in blocks spread over the threads.
        parallelFor(tbb::blocked_range<std::size_t>(0, pixels, 4096),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                        acesRow(in + 3 * r.begin(), out + 3 * r.begin(), 3 * r.size(), m);
                    });
        return;
    }
    forPixels(pixels, [&](std::size_t p) {
        float c[3] = {in[3 * p] * m, in[3 * p + 1] * m, in[3 * p + 2] * m};
        const float s = 1.0f / (1.0f + luminance(c)); // Reinhard, on luminance
        for (float& v : c) {
            v *= s;
        }
        for (int i = 0; i < 3; ++i) {
            out[3 * p + static_cast<std::size_t>(i)] = clamp01(c[i]);
        }
    });
}

} // namespace

std::vector<float> ldrFlip(const float* refRgb, const float* testRgb, int width, int height,
                           float ppd) {
    std::vector<float> out(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
    flipOfLinear(refRgb, testRgb, width, height, ppd, [&](std::size_t p, float e) { out[p] = e; });
    return out;
}

std::optional<ExposureRange> autoExposureRange(const float* refRgb, std::size_t pixels,
                                               ToneMapper tm) {
    // x where the tone curve reaches 0.85: the larger root of
    // (c0 - t c3) x^2 + (c1 - t c4) x + (c2 - t c5) = 0.
    const float* k = tm == ToneMapper::Aces ? kAces : kReinhard;
    const float t = 0.85f;
    const float a = k[0] - t * k[3], b = k[1] - t * k[4], c = k[2] - t * k[5];
    float xMax = 0.0f;
    if (a == 0.0f) {
        xMax = -c / b;
    } else {
        const float h = -0.5f * (b / a);
        xMax = h + std::sqrt(h * h - c / a);
    }
    std::vector<float> lum(pixels);
    float yMax = -std::numeric_limits<float>::infinity();
    for (std::size_t p = 0; p < pixels; ++p) {
        lum[p] = luminance(refRgb + 3 * p);
        yMax = std::max(yMax, lum[p]);
    }
    if (pixels == 0) {
        return std::nullopt;
    }
    // The upper median, zeros included.
    const auto mid = lum.begin() + static_cast<std::ptrdiff_t>(pixels / 2);
    std::nth_element(lum.begin(), mid, lum.end());
    const float yMedian = *mid;
    ExposureRange r;
    r.start = std::log2(xMax / yMax);
    r.stop = std::log2(xMax / yMedian);
    if (!(yMax > 0.0f) || !(yMedian > 0.0f) || !std::isfinite(r.start) || !std::isfinite(r.stop)) {
        return std::nullopt;
    }
    r.count = static_cast<int>(std::max(2.0f, std::ceil(r.stop - r.start)));
    return r;
}

std::vector<float> hdrFlip(const float* refRgb, const float* testRgb, int width, int height,
                           float ppd, const ExposureRange& range, ToneMapper tm,
                           std::vector<float>* exposureIndex) {
    const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    std::vector<float> best(n, 0.0f);
    if (exposureIndex) {
        exposureIndex->assign(n, 0.0f);
    }
    // Equal inputs give an error of exactly 0 at every exposure (equal filtered planes: a colour
    // distance of 0, and 0^(1 - 0) = 0; where a NaN or an infinity spreads, the error is NaN,
    // which never exceeds the running maximum). So a layer the test reproduces bit for bit
    // keeps the maximum's initial 0 and index 0 everywhere, without being filtered.
    if (n == 0 || std::memcmp(refRgb, testRgb, 3 * n * sizeof(float)) == 0) {
        return best;
    }
    const Plane r = plane(3 * n), t = plane(3 * n); // the tone-mapped images
    const int count = std::max(2, range.count);
    const float step = (range.stop - range.start) / static_cast<float>(count - 1);
    for (int i = 0; i < count; ++i) {
        const float c = range.start + static_cast<float>(i) * step;
        toneMap(refRgb, r.get(), n, c, tm);
        toneMap(testRgb, t.get(), n, c, tm);
        const float idx = static_cast<float>(i) / static_cast<float>(count - 1);
        flipOfLinear(r.get(), t.get(), width, height, ppd, [&](std::size_t p, float e) {
            if (e > best[p]) {
                best[p] = e;
                if (exposureIndex) {
                    (*exposureIndex)[p] = idx;
                }
            }
        });
    }
    return best;
}

} // namespace sandref::compare
