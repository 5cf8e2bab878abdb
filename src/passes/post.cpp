// Image-level post-processing: bloom and the per-pixel Compose/Copy pass (spec §11). The
// per-pixel pass runs on SIMD vectors (shading/compose-inl.h, core/srgb-inl.h), compiled for
// every target and dispatched at run time (docs/performance.md, "Post (SIMD)").
#include "sandref/passes/post.h"

#include "sandref/core/dispatch.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/passes/post.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep

#include <hwy/highway.h>

#include <vector>

#include "sandref/core/srgb-inl.h"
#include "sandref/shading/compose-inl.h"

#ifndef SANDREF_PASSES_POST_JOB_
#define SANDREF_PASSES_POST_JOB_
namespace sandref {
// Everything one run of the per-pixel pass reads and writes (rows are independent).
// T: the input's and the arithmetic's type, float or double (the double pipeline); the float
// display image and the 8-bit one are written either way.
template <typename T>
struct PostJob {
    const ComposeParams* params;
    int width;
    const T* in; // in[stride * pixel + c]
    std::size_t stride;
    const T* bloom;     // 3 per pixel, or null
    float* out;         // 3 per pixel, or null: then only out8 is written
    std::uint8_t* out8; // 3 per pixel, or null
};
} // namespace sandref
#endif

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {

template <class D, class V = hn::VFromD<D>>
HWY_INLINE Rgb<V> LoadPixels(D d, const hn::TFromD<D>* p, std::size_t stride) {
    Rgb<V> c;
    if (stride == 4) {
        V a;
        hn::LoadInterleaved4(d, p, c.r, c.g, c.b, a);
    } else {
        hn::LoadInterleaved3(d, p, c.r, c.g, c.b);
    }
    return c;
}

// The last vector whose lanes all held one colour, by its bits, and its result. A run of one
// colour (the background wherever nothing is drawn: over a third of the default frame) is
// composed once and then copied. The bits are compared, so a lane of -0 never takes the result
// of +0, and NaN never matches: the output is the same bits as composing every vector.
template <class D>
struct SameColour {
    using DU = hn::RebindToUnsigned<D>;
    using VU = hn::VFromD<DU>;
    explicit SameColour(D d)
        : r(hn::Zero(DU())), g(r), b(r), out{hn::Zero(d), hn::Zero(d), hn::Zero(d)} {}
    SameColour(VU r0, VU g0, VU b0, const Rgb<hn::VFromD<D>>& o)
        : valid(true), r(r0), g(g0), b(b0), out(o) {}
    bool valid = false;
    VU r, g, b;
    Rgb<hn::VFromD<D>> out;
};

// Pixels [pix, pix + Lanes(d)), their results to dst; `same` (optional) is the row loop's
// one-colour result.
template <class D>
HWY_INLINE void PostPixels(D d, const PostJob<hn::TFromD<D>>& job, const ComposeConsts<D>& k,
                           std::size_t pix, float* dst, SameColour<D>* same = nullptr) {
    using V = hn::VFromD<D>;
    Rgb<V> c = LoadPixels(d, job.in + pix * job.stride, job.stride);
    if (job.bloom != nullptr) {
        const Rgb<V> b = LoadPixels(d, job.bloom + 3 * pix, 3);
        c = Rgb<V>{hn::Add(c.r, b.r), hn::Add(c.g, b.g), hn::Add(c.b, b.b)};
    }
    const typename SameColour<D>::DU du;
    const auto r = hn::BitCast(du, c.r), g = hn::BitCast(du, c.g), b = hn::BitCast(du, c.b);
    const auto equals = [&](auto vr, auto vg, auto vb) {
        return hn::AllTrue(du, hn::And(hn::And(hn::Eq(r, vr), hn::Eq(g, vg)), hn::Eq(b, vb)));
    };
    Rgb<V> o;
    if (same != nullptr && same->valid && equals(same->r, same->g, same->b)) {
        o = same->out;
    } else {
        o = job.params->enabled ? ComposePixel(d, k, c) : CopyPixel(d, c);
        if (same != nullptr) {
            const auto r0 = hn::Set(du, hn::GetLane(r)), g0 = hn::Set(du, hn::GetLane(g));
            const auto b0 = hn::Set(du, hn::GetLane(b));
            if (equals(r0, g0, b0)) {
                *same = SameColour<D>(r0, g0, b0, o);
            }
        }
    }
    if constexpr (sizeof(hn::TFromD<D>) == 4) {
        hn::StoreInterleaved3(o.r, o.g, o.b, d, dst);
    } else { // the double pipeline's display value, rounded to float once
        const hn::Rebind<float, D> df;
        hn::StoreInterleaved3(hn::DemoteTo(df, o.r), hn::DemoteTo(df, o.g), hn::DemoteTo(df, o.b),
                              df, dst);
    }
}

// The rows [y0, y1) of `job` at either precision (core/dispatch.h).
template <typename T>
void PostRows(const PostJob<T>& job, int y0, int y1) {
    using D = hn::ScalableTag<T>;
    using D1 = hn::CappedTag<T, 1>;
    const D d;
    const D1 d1;
    const ComposeConsts<D> k(d, *job.params);
    const ComposeConsts<D1> k1(d1, *job.params);
    const std::size_t N = hn::Lanes(d);
    const std::size_t w = static_cast<std::size_t>(job.width);
    const Srgb8EncodeBuckets* buckets = job.out8 != nullptr ? &srgb8EncodeBuckets() : nullptr;
    // Without a float output, each row goes through a scratch row that stays in the cache.
    std::vector<float> scratch(job.out == nullptr ? 3 * w : 0);
    SameColour<D> same(d);
    for (int y = y0; y < y1; ++y) {
        const std::size_t row = static_cast<std::size_t>(y) * w;
        float* const dst = job.out != nullptr ? job.out + 3 * row : scratch.data();
        std::size_t x = 0;
        for (; x + N <= w; x += N) {
            PostPixels(d, job, k, row + x, dst + 3 * x, &same);
        }
        for (; x < w; ++x) {
            PostPixels(d1, job, k1, row + x, dst + 3 * x);
        }
        if (buckets != nullptr) {
            // The row just written is still in the cache.
            EncodeSrgb8Row(dst, 3 * w, job.out8 + 3 * row, *buckets);
        }
    }
}

SANDREF_PRECISION_KERNELS(PostRows);

} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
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

} // namespace

SANDREF_EXPORT_BY_PRECISION(PostRows);

namespace {

// The normalised kernel in T: the double weights rounded to float, or kept (double pipeline).
template <typename T>
std::vector<T> bloomKernelT(float sigma) {
    if (!(sigma > 0.0f)) {
        return {T(1)}; // no blur: the bright pass is added as it is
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
    std::vector<T> w(wd.size());
    for (std::size_t k = 0; k < wd.size(); ++k) {
        w[k] = static_cast<T>(wd[k] / sum);
    }
    return w;
}

// The bloom of the pixels `out` of a w*h image (pixel (x, y) of `in` at (y * w + x) * inStride)
// into out.width() * out.height() RGB triples: the bright pass of the halo (out grown by the
// kernel's radius r, clamped to the image), a horizontal pass over the halo's rows inside out's
// columns, then the vertical pass with the strength. Each tap sum runs k = -r..r in that order,
// neighbours clamped to the IMAGE's edge pixel, so every output value is the same sum, with the
// same inputs, whatever `out` is (the whole image, or a region: docs/regions.md). Rows in
// parallel; the result does not depend on the thread count.
template <typename T>
void bloomRect(const BloomParams& b, int w, int h, const Rect& out, const T* in,
               std::size_t inStride, T* bloomOut) {
    const std::vector<T> kernel = bloomKernelT<T>(b.radius);
    const int r = static_cast<int>(kernel.size()) - 1;
    const Rect halo{std::max(0, out.x0 - r), std::max(0, out.y0 - r), std::min(w, out.x1 + r),
                    std::min(h, out.y1 + r)};
    const int hw = halo.width(), hh = halo.height(), ow = out.width(), oh = out.height();
    std::vector<T> bright(static_cast<std::size_t>(hw) * static_cast<std::size_t>(hh) * 3);
    std::vector<T> tmp(static_cast<std::size_t>(ow) * static_cast<std::size_t>(hh) * 3);
    const T threshold = static_cast<T>(b.threshold);
    forEachRow(hh, [&](int j) {
        const int y = halo.y0 + j;
        for (int x = halo.x0; x < halo.x1; ++x) {
            const std::size_t i = pixelIndex(x - halo.x0, j, hw);
            const std::size_t s = (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                                   static_cast<std::size_t>(x)) *
                                  inStride;
            for (std::size_t c = 0; c < 3; ++c) {
                bright[i + c] = bloomBrightPass(in[s + c], threshold);
            }
        }
    });
    const auto wk = [&](int k) { return kernel[static_cast<std::size_t>(k < 0 ? -k : k)]; };
    // Horizontal, unscaled (1 * a == a for every float: the plain sum).
    forEachRow(hh, [&](int j) {
        for (int x = out.x0; x < out.x1; ++x) {
            T acc[3] = {T(0), T(0), T(0)};
            for (int k = -r; k <= r; ++k) {
                const std::size_t s = pixelIndex(std::clamp(x + k, 0, w - 1) - halo.x0, j, hw);
                acc[0] += wk(k) * bright[s];
                acc[1] += wk(k) * bright[s + 1];
                acc[2] += wk(k) * bright[s + 2];
            }
            const std::size_t i = pixelIndex(x - out.x0, j, ow);
            tmp[i] = acc[0];
            tmp[i + 1] = acc[1];
            tmp[i + 2] = acc[2];
        }
    });
    const T scale = static_cast<T>(b.strength);
    forEachRow(oh, [&](int j) {
        const int y = out.y0 + j;
        for (int x = out.x0; x < out.x1; ++x) {
            T acc[3] = {T(0), T(0), T(0)};
            for (int k = -r; k <= r; ++k) {
                const std::size_t s =
                    pixelIndex(x - out.x0, std::clamp(y + k, 0, h - 1) - halo.y0, ow);
                acc[0] += wk(k) * tmp[s];
                acc[1] += wk(k) * tmp[s + 1];
                acc[2] += wk(k) * tmp[s + 2];
            }
            const std::size_t i = pixelIndex(x - out.x0, j, ow);
            bloomOut[i] = scale * acc[0];
            bloomOut[i + 1] = scale * acc[1];
            bloomOut[i + 2] = scale * acc[2];
        }
    });
}

// The bloom of the whole image.
template <typename T>
void bloomInto(const BloomParams& b, int w, int h, const T* in, std::size_t inStride, T* bloomOut) {
    bloomRect(b, w, h, Rect{0, 0, w, h}, in, inStride, bloomOut);
}

// The bloom image of `in` (3 values per pixel), or nothing when bloom is off.
template <typename T>
std::vector<T> bloomOf(const ComposeParams& p, int w, int h, const PostInputT<T>& in) {
    std::vector<T> bloom;
    if (p.bloom.enabled) {
        bloom.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3);
        bloomInto(p.bloom, w, h, in.data, in.stride, bloom.data());
    }
    return bloom;
}

// Compose or Copy of every row (in plus bloom), into rgbOut and srgb8Out (either may be null),
// on the SIMD target chosen at run time.
template <typename T>
void composeRows(const ComposeParams& p, int w, int h, const PostInputT<T>& in,
                 const std::vector<T>& bloom, float* rgbOut, std::uint8_t* srgb8Out) {
    if (srgb8Out != nullptr) {
        (void)srgb8EncodeBuckets(); // built once, before the parallel loop
    }
    const PostJob<T> job{
        &p, w, in.data, in.stride, bloom.empty() ? nullptr : bloom.data(), rgbOut, srgb8Out};
    parallelFor(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& r) {
        SANDREF_DISPATCH_BY_PRECISION(T, PostRows)(job, r.begin(), r.end());
    });
}

// Post of the pixels `rect` of a w*h image (in, rgbOut and srgb8Out at image positions): the
// bloom of the rect (bloomRect), then each row of the rect through the same per-pixel pass.
template <typename T>
void postRect(const ComposeParams& p, int w, int h, const Rect& rect, const PostInputT<T>& in,
              float* rgbOut, std::uint8_t* srgb8Out) {
    if (rect.empty()) {
        return;
    }
    const std::size_t rw = static_cast<std::size_t>(rect.width());
    std::vector<T> bloom;
    if (p.bloom.enabled) {
        bloom.resize(rw * static_cast<std::size_t>(rect.height()) * 3);
        bloomRect(p.bloom, w, h, rect, in.data, in.stride, bloom.data());
    }
    if (srgb8Out != nullptr) {
        (void)srgb8EncodeBuckets(); // built once, before the parallel loop
    }
    forEachRow(rect.height(), [&](int j) {
        const std::size_t at = static_cast<std::size_t>(rect.y0 + j) * static_cast<std::size_t>(w) +
                               static_cast<std::size_t>(rect.x0);
        const PostJob<T> job{&p,
                             rect.width(),
                             in.data + at * in.stride,
                             in.stride,
                             bloom.empty() ? nullptr
                                           : bloom.data() + 3 * rw * static_cast<std::size_t>(j),
                             rgbOut != nullptr ? rgbOut + 3 * at : nullptr,
                             srgb8Out != nullptr ? srgb8Out + 3 * at : nullptr};
        SANDREF_DISPATCH_BY_PRECISION(T, PostRows)(job, 0, 1);
    });
}

} // namespace

std::vector<float> bloomKernel(float sigma) {
    return bloomKernelT<float>(sigma);
}

int bloomHalo(const BloomParams& b) {
    return b.enabled ? static_cast<int>(bloomKernelT<float>(b.radius).size()) - 1 : 0;
}

void postProcessRect(const ComposeParams& p, int w, int h, const Rect& rect, const PostInput& in,
                     float* rgbOut, std::uint8_t* srgb8Out) {
    postRect(p, w, h, rect, in, rgbOut, srgb8Out);
}

void postProcessRect(const ComposeParams& p, int w, int h, const Rect& rect,
                     const PostInputT<double>& in, float* rgbOut, std::uint8_t* srgb8Out) {
    postRect(p, w, h, rect, in, rgbOut, srgb8Out);
}

void bloomImage(const BloomParams& b, int w, int h, const float* rgbIn, float* bloomOut) {
    bloomImage(b, w, h, PostInput{rgbIn, 3}, bloomOut);
}

void bloomImage(const BloomParams& b, int w, int h, const PostInput& input, float* bloomOut) {
    bloomInto(b, w, h, input.data, input.stride, bloomOut);
}

void postProcess(const ComposeParams& p, int w, int h, const float* rgbIn, float* rgbOut,
                 ComposeProbe* probe) {
    postProcess(p, w, h, PostInput{rgbIn, 3}, rgbOut, nullptr, probe);
}

void postProcess(const ComposeParams& p, int w, int h, const PostInput& in, float* rgbOut,
                 std::uint8_t* srgb8Out, ComposeProbe* probe) {
    if (w <= 0 || h <= 0) {
        return;
    }
    const std::vector<float> bloom = bloomOf(p, w, h, in);
    const bool withBloom = !bloom.empty();

    // The probe is evaluated first, because rgbOut may alias the input.
    if (probe != nullptr) {
        probe->filled = probe->x >= 0 && probe->x < w && probe->y >= 0 && probe->y < h;
        if (probe->filled) {
            const std::size_t pix =
                static_cast<std::size_t>(probe->y) * static_cast<std::size_t>(w) +
                static_cast<std::size_t>(probe->x);
            const float* src = in.data + pix * in.stride;
            ComposeTrace<float>& t = probe->trace;
            t = ComposeTrace<float>{};
            t.cIn = Vec3(src[0], src[1], src[2]);
            t.bloom = withBloom ? Vec3(bloom[3 * pix], bloom[3 * pix + 1], bloom[3 * pix + 2])
                                : Vec3(0.0f);
            const Vec3 c = withBloom ? t.cIn + t.bloom : t.cIn;
            if (p.enabled) {
                (void)composePixel(c, p, &t);
            } else {
                t.compose = false;
                t.c = c;
                t.c5 = copyPixel(c);
            }
        }
    }

    composeRows(p, w, h, in, bloom, rgbOut, srgb8Out);
}

void postProcess(const ComposeParams& p, int w, int h, const PostInputT<double>& in, float* rgbOut,
                 std::uint8_t* srgb8Out) {
    if (w <= 0 || h <= 0) {
        return;
    }
    composeRows(p, w, h, in, bloomOf(p, w, h, in), rgbOut, srgb8Out);
}

} // namespace sandref
#endif
