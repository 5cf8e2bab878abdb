// FLIP from the published description (docs/compare.md, "How FLIP is computed"). Arithmetic is
// float, as in the reference implementation, so that means agree to about six decimals; every
// output pixel depends only on its inputs, never on the thread count.
#include "sandref/compare/flip.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

#include "sandref/core/parallel.h"
#include "sandref/core/srgb.h"

namespace sandref::compare {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// Exponent of the colour distance, the remap's knee (fraction of cmax) and its value there.
constexpr float kQc = 0.7f, kPc = 0.4f, kPt = 0.95f;
// Feature detector: Gaussian width in degrees, exponent of the feature difference.
constexpr float kFeatureWidthDeg = 0.082f, kQf = 0.5f;

// Contrast sensitivity: each channel's filter is a sum of Gaussians a * sqrt(pi/b) *
// exp(-pi^2 x^2 / b), x in degrees. Yy and Cx have one, Cz two.
struct Csf {
    float a1, b1, a2, b2;
};
constexpr Csf kCsfY{1.0f, 0.0047f, 0.0f, 1.0f};
constexpr Csf kCsfCx{1.0f, 0.0053f, 0.0f, 1.0f};
constexpr Csf kCsfCz{34.1f, 0.04f, 13.5f, 0.025f};
constexpr float kCsfMaxB = 0.04f; // the widest Gaussian sets the filter radius

using Mat3 = std::array<std::array<double, 3>, 3>;

// Linear Rec.709 RGB -> XYZ, derived from the primaries and the D65 white point at
// (0.31271, 0.32902), the white of the published constants (Xn = 0.950428545, Zn = 1.088900371).
Mat3 rgbToXyzMatrix() {
    const double xy[3][2] = {{0.64, 0.33}, {0.30, 0.60}, {0.15, 0.06}};
    const double wx = 0.31271, wy = 0.32902;
    const double W[3] = {wx / wy, 1.0, (1.0 - wx - wy) / wy};
    Mat3 P{}; // columns: the primaries' XYZ at Y = 1
    for (int c = 0; c < 3; ++c) {
        P[0][c] = xy[c][0] / xy[c][1];
        P[1][c] = 1.0;
        P[2][c] = (1.0 - xy[c][0] - xy[c][1]) / xy[c][1];
    }
    // Scale each column so that RGB (1, 1, 1) maps onto the white: solve P s = W (Cramer).
    auto det = [](const Mat3& m) {
        return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
               m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
               m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    };
    const double d = det(P);
    Mat3 M{};
    for (int c = 0; c < 3; ++c) {
        Mat3 Q = P;
        for (int r = 0; r < 3; ++r) {
            Q[r][c] = W[r];
        }
        const double s = det(Q) / d;
        for (int r = 0; r < 3; ++r) {
            M[r][c] = P[r][c] * s;
        }
    }
    return M;
}

Mat3 inverse(const Mat3& m) {
    const double d = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    Mat3 r{};
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            // cofactor of (j, i) over the determinant
            const int r0 = (j + 1) % 3, r1 = (j + 2) % 3, c0 = (i + 1) % 3, c1 = (i + 2) % 3;
            r[i][j] = (m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]) / d;
        }
    }
    return r;
}

struct Color {
    float m[3][3];  // RGB -> XYZ
    float mi[3][3]; // XYZ -> RGB
    float white[3]; // XYZ of RGB white (Yn = 1)
};

const Color& color() {
    static const Color c = [] {
        Color k{};
        const Mat3 M = rgbToXyzMatrix(), Mi = inverse(M);
        for (int r = 0; r < 3; ++r) {
            double sum = 0.0;
            for (int j = 0; j < 3; ++j) {
                k.m[r][j] = static_cast<float>(M[r][j]);
                k.mi[r][j] = static_cast<float>(Mi[r][j]);
                sum += M[r][j];
            }
            k.white[r] = static_cast<float>(sum);
        }
        return k;
    }();
    return c;
}

inline void mul(const float m[3][3], const float v[3], float out[3]) {
    for (int r = 0; r < 3; ++r) {
        out[r] = m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2];
    }
}

inline float clamp01(float v) {
    return v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v);
}

// Linear RGB -> YyCxCz, the linearised CIELAB (no cube root).
inline void rgbToYcc(const Color& k, const float rgb[3], float out[3]) {
    float xyz[3];
    mul(k.m, rgb, xyz);
    const float x = xyz[0] / k.white[0], y = xyz[1] / k.white[1], z = xyz[2] / k.white[2];
    out[0] = 116.0f * y - 16.0f;
    out[1] = 500.0f * (x - y);
    out[2] = 200.0f * (y - z);
}

inline void yccToRgb(const Color& k, const float ycc[3], float out[3]) {
    const float y = (ycc[0] + 16.0f) / 116.0f;
    const float xyz[3] = {(y + ycc[1] / 500.0f) * k.white[0], y * k.white[1],
                          (y - ycc[2] / 200.0f) * k.white[2]};
    mul(k.mi, xyz, out);
}

// The cube root of a positive, normal, finite float, computed exactly as glibc's cbrtf
// computes it (FLIP's recorded values come from that function), so with the same bits (checked
// for every such float): x = xm 2^xe with xm in [0.5, 1); a quadratic first guess u of
// cbrt(xm), in double and rounded to float; one Halley step u (u^3 + 2 xm) / (2 u^3 + xm) in
// double times 2^((xe mod 3) / 3), rounded to float; and 2^(xe / 3), both divisions truncated.
// Written without calls or branches, so that a loop over pixels vectorises; other inputs give
// a meaningless value (labF discards it).
inline float cbrtPositive(float x) {
    constexpr double kCbrt2 = 1.2599210498948731648, kSqrCbrt2 = 1.5874010519681994748;
    const auto bits = std::bit_cast<std::uint32_t>(x);
    const int xe = static_cast<int>(bits >> 23) - 126;
    const auto xm = static_cast<double>(std::bit_cast<float>((bits & 0x007fffffu) | (126u << 23)));
    const auto u = static_cast<float>(0.492659620528969547 +
                                      (0.697570460207922770 - 0.191502161678719066 * xm) * xm);
    const float u3 = u * u * u;
    const int rest = xe % 3;
    constexpr double kScale[5] = {1.0 / kSqrCbrt2, 1.0 / kCbrt2, 1.0, kCbrt2, kSqrCbrt2};
    const double f = kScale[rest + 2];
    const auto ym =
        static_cast<float>(static_cast<double>(u) * (static_cast<double>(u3) + 2.0 * xm) /
                           (2.0 * static_cast<double>(u3) + xm) * f);
    // ym * 2^(xe / 3), exact: the result is a normal float.
    return std::bit_cast<float>(std::bit_cast<std::uint32_t>(ym) +
                                static_cast<std::uint32_t>(xe / 3) * (1u << 23));
}

// CIELAB's f(t): both sides are computed and one is chosen, so that it vectorises (the cube root
// is taken only above (6/29)^3 > 0).
inline float labF(float t) {
    constexpr float d = 6.0f / 29.0f;
    const float root = cbrtPositive(t), line = t / (3.0f * d * d) + 4.0f / 29.0f;
    return t > d * d * d ? root : line;
}

// Linear RGB -> CIELAB with the Hunt adjustment (a*, b* scaled by 0.01 L*).
inline void rgbToLabHunt(const Color& k, const float rgb[3], float out[3]) {
    float xyz[3];
    mul(k.m, rgb, xyz);
    const float fx = labF(xyz[0] / k.white[0]), fy = labF(xyz[1] / k.white[1]),
                fz = labF(xyz[2] / k.white[2]);
    const float L = 116.0f * fy - 16.0f;
    out[0] = L;
    out[1] = 0.01f * L * (500.0f * (fx - fy));
    out[2] = 0.01f * L * (200.0f * (fy - fz));
}

inline float hyab(const float a[3], const float b[3]) {
    const float da = a[1] - b[1], db = a[2] - b[2];
    return std::fabs(a[0] - b[0]) + std::sqrt(da * da + db * db);
}

// The largest colour distance: Hunt-adjusted pure green against pure blue.
float maxColorDistance() {
    static const float cmax = [] {
        const float g[3] = {0.0f, 1.0f, 0.0f}, b[3] = {0.0f, 0.0f, 1.0f};
        float lg[3], lb[3];
        rgbToLabHunt(color(), g, lg);
        rgbToLabHunt(color(), b, lb);
        return std::pow(hyab(lg, lb), kQc);
    }();
    return cmax;
}

// HyAB^qc remapped onto [0, 1]: linear to pt at pc * cmax, then linear to 1 at cmax.
inline float remapColor(float d) {
    const float cmax = maxColorDistance(), knee = kPc * cmax;
    if (d < knee) {
        return d * (kPt / knee);
    }
    return kPt + ((d - knee) / (cmax - knee)) * (1.0f - kPt);
}

// HyAB of two filtered YyCxCz colours, back in RGB, clamped and Hunt-adjusted.
inline float hyabOfFiltered(const Color& k, const float yccRef[3], const float yccTest[3]) {
    float r[3], t[3], lr[3], lt[3];
    yccToRgb(k, yccRef, r);
    yccToRgb(k, yccTest, t);
    for (int c = 0; c < 3; ++c) {
        r[c] = clamp01(r[c]);
        t[c] = clamp01(t[c]);
    }
    rgbToLabHunt(k, r, lr);
    rgbToLabHunt(k, t, lt);
    return hyab(lr, lt);
}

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

// A plane of w*h floats, left uninitialised: every value is written before it is read.
using Plane = std::unique_ptr<float[]>;

Plane plane(std::size_t n) {
    return std::make_unique_for_overwrite<float[]>(n);
}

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
// row. Each lane does the scalar operations of its own x, so every CPU target below gives the
// same bits (no FMA: the build contracts nothing); the wider targets only do more x at once.
#define SANDREF_FLIP_TARGETS __attribute__((target_clones("avx512f", "avx2", "default")))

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

// The rows a filter computes: rows[y] != 0, or every row when `rows` is empty.
using RowSet = std::vector<std::uint8_t>;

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

// One image's planes after the colour and feature filters.
struct Filtered {
    Plane y, cx, cz;   // CSF-filtered YyCxCz
    Plane edge, point; // feature magnitudes
};

// The radii of the colour filters and of the feature filters at `ppd`.
int csfRadius(float ppd) {
    return static_cast<int>(std::ceil(3.0f * std::sqrt(kCsfMaxB / (2.0f * kPi * kPi)) * ppd));
}

float featureSigma(float ppd) {
    return 0.5f * kFeatureWidthDeg * ppd;
}

int featureRadius(float ppd) {
    return static_cast<int>(std::ceil(3.0f * featureSigma(ppd)));
}

// The filtered planes on the rows of `out` (every row when empty); `in` must hold every row
// within the filters' radius of those (the rows the row passes compute).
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

namespace {

// Sorts positive floats, whose bit patterns as unsigned integers are in the order of their
// values: a radix sort of three passes over 11, 11 and 10 bits (a sorted sequence is unique, so
// this is what any sort gives).
void sortPositive(std::vector<float>& v) {
    if (v.size() < 4096) {
        std::sort(v.begin(), v.end());
        return;
    }
    std::vector<std::uint32_t> a(v.size()), b(v.size());
    std::transform(v.begin(), v.end(), a.begin(),
                   [](float f) { return std::bit_cast<std::uint32_t>(f); });
    for (int shift = 0; shift < 32; shift += 11) {
        std::array<std::size_t, 2048> start{};
        for (const std::uint32_t u : a) {
            ++start[(u >> shift) & 2047u];
        }
        std::size_t sum = 0;
        for (std::size_t& c : start) {
            const std::size_t k = c;
            c = sum;
            sum += k;
        }
        for (const std::uint32_t u : a) {
            b[start[(u >> shift) & 2047u]++] = u;
        }
        a.swap(b);
    }
    std::transform(a.begin(), a.end(), v.begin(),
                   [](std::uint32_t u) { return std::bit_cast<float>(u); });
}

} // namespace

FlipPooled poolFlip(const std::vector<float>& map) {
    FlipPooled out;
    if (map.empty()) {
        return out;
    }
    // The sorted errors. A map of +0 and positive values only (the usual case: FLIP of equal
    // pixels is exactly +0) sorts as its zeros followed by its sorted positive values, which
    // is what sorting everything gives, since equal values here have equal bits.
    std::vector<float> s;
    s.reserve(map.size());
    bool plain = true;
    for (float v : map) {
        if (v > 0.0f) {
            s.push_back(v);
        } else if (std::bit_cast<std::uint32_t>(v) != 0u) {
            plain = false; // -0, negative or NaN
            break;
        }
    }
    if (plain) {
        const std::size_t zeros = map.size() - s.size();
        sortPositive(s);
        s.insert(s.begin(), zeros, 0.0f);
    } else {
        s.assign(map.begin(), map.end());
        std::sort(s.begin(), s.end());
    }
    double total = 0.0;
    for (float v : s) {
        total += static_cast<double>(v);
    }
    // The mean sums in the map's own order; sorted sums would round differently from a
    // row-by-row mean only in the last bits, but one order is kept everywhere.
    double sum = 0.0;
    for (float v : map) {
        sum += static_cast<double>(v);
    }
    out.mean = sum / static_cast<double>(map.size());
    out.min = s.front();
    out.max = s.back();
    auto weighted = [&](double q) {
        double run = 0.0;
        for (float v : s) {
            run += static_cast<double>(v);
            if (run > q * total) {
                return v;
            }
        }
        return 0.0f; // every error is 0
    };
    out.weightedQ1 = weighted(0.25);
    out.weightedMedian = weighted(0.5);
    out.weightedQ3 = weighted(0.75);
    return out;
}

float flipCubeRoot(float x) {
    return cbrtPositive(x);
}

float flipColorError(const float ref[3], const float test[3]) {
    float a[3] = {clamp01(ref[0]), clamp01(ref[1]), clamp01(ref[2])};
    float b[3] = {clamp01(test[0]), clamp01(test[1]), clamp01(test[2])};
    float la[3], lb[3];
    rgbToLabHunt(color(), a, la);
    rgbToLabHunt(color(), b, lb);
    return remapColor(std::pow(hyab(la, lb), kQc));
}

} // namespace sandref::compare
