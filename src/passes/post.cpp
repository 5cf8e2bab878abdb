// Image-level post-processing: bloom and the per-pixel Compose/Copy pass (spec §11).
#include "sandref/passes/post.h"
#include "sandref/core/parallel.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace sandref {

namespace {

// Largest kernel half-width: bounds the cost of absurd radii (3 sigma of 4096 px would already
// exceed any image this renderer writes).
constexpr int kMaxBloomHalfWidth = 4096;

std::size_t pixelIndex(int x, int y, int w) noexcept {
    return (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
            static_cast<std::size_t>(x)) *
           3;
}

// Runs body(y) for every row y in [0, h), rows in parallel.
template <typename F>
void forEachRow(int h, const F& body) {
    parallelFor(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y) {
            body(y);
        }
    });
}

// One pass of the separable blur: out = scale * sum over k = -r..r of kernel[|k|] * in at the
// neighbour k pixels along x (Horizontal) or y, taps summed in that order, edge pixels
// repeated (clamp to edge). Rows in parallel; every output pixel depends only on `in`.
template <bool Horizontal>
void blurPass(const std::vector<float>& kernel, int w, int h, const float* in, float scale,
              float* out) {
    const int r = static_cast<int>(kernel.size()) - 1;
    forEachRow(h, [&](int y) {
        for (int x = 0; x < w; ++x) {
            float acc[3] = {0.0f, 0.0f, 0.0f};
            for (int k = -r; k <= r; ++k) {
                const int xs = Horizontal ? std::clamp(x + k, 0, w - 1) : x;
                const int ys = Horizontal ? y : std::clamp(y + k, 0, h - 1);
                const float wk = kernel[static_cast<std::size_t>(k < 0 ? -k : k)];
                const std::size_t j = pixelIndex(xs, ys, w);
                acc[0] += wk * in[j];
                acc[1] += wk * in[j + 1];
                acc[2] += wk * in[j + 2];
            }
            // 1 * a == a for every float: the unscaled first pass is the plain sum.
            const std::size_t i = pixelIndex(x, y, w);
            out[i] = scale * acc[0];
            out[i + 1] = scale * acc[1];
            out[i + 2] = scale * acc[2];
        }
    });
}

} // namespace

std::vector<float> bloomKernel(float sigma) {
    if (!(sigma > 0.0f)) {
        return {1.0f}; // no blur: the bright pass is added as it is
    }
    const double s = static_cast<double>(sigma);
    const int r = std::min(static_cast<int>(std::ceil(3.0 * s)), kMaxBloomHalfWidth);
    std::vector<double> wd(static_cast<std::size_t>(r) + 1);
    double sum = 0.0;
    for (int k = 0; k <= r; ++k) {
        const double kd = static_cast<double>(k);
        wd[static_cast<std::size_t>(k)] = std::exp(-kd * kd / (2.0 * s * s));
        sum += (k == 0 ? 1.0 : 2.0) * wd[static_cast<std::size_t>(k)]; // +-k both use w[k]
    }
    std::vector<float> w(wd.size());
    for (std::size_t k = 0; k < wd.size(); ++k) {
        w[k] = static_cast<float>(wd[k] / sum);
    }
    return w;
}

void bloomImage(const BloomParams& b, int w, int h, const float* rgbIn, float* bloomOut) {
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3;
    std::vector<float> bright(n);
    std::vector<float> tmp(n);
    const std::vector<float> kernel = bloomKernel(b.radius);

    forEachRow(h, [&](int y) {
        for (int x = 0; x < w; ++x) {
            const std::size_t i = pixelIndex(x, y, w);
            const Vec3 c = bloomBrightPass(Vec3(rgbIn[i], rgbIn[i + 1], rgbIn[i + 2]), b.threshold);
            bright[i] = c.x;
            bright[i + 1] = c.y;
            bright[i + 2] = c.z;
        }
    });
    // Horizontal pass into tmp, then the vertical pass with the strength.
    blurPass<true>(kernel, w, h, bright.data(), 1.0f, tmp.data());
    blurPass<false>(kernel, w, h, tmp.data(), b.strength, bloomOut);
}

void postProcess(const ComposeParams& p, int w, int h, const float* rgbIn, float* rgbOut,
                 ComposeProbe* probe) {
    if (w <= 0 || h <= 0) {
        return;
    }
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3;
    std::vector<float> bloom;
    if (p.bloom.enabled) {
        bloom.resize(n);
        bloomImage(p.bloom, w, h, rgbIn, bloom.data());
    }
    const bool withBloom = !bloom.empty();
    // The input of the per-pixel step: accumulation value plus bloom (spec §11: bloom first).
    const auto inputAt = [&](std::size_t i) {
        const Vec3 c(rgbIn[i], rgbIn[i + 1], rgbIn[i + 2]);
        return withBloom ? c + Vec3(bloom[i], bloom[i + 1], bloom[i + 2]) : c;
    };

    // The probe is evaluated first, because rgbOut may alias rgbIn.
    if (probe != nullptr) {
        probe->filled = probe->x >= 0 && probe->x < w && probe->y >= 0 && probe->y < h;
        if (probe->filled) {
            const std::size_t i = pixelIndex(probe->x, probe->y, w);
            ComposeTrace<float>& t = probe->trace;
            t = ComposeTrace<float>{};
            t.cIn = Vec3(rgbIn[i], rgbIn[i + 1], rgbIn[i + 2]);
            t.bloom = withBloom ? Vec3(bloom[i], bloom[i + 1], bloom[i + 2]) : Vec3(0.0f);
            const Vec3 c = inputAt(i);
            if (p.enabled) {
                (void)composePixel(c, p, &t);
            } else {
                t.compose = false;
                t.c = c;
                t.c5 = copyPixel(c);
            }
        }
    }

    forEachRow(h, [&](int y) {
        for (int x = 0; x < w; ++x) {
            const std::size_t i = pixelIndex(x, y, w);
            const Vec3 c = inputAt(i);
            const Vec3 o = p.enabled ? composePixel(c, p) : copyPixel(c);
            rgbOut[i] = o.x;
            rgbOut[i + 1] = o.y;
            rgbOut[i + 2] = o.z;
        }
    });
}

} // namespace sandref
