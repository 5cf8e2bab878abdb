// FLIP's filters (flip_filter.h): the CSF and feature kernels, separable passes along rows
// and columns (clamp-to-edge, in float, in the kernel's order of taps), and the filtered
// planes of one image.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "flip_color.h"
#include "flip_filter.h"
#include "sandref/core/parallel.h"

namespace sandref::compare::detail {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// Contrast sensitivity: each channel's filter is a sum of Gaussians a * sqrt(pi/b) *
// exp(-pi^2 x^2 / b), x in degrees. Yy and Cx have one, Cz two.
struct Csf {
    float a1, b1, a2, b2;
};
constexpr Csf kCsfY{1.0f, 0.0047f, 0.0f, 1.0f};
constexpr Csf kCsfCx{1.0f, 0.0053f, 0.0f, 1.0f};
constexpr Csf kCsfCz{34.1f, 0.04f, 13.5f, 0.025f};
constexpr float kCsfMaxB = 0.04f; // the widest Gaussian sets the filter radius

// A 1D kernel of 2 * radius + 1 taps.
using Kernel = std::vector<float>;

// Separable CSF factors: the 2D filter sum_i a_i sqrt(pi/b_i) exp(-pi^2 r^2 / b_i) is the sum
// over i of g_i(x) g_i(y) with g_i = sqrt(a_i sqrt(pi/b_i)) exp(-pi^2 x^2 / b_i). The factors are
// scaled together so that the 2D filter sums to 1: by 1 / sqrt(sum_i (sum g_i)^2).
void csfKernels(const Csf& c, float ppd, int radius, Kernel& k1, Kernel& k2) {
    const int n = 2 * radius + 1;
    k1.assign(static_cast<std::size_t>(n), 0.0f);
    k2.assign(static_cast<std::size_t>(n), 0.0f);
    double s1 = 0.0, s2 = 0.0;
    for (int i = 0; i < n; ++i) {
        const float x = static_cast<float>(i - radius) / ppd;
        const float x2 = x * x;
        const float g1 = std::sqrt(c.a1 * std::sqrt(kPi / c.b1)) * std::exp(-kPi * kPi * x2 / c.b1);
        const float g2 = c.a2 == 0.0f ? 0.0f
                                      : std::sqrt(c.a2 * std::sqrt(kPi / c.b2)) *
                                            std::exp(-kPi * kPi * x2 / c.b2);
        k1[static_cast<std::size_t>(i)] = g1;
        k2[static_cast<std::size_t>(i)] = g2;
        s1 += static_cast<double>(g1);
        s2 += static_cast<double>(g2);
    }
    const auto norm = static_cast<float>(1.0 / std::sqrt(s1 * s1 + s2 * s2));
    for (int i = 0; i < n; ++i) {
        k1[static_cast<std::size_t>(i)] *= norm;
        k2[static_cast<std::size_t>(i)] *= norm;
    }
}

// Feature kernels: Gaussian G (unit sum), its first derivative -x G and second derivative
// (x^2/s^2 - 1) G, each derivative's positive weights scaled to sum to 1 and negative ones to -1.
void featureKernels(float sigma, int radius, Kernel& g, Kernel& dg, Kernel& ddg) {
    const std::size_t n = static_cast<std::size_t>(2 * radius + 1);
    g.assign(n, 0.0f);
    dg.assign(n, 0.0f);
    ddg.assign(n, 0.0f);
    double gs = 0.0, dpos = 0.0, dneg = 0.0, ddpos = 0.0, ddneg = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const float x = static_cast<float>(static_cast<int>(i) - radius);
        const float gv = std::exp(-(x * x) / (2.0f * sigma * sigma));
        g[i] = gv;
        dg[i] = -x * gv;
        ddg[i] = (x * x / (sigma * sigma) - 1.0f) * gv;
        gs += static_cast<double>(gv);
        (dg[i] > 0.0f ? dpos : dneg) += std::fabs(static_cast<double>(dg[i]));
        (ddg[i] > 0.0f ? ddpos : ddneg) += std::fabs(static_cast<double>(ddg[i]));
    }
    for (std::size_t i = 0; i < n; ++i) {
        g[i] = static_cast<float>(static_cast<double>(g[i]) / gs);
        dg[i] = static_cast<float>(static_cast<double>(dg[i]) / (dg[i] > 0.0f ? dpos : dneg));
        ddg[i] = static_cast<float>(static_cast<double>(ddg[i]) / (ddg[i] > 0.0f ? ddpos : ddneg));
    }
}

inline int clampi(int v, int lo, int hi) {
    return v < lo ? lo : (v > hi ? hi : v);
}

// How a kernel is applied. The derivative kernels sum to 0 only up to rounding, and the
// feature term takes a square root, which turns a residue of 1e-9 on a flat region into an error
// of 1e-4; so the first derivative (odd) is applied to differences of mirrored taps and the
// second (sum 0) to differences from the centre tap, making a constant's features exactly 0.
enum class Form { Plain, Odd, ZeroSum };

// One filter pass: kernel k in form `form` over plane src.
struct Pass {
    const float* src;
    const Kernel* k;
    Form form = Form::Plain;
};

// The accumulation steps of the filters, d[x] += k * a[x] and d[x] += k * (a[x] - b[x]) over a
// row.
SANDREF_FLIP_TARGETS
void addScaled(float* __restrict d, const float* __restrict a, float k, int w) {
    for (int x = 0; x < w; ++x) {
        d[x] += k * a[x];
    }
}

SANDREF_FLIP_TARGETS
void addScaledDifference(float* __restrict d, const float* __restrict a, const float* __restrict b,
                         float k, int w) {
    for (int x = 0; x < w; ++x) {
        d[x] += k * (a[x] - b[x]);
    }
}

// `count` pixels of linear RGB (interleaved; clamped to [0, 1] first when `clampInput`) to the
// planes Yy, Cx, Cz and the features' achromatic channel, normalised to [0, 1]: (Yy + 16) / 116.
SANDREF_FLIP_TARGETS
void yccRow(const float* __restrict rgb, float* __restrict y, float* __restrict cx,
            float* __restrict cz, float* __restrict gray, std::size_t count, bool clampInput) {
    const Color k = color();
    for (std::size_t p = 0; p < count; ++p) {
        float c[3] = {rgb[3 * p], rgb[3 * p + 1], rgb[3 * p + 2]};
        if (clampInput) {
            for (float& v : c) {
                v = clamp01(v);
            }
        }
        float ycc[3];
        rgbToYcc(k, c, ycc);
        y[p] = ycc[0];
        cx[p] = ycc[1];
        cz[p] = ycc[2];
        gray[p] = (ycc[0] + 16.0f) / 116.0f;
    }
}

// One row of outputs of pass p: d[x] for x in [0, w), where tap(i)[x] is the input at offset i
// from output x. Every output is 0 plus the taps' products in the kernel's order, the same float
// operations as a scalar loop over one output's taps; the loops run over x innermost, so they
// vectorise lane by lane without reassociating a sum.
template <typename Tap>
void applyRow(const Pass& p, int w, float* __restrict d, const Tap& tap) {
    const float* k = p.k->data();
    const int r = static_cast<int>(p.k->size() / 2);
    for (int x = 0; x < w; ++x) {
        d[x] = 0.0f;
    }
    if (p.form == Form::Odd) {
        for (int i = 1; i <= r; ++i) {
            addScaledDifference(d, tap(i), tap(-i), k[r + i], w);
        }
    } else if (p.form == Form::ZeroSum) {
        const float* c = tap(0);
        for (int i = -r; i <= r; ++i) {
            addScaledDifference(d, tap(i), c, k[i + r], w);
        }
    } else {
        for (int i = -r; i <= r; ++i) {
            addScaled(d, tap(i), k[i + r], w);
        }
    }
}

int maxRadius(const std::vector<Pass>& passes) {
    int r = 0;
    for (const Pass& p : passes) {
        r = std::max(r, static_cast<int>(p.k->size() / 2));
    }
    return r;
}

inline bool inRows(const RowSet& rows, int y) {
    return rows.empty() || rows[static_cast<std::size_t>(y)] != 0;
}

// Filters along x, clamp-to-edge: pass i writes plane dst[i] on the rows of `rows`; rows in
// parallel. Each source row is copied once into a row padded with its edge values, so that the
// taps need no clamping.
void filterRows(const std::vector<Pass>& passes, const std::vector<float*>& dst, int w, int h,
                const RowSet& rows) {
    const int rmax = maxRadius(passes);
    const auto W = static_cast<std::size_t>(w);
    parallelFor(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& range) {
        std::vector<float> pad(W + 2 * static_cast<std::size_t>(rmax));
        for (int y = range.begin(); y != range.end(); ++y) {
            if (!inRows(rows, y)) {
                continue;
            }
            const std::size_t row = static_cast<std::size_t>(y) * W;
            const float* padded = nullptr;
            for (std::size_t j = 0; j < passes.size(); ++j) {
                const Pass& p = passes[j];
                if (padded != p.src) {
                    for (int x = -rmax; x < w + rmax; ++x) {
                        pad[static_cast<std::size_t>(x + rmax)] =
                            p.src[row + static_cast<std::size_t>(clampi(x, 0, w - 1))];
                    }
                    padded = p.src;
                }
                const float* c = pad.data() + rmax;
                applyRow(p, w, dst[j] + row, [&](int i) { return c + i; });
            }
        }
    });
}

// Filters along y, clamp-to-edge, rows in parallel: for each output row y of `out`, pass i fills
// row buffer i, then finish(y, rows) turns them into the caller's values.
template <typename Finish>
void filterCols(const std::vector<Pass>& passes, int w, int h, const RowSet& out,
                const Finish& finish) {
    const auto W = static_cast<std::size_t>(w);
    parallelFor(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& range) {
        std::vector<float> buf(passes.size() * W);
        std::vector<const float*> rows(passes.size());
        for (int y = range.begin(); y != range.end(); ++y) {
            if (!inRows(out, y)) {
                continue;
            }
            for (std::size_t j = 0; j < passes.size(); ++j) {
                float* d = buf.data() + j * W;
                const float* src = passes[j].src;
                applyRow(passes[j], w, d, [&](int i) {
                    return src + static_cast<std::size_t>(clampi(y + i, 0, h - 1)) * W;
                });
                rows[j] = d;
            }
            finish(static_cast<std::size_t>(y) * W, rows.data());
        }
    });
}

} // namespace

Plane plane(std::size_t n) {
    return std::make_unique_for_overwrite<float[]>(n);
}

int csfRadius(float ppd) {
    return static_cast<int>(std::ceil(3.0f * std::sqrt(kCsfMaxB / (2.0f * kPi * kPi)) * ppd));
}

float featureSigma(float ppd) {
    return 0.5f * kFeatureWidthDeg * ppd;
}

int featureRadius(float ppd) {
    return static_cast<int>(std::ceil(3.0f * featureSigma(ppd)));
}

Filtered filterImage(const float* rgb, int w, int h, float ppd, bool clampInput, const RowSet& in,
                     const RowSet& out) {
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    const auto W = static_cast<std::size_t>(w);
    // The colour planes and the features' achromatic channel, normalised to [0, 1]:
    // (Yy + 16) / 116.
    Plane Y = plane(n), Cx = plane(n), Cz = plane(n), gray = plane(n);
    parallelFor(0, h, [&](int y) {
        if (inRows(in, y)) {
            const std::size_t row = static_cast<std::size_t>(y) * W;
            yccRow(rgb + 3 * row, Y.get() + row, Cx.get() + row, Cz.get() + row, gray.get() + row,
                   W, clampInput);
        }
    });

    const int radius = csfRadius(ppd);
    Kernel kY, kY2, kCx, kCx2, kCz1, kCz2;
    csfKernels(kCsfY, ppd, radius, kY, kY2);
    csfKernels(kCsfCx, ppd, radius, kCx, kCx2);
    csfKernels(kCsfCz, ppd, radius, kCz1, kCz2);

    Filtered f;
    f.y = plane(n);
    f.cx = plane(n);
    f.cz = plane(n);
    // The row passes write four planes, which the feature passes reuse once the colour is done.
    Plane tY = plane(n), tCx = plane(n), tCz1 = plane(n), tCz2 = plane(n);
    filterRows({{Y.get(), &kY}, {Cx.get(), &kCx}, {Cz.get(), &kCz1}, {Cz.get(), &kCz2}},
               {tY.get(), tCx.get(), tCz1.get(), tCz2.get()}, w, h, in);
    filterCols({{tY.get(), &kY}, {tCx.get(), &kCx}, {tCz1.get(), &kCz1}, {tCz2.get(), &kCz2}}, w, h,
               out, [&](std::size_t row, const float* const* v) {
                   for (std::size_t x = 0; x < W; ++x) {
                       f.y[row + x] = v[0][x];
                       f.cx[row + x] = v[1][x];
                       f.cz[row + x] = v[2][x] + v[3][x];
                   }
               });

    const float sigma = featureSigma(ppd);
    const int fr = featureRadius(ppd);
    Kernel g, dg, ddg;
    featureKernels(sigma, fr, g, dg, ddg);
    Plane& rg = tY;
    Plane& rd = tCx;
    Plane& rdd = tCz1;
    filterRows({{gray.get(), &g}, {gray.get(), &dg, Form::Odd}, {gray.get(), &ddg, Form::ZeroSum}},
               {rg.get(), rd.get(), rdd.get()}, w, h, in);
    f.edge = plane(n);
    f.point = plane(n);
    filterCols({{rd.get(), &g},
                {rg.get(), &dg, Form::Odd},
                {rdd.get(), &g},
                {rg.get(), &ddg, Form::ZeroSum}},
               w, h, out, [&](std::size_t row, const float* const* v) {
                   const float *ex = v[0], *ey = v[1], *px = v[2], *py = v[3];
                   for (std::size_t x = 0; x < W; ++x) {
                       f.edge[row + x] = std::sqrt(ex[x] * ex[x] + ey[x] * ey[x]);
                       f.point[row + x] = std::sqrt(px[x] * px[x] + py[x] * py[x]);
                   }
               });
    return f;
}

#undef SANDREF_FLIP_TARGETS

} // namespace sandref::compare::detail
