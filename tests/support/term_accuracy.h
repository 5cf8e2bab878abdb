// Float against double, term by term (docs/accuracy.md): every shading term and the whole
// shadePixel evaluated on grids that contain the numerical hazards (N.L -> 0, grazing V, lobe
// exponents at their limits, near-zero vectors, denormal inputs), once in float and once in
// double on the same inputs (the float values, widened). Used by the accuracy test, which
// holds each row to its stated bound, and by tools/term-accuracy, which prints the table.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "sandref/shading/detail/shade_pixel.h"

namespace sandref::test {

// Float's unit roundoff: half an ULP of 1.
inline constexpr double kUnitRoundoff = 0x1p-24;
// Relative errors are taken where |double result| is at least this. Terms that end in a
// cancelling dot product (diffuse, reflection) have a relative bound of infinity: only their
// absolute error is meaningful.
inline constexpr double kRelFloor = 1e-6;
// Half-width of the band around N.L = 0 and N.V = 0 (cosines of the double inputs) where the
// float dot product, whose error is about 3 u, may have the other sign.
inline constexpr double kBand = 1e-5;
inline constexpr double kNoRelBound = std::numeric_limits<double>::infinity();

// One row: a term on one hazard grid.
struct TermError {
    std::string term, grid;
    int cases = 0;
    double maxAbs = 0.0; // max |float - double|
    double maxRel = 0.0; // max |float - double| / |double| over |double| >= kRelFloor
    // Lobes only: max of rel / (1 + |ln S|): the error of exp2(e log2 x) grows with |ln S|
    // (the magnitude of the exponent it rounds), so this is the figure the bound holds.
    double maxScaledRel = 0.0;
    // max |float - double| / (absBound + relBound |double|): the whole-pixel rows hold this to 1,
    // the combined per-pixel tolerance of the replay diff (docs/gpu-porting.md)
    double maxCombined = 0.0;
    double absBound = 0.0, relBound = 0.0; // stated bounds (relBound: on maxScaledRel for lobes)
    bool lobe = false, combined = false;
    int nonFinite = 0; // float results that are NaN or Inf (always a failure)

    std::string worst; // the inputs of the largest absolute error, as the caller names them
    // Cases inside the band around a discontinuity of the model (N.L or N.V within kBand of 0,
    // where float and double may decide differently whether light arrives): counted, not held
    // to the bounds; `flips` of them differ by more than the bounds allow.
    int bandCases = 0, flips = 0;

    // Returns whether this case has the largest absolute error so far.
    // With `conditioned`, absBound holds |error| times the caller's `condition` (for Oren-Nayar
    // max(min(N.L, N.V), 1e-4): tan(beta) amplifies input rounding by 1 / cos(beta)).
    bool conditioned = false;
    double maxConditioned = 0.0;

    bool add(float f, double d, bool inBand = false, double condition = 1.0) {
        ++cases;
        if (!std::isfinite(f)) {
            ++nonFinite;
            return false;
        }
        const double e = std::abs(static_cast<double>(f) - d);
        if (inBand) {
            ++bandCases;
            flips +=
                e > absBound + (std::isfinite(relBound) ? relBound : 0.0) * std::abs(d) ? 1 : 0;
            return false;
        }
        const bool largest = e > maxAbs;
        maxAbs = std::max(maxAbs, e);
        maxConditioned = std::max(maxConditioned, e * condition);
        if (combined) {
            maxCombined = std::max(maxCombined, e / (absBound + relBound * std::abs(d)));
        }
        if (std::abs(d) >= kRelFloor) {
            const double rel = e / std::abs(d);
            maxRel = std::max(maxRel, rel);
            maxScaledRel = std::max(maxScaledRel, rel / (1.0 + std::abs(std::log(std::abs(d)))));
        }
        return largest;
    }
    [[nodiscard]] bool withinBounds() const {
        if (combined) {
            return nonFinite == 0 && maxCombined <= 1.0;
        }
        if (conditioned) {
            return nonFinite == 0 && maxConditioned <= absBound;
        }
        if (lobe) { // results span many magnitudes: only the scaled relative error is bounded
            return nonFinite == 0 && maxScaledRel <= relBound;
        }
        return nonFinite == 0 && maxAbs <= absBound && maxRel <= relBound;
    }
};

namespace detail {

// A fixed, portable sequence of doubles in [0, 1) (SplitMix64).
struct Sequence {
    std::uint64_t s;
    double next() {
        std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        z ^= z >> 31;
        return static_cast<double>(z >> 11) * 0x1p-53;
    }
    DVec3 unit() {
        const double z = 2.0 * next() - 1.0, a = 2.0 * 3.14159265358979323846 * next();
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        return {r * std::cos(a), r * std::sin(a), z};
    }
};

inline Vec3 toFloat(const DVec3& v) {
    return Vec3(v);
}
inline DVec3 widen(const Vec3& v) {
    return DVec3(v);
}

// A unit vector whose dot product with the unit vector n is c (|c| <= 1), in a direction
// fixed by `seq`.
inline DVec3 atCosine(const DVec3& n, double c, Sequence& seq) {
    DVec3 t = seq.unit();
    t = t - n * glm::dot(t, n);
    const double len = glm::length(t);
    t = len > 1e-6 ? t / len : DVec3(n.y, -n.x, 0.0) / std::max(1e-300, std::hypot(n.x, n.y));
    const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
    return n * c + t * s;
}

// The cosines of the hazard grids: far from 0, towards 0 from both sides (to denormals), 0.
inline constexpr std::array<double, 16> kCosines{1.0,   0.7,   0.2,   1e-2,  1e-4,  1e-6,
                                                 1e-8,  1e-12, 1e-20, 1e-38, 1e-41, 0.0,
                                                 -1e-8, -1e-4, -0.3,  -1.0};
// Cosines of a lobe's base: towards 1 and towards 0.
inline constexpr std::array<double, 15> kLobeBases{1.0,   1.0 - 1e-7, 1.0 - 1e-5, 1.0 - 1e-3, 0.99,
                                                   0.9,   0.7,        0.5,        0.1,        1e-3,
                                                   1e-10, 1e-38,      1e-41,      0.0,        -0.5};
inline constexpr std::array<double, 9> kExponents{
    0.0, 1.0, 8.0, 64.0, 512.0, 4096.0, 16384.0, 1e5 /* clamped */, 0.5};

} // namespace detail

// Every row of the table, with its stated bound (docs/accuracy.md).
inline std::vector<TermError> measureTermErrors() {
    using detail::atCosine;
    using detail::toFloat;
    using detail::widen;
    std::vector<TermError> rows;
    rows.reserve(16); // row() hands out references: no reallocation
    const auto row = [&](const char* term, const char* grid, double absBound, double relBound,
                         bool lobe = false) -> TermError& {
        TermError r;
        r.term = term;
        r.grid = grid;
        r.absBound = absBound;
        r.relBound = relBound;
        r.lobe = lobe;
        rows.push_back(r);
        return rows.back();
    };
    const double u = kUnitRoundoff;

    // Diffuse terms against N.L from 1 to denormals and below 0, over random normals.
    {
        detail::Sequence seq{1};
        TermError& lam = row("lambert", "N.L -> 0", 0.0, 0.0);
        TermError& con = row("diffuseContrast (ys 0.3, g 4)", "N.L -> 0", 16 * u, kNoRelBound);
        TermError& on = row("orenNayar (sigma 0.3, 1)", "N.L -> 0, grazing V", 4 * u, kNoRelBound);
        on.conditioned = true;
        for (int i = 0; i < 64; ++i) {
            const DVec3 n = seq.unit();
            for (const double c : detail::kCosines) {
                const Vec3 N = toFloat(n), L = toFloat(atCosine(n, c, seq));
                const float NoL = dot3(N, L);
                const bool lBand = std::abs(dot3(widen(N), widen(L))) < kBand;
                lam.add(lambert(NoL), lambert(static_cast<double>(NoL)));
                con.add(diffuseContrast(N, L, 0.3f, 4.0f),
                        diffuseContrast(widen(N), widen(L), 0.3, 4.0));
                for (const double cv : detail::kCosines) {
                    const Vec3 V = toFloat(atCosine(n, cv, seq));
                    const double NoVd = dot3(widen(N), widen(V));
                    const bool band = lBand || std::abs(NoVd) < kBand;
                    const double cond = std::max(
                        std::min(std::abs(dot3(widen(N), widen(L))), std::abs(NoVd)), 1e-4);
                    for (const float sigma : {0.3f, 1.0f}) {
                        if (on.add(
                                orenNayar(N, L, V, sigma),
                                orenNayar(widen(N), widen(L), widen(V), static_cast<double>(sigma)),
                                band, cond)) {
                            on.worst = "N.L " + std::to_string(c) + " N.V " + std::to_string(cv) +
                                       " sigma " + std::to_string(sigma) + " f " +
                                       std::to_string(orenNayar(N, L, V, sigma)) + " d " +
                                       std::to_string(orenNayar(widen(N), widen(L), widen(V),
                                                                static_cast<double>(sigma)));
                        }
                    }
                }
            }
        }
    }
    // Rim: N.V from 1 to grazing and behind, every power up to the limit 64.
    {
        TermError& rim = row("rimFresnel", "grazing V, power 0 ... 64", 0.0, 32 * u, true);
        for (const double c : detail::kCosines) {
            for (const float p : {0.0f, 0.5f, 1.0f, 2.0f, 5.0f, 16.0f, 64.0f}) {
                const float NoV = static_cast<float>(c);
                rim.add(rimFresnel(NoV, p),
                        rimFresnel(static_cast<double>(NoV), static_cast<double>(p)));
            }
        }
    }
    // The specular lobes: the base towards 1 and towards 0, exponents 0 ... 16384 and beyond.
    {
        TermError& bp = row("blinnPhongLobe (glint, ocean)", "N.H -> 1 and -> 0, e 0 ... 1e5", 0.0,
                            2 * u, true);
        TermError& sp =
            row("specularLobe (sparkle)", "V.R -> 1 and -> 0, e 0 ... 1e5", 0.0, 2 * u, true);
        for (const double c : detail::kLobeBases) {
            const float x = static_cast<float>(c);
            for (const double e : detail::kExponents) {
                const float ef = static_cast<float>(e);
                bp.add(blinnPhongLobe(x, true, ef),
                       blinnPhongLobe(static_cast<double>(x), true, static_cast<double>(ef)));
                sp.add(specularLobe(x, ef),
                       specularLobe(static_cast<double>(x), static_cast<double>(ef)));
            }
        }
    }
    // Vectors: normalising near-zero and denormal vectors, the half vector at L + V -> 0, the
    // reflection of a grazing light.
    {
        detail::Sequence seq{2};
        TermError& nz = row("safeNormalize", "|v| 1 ... 1e-6 ... 0, denormal parts", 4 * u, 4 * u);
        TermError& hv = row("halfVector", "L + V -> 0", 4 * u, 4 * u);
        TermError& rl = row("reflectLight", "N.L -> 0", 4 * u, kNoRelBound);
        for (int i = 0; i < 64; ++i) {
            const DVec3 n = seq.unit();
            for (const double k : {1.0, 1e-3, 1.000001e-6, 0.999999e-6, 1e-7, 1e-20, 1e-40, 0.0}) {
                const Vec3 v = toFloat(n * k);
                const Vec3 fb(0.0f, 1.0f, 0.0f);
                const Vec3 f = safeNormalize(v, fb);
                const DVec3 d = safeNormalize(widen(v), widen(fb));
                for (int c = 0; c < 3; ++c) {
                    nz.add(f[c], d[c]);
                }
            }
            for (const double c : {-1.0, -1.0 + 1e-6, -1.0 + 1e-3, -0.5, 0.0, 0.9, 1.0}) {
                const Vec3 L = toFloat(n), V = toFloat(atCosine(n, c, seq));
                const HalfVector<float> f = halfVector(L, V);
                const HalfVector<double> d = halfVector(widen(L), widen(V));
                if (f.valid && d.valid) { // validity itself is the 1e-12 test on the same sum
                    for (int j = 0; j < 3; ++j) {
                        hv.add(f.H[j], d.H[j]);
                    }
                }
            }
            for (const double c : detail::kCosines) {
                const Vec3 N = toFloat(n), L = toFloat(atCosine(n, c, seq));
                const float NoL = dot3(N, L);
                const Vec3 f = reflectLight(L, N, NoL);
                const DVec3 d = reflectLight(widen(L), widen(N), static_cast<double>(NoL));
                for (int j = 0; j < 3; ++j) {
                    rl.add(f[j], d[j]);
                }
            }
        }
    }
    // The whole pixel, every layer on (sparkle too), both diffuse models, on the hazard grid
    // of N.L and N.V, with the glint exponent at 512 (default) and at the limit 16384, near-zero
    // and denormal normals, denormal albedo: the per-pixel tolerance of the replay diff.
    {
        detail::Sequence seq{3};
        // The bound: 1e-5 + 4 u e |d|, e the largest lobe exponent (a lobe turns a relative
        // input error delta into e delta).
        TermError& px = row("shadePixel total (e_gl 512)", "N.L, N.V -> 0, tiny N and albedo", 1e-5,
                            4 * u * 512);
        px.combined = true;
        TermError& px16 =
            row("shadePixel total (e_gl 16384)", "N.L, N.V -> 0", 1e-5, 4 * u * 16384);
        px16.combined = true;
        for (const DiffuseModel model : {DiffuseModel::Contrast, DiffuseModel::OrenNayar}) {
            ShadingParams p;
            p.sparkle.enabled = true;
            p.diffuse.model = model;
            ShadingParams p16 = p;
            p16.glint.exponent = 16384.0f;
            const MaterialTerms<float> mf = materialTerms<float>(p),
                                       mf16 = materialTerms<float>(p16);
            const MaterialTerms<double> md = materialTerms<double>(p),
                                        md16 = materialTerms<double>(p16);
            for (int i = 0; i < 24; ++i) {
                const DVec3 n = seq.unit();
                for (const double cl : detail::kCosines) {
                    for (const double cv : detail::kCosines) {
                        for (const double scale : {1.0, 1e-3, 1e-7, 1e-40}) {
                            ShadeInput<float> in;
                            in.N = toFloat(n * scale);
                            in.V = toFloat(atCosine(n, cv, seq));
                            in.albedo = scale == 1e-40 ? Vec3(1e-40f) : Vec3(0.8f, 0.6f, 0.4f);
                            in.roughness = static_cast<float>(seq.next());
                            in.sparkle = static_cast<float>(seq.next());
                            const std::array<LightSample<float>, 1> lf{
                                LightSample<float>{toFloat(atCosine(n, cl, seq)), Vec3(1.0f)}};
                            ShadeInput<double> ind;
                            ind.N = widen(in.N);
                            ind.V = widen(in.V);
                            ind.albedo = widen(in.albedo);
                            ind.roughness = static_cast<double>(in.roughness);
                            ind.sparkle = static_cast<double>(in.sparkle);
                            const std::array<LightSample<double>, 1> ld{
                                LightSample<double>{widen(lf[0].L), DVec3(1.0)}};
                            const Vec3 amb(0.05f);
                            const bool band =
                                std::abs(dot3(ind.N, ld[0].L)) < kBand * glm::length(ind.N) ||
                                std::abs(dot3(ind.N, ind.V)) < kBand * glm::length(ind.N);
                            const auto rf = shadePixel<float>(in, mf, amb, lf);
                            const auto rd = shadePixel<double>(ind, md, widen(amb), ld);
                            const auto rf16 = shadePixel<float>(in, mf16, amb, lf);
                            const auto rd16 = shadePixel<double>(ind, md16, widen(amb), ld);
                            for (int c = 0; c < 3; ++c) {
                                if (px.add(rf.total[c], rd.total[c], band)) {
                                    px.worst = "N.L " + std::to_string(cl) + " N.V " +
                                               std::to_string(cv) + " scale " +
                                               std::to_string(scale) + " model " +
                                               std::to_string(static_cast<int>(model)) + " f " +
                                               std::to_string(rf.total[c]) + " d " +
                                               std::to_string(rd.total[c]);
                                }
                                if (scale == 1.0) {
                                    px16.add(rf16.total[c], rd16.total[c], band);
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    return rows;
}

} // namespace sandref::test
