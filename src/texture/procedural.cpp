// Procedural maps of spec §9.0-§9.3 and 8.3: glitter normals (Box-Muller Gaussian slopes,
// sharp mips), sparkle particles, and tileable detail height fields turned into normal maps.
// Every texel depends only on its own hashes, so rows are generated in parallel and the bytes
// are identical for any thread count. Floating-point work is done in double.
#include "sandref/texture/procedural.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "sandref/core/error.h"
#include "sandref/core/parallel.h"

namespace sandref {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kMaxSize = 16384; // same bound as texture files

void checkSize(const char* what, int size) {
    if (size < 1 || size > kMaxSize || (size & (size - 1)) != 0) {
        throw InputError(std::string(what) + ": size " + std::to_string(size) +
                         " must be a power of two in [1, 16384]");
    }
}

void checkRange(const char* what, const char* name, float v, const MapParamRange& r) {
    const float lo = static_cast<float>(r.lo), hi = static_cast<float>(r.hi);
    if (!(v >= lo && v <= hi)) { // written so that NaN fails too
        throw InputError(std::string(what) + ": " + name + " = " + std::to_string(v) +
                         " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
}

template <typename F>
void parallelRows(int height, F&& rowFn) {
    parallelFor(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& r) {
        for (int j = r.begin(); j != r.end(); ++j) {
            rowFn(j);
        }
    });
}

// The description every generated map starts from: named after its generator, linear data, and
// the generator's parameters for the export manifest (texture_io.h); the levels come later.
Texture generatedTexture(const std::string& generator, TexelFormat format,
                         std::vector<std::pair<std::string, double>> params) {
    Texture tex;
    tex.name = generator;
    tex.generator = generator;
    tex.generatorParams = std::move(params);
    tex.format = format;
    tex.colorSpace = ColorSpace::Linear;
    return tex;
}

TextureLevel makeLevel(int w, int h, TexelFormat f) {
    TextureLevel lv;
    lv.width = w;
    lv.height = h;
    lv.bytes.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) *
                        static_cast<std::size_t>(bytesPerTexel(f)),
                    0);
    return lv;
}

std::size_t texelOffset(int i, int j, int w, int bpt) {
    return (static_cast<std::size_t>(j) * static_cast<std::size_t>(w) +
            static_cast<std::size_t>(i)) *
           static_cast<std::size_t>(bpt);
}

// std::lround for 0 <= x < 2^62 (round half away from zero), inline and without a branch:
// x - trunc(x) is exact for every non-negative double, so comparing it with 0.5 decides exactly
// as lround does. Components of a unit normal give x in [0, scale].
long roundNonNegative(double x) {
    const auto t = static_cast<long>(x); // truncation
    return t + static_cast<long>(x - static_cast<double>(t) >= 0.5);
}

// Spec §9.1 packing of a unit normal: c = round(scale * (0.5 n + 0.5)), alpha = scale.
void packNormal8(std::uint8_t* out, const DVec3& n) {
    for (int c = 0; c < 3; ++c) {
        out[c] = static_cast<std::uint8_t>(roundNonNegative(255.0 * (0.5 * n[c] + 0.5)));
    }
    out[3] = 255;
}

void packNormal16(std::uint8_t* out, const DVec3& n) {
    for (int c = 0; c < 4; ++c) {
        const long v = c < 3 ? roundNonNegative(65535.0 * (0.5 * n[c] + 0.5)) : 65535L;
        out[2 * c] = static_cast<std::uint8_t>(v & 0xFF); // little-endian UNORM16
        out[2 * c + 1] = static_cast<std::uint8_t>(v >> 8);
    }
}

// n = normalize(x, y, 1), dividing by the length (one rounding per component).
DVec3 normalFromSlopes(double x, double y) {
    const double len = std::sqrt((x * x + y * y) + 1.0);
    return DVec3(x / len, y / len, 1.0 / len);
}

// Spec §9.1: one glitter level of size w with seed s.
TextureLevel glitterLevel(int w, std::uint32_t s, double sigma, TexelFormat f) {
    TextureLevel lv = makeLevel(w, w, f);
    const int bpt = bytesPerTexel(f);
    parallelRows(w, [&](int j) {
        for (int i = 0; i < w; ++i) {
            const std::uint32_t h1 = texelHash(s, i, j, w);
            const std::uint32_t h2 = pcgHash(h1);
            const double r = std::sqrt(-2.0 * std::log(U01pos(h1))); // Box-Muller radius
            const double phi = kTwoPi * U01(h2);
            const double z0 = r * std::cos(phi);
            const double z1 = r * std::sin(phi);
            const DVec3 n = normalFromSlopes(-sigma * z0, -sigma * z1);
            std::uint8_t* out = lv.bytes.data() + texelOffset(i, j, w, bpt);
            if (f == TexelFormat::RGBA16) {
                packNormal16(out, n);
            } else {
                packNormal8(out, n);
            }
        }
    });
    return lv;
}

// ---- Tileable noise for the detail maps (spec §8.3 [CHOICE], documented in docs/textures.md) ----

// Quintic fade 6t^5 - 15t^4 + 10t^3: C2 continuity, so central-difference normals are smooth.
double fade(double t) {
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
}

// A periodic lattice of g x g cells over the unit tile; lattice values come from the spec §9.0
// hash with k = cj * g + ci, so the noise repeats exactly once per tile.
struct Lattice {
    int g = 1;
    std::vector<double> a, b; // value noise: a = value; gradient noise: (a, b) = unit gradient

    static Lattice make(int cells, std::uint32_t seed, bool gradient) {
        Lattice L;
        L.g = cells;
        const std::size_t n = static_cast<std::size_t>(cells) * static_cast<std::size_t>(cells);
        L.a.resize(n);
        L.b.resize(n);
        for (int cj = 0; cj < cells; ++cj) {
            for (int ci = 0; ci < cells; ++ci) {
                const std::uint32_t h = texelHash(seed, ci, cj, cells);
                const std::size_t k = static_cast<std::size_t>(cj * cells + ci);
                if (gradient) {
                    const double ang = kTwoPi * U01(h);
                    L.a[k] = std::cos(ang);
                    L.b[k] = std::sin(ang);
                } else {
                    L.a[k] = 2.0 * U01(h) - 1.0; // value in [-1, 1)
                    L.b[k] = 0.0;
                }
            }
        }
        return L;
    }

    std::size_t at(int ci, int cj) const {
        ci = ((ci % g) + g) % g; // wrap to the tile: this is what makes the map seamless
        cj = ((cj % g) + g) % g;
        return static_cast<std::size_t>(cj * g + ci);
    }

    // Value noise at tile position (x, y) in [0, 1)^2, range [-1, 1].
    double value(double x, double y) const {
        const double fx = x * g, fy = y * g;
        const int ci = static_cast<int>(std::floor(fx)), cj = static_cast<int>(std::floor(fy));
        const double tx = fade(fx - ci), ty = fade(fy - cj);
        const double v00 = a[at(ci, cj)], v10 = a[at(ci + 1, cj)];
        const double v01 = a[at(ci, cj + 1)], v11 = a[at(ci + 1, cj + 1)];
        const double r0 = v00 + tx * (v10 - v00), r1 = v01 + tx * (v11 - v01);
        return r0 + ty * (r1 - r0);
    }

    // Gradient (Perlin) noise at tile position (x, y), in cell units (range about [-0.7, 0.7]).
    double gradient(double x, double y) const {
        const double fx = x * g, fy = y * g;
        const int ci = static_cast<int>(std::floor(fx)), cj = static_cast<int>(std::floor(fy));
        const double dx = fx - ci, dy = fy - cj;
        const auto corner = [&](int oi, int oj) {
            const std::size_t k = at(ci + oi, cj + oj);
            return a[k] * (dx - oi) + b[k] * (dy - oj);
        };
        const double tx = fade(dx), ty = fade(dy);
        const double n00 = corner(0, 0), n10 = corner(1, 0), n01 = corner(0, 1), n11 = corner(1, 1);
        const double r0 = n00 + tx * (n10 - n00), r1 = n01 + tx * (n11 - n01);
        return r0 + ty * (r1 - r0);
    }
};

// Per-map constants draw from a hash chain separate from the texel hashes: c(m) = pcg(pcg(S) + m).
double mapUniform(std::uint32_t seed, std::uint32_t m) {
    return U01(pcgHash(pcgHash(seed) + m));
}

// Wind ripples: a few asymmetric sinusoidal crests with integer wave vectors (whole numbers of
// wavelengths per tile, so the map tiles exactly), their phase warped by tileable value noise.
struct WavyField {
    struct Wave {
        double kx, ky, amp, phase;
    };
    static constexpr int kWaves = 3;
    Wave waves[kWaves]{};
    Lattice warp0, warp1;

    explicit WavyField(std::uint32_t seed) {
        // Wave vectors in cycles per tile (wind along +x); 14 cycles = 36.6 texels at 512.
        constexpr double kK[kWaves][2] = {{14.0, 1.0}, {17.0, -2.0}, {11.0, 3.0}};
        constexpr double kWeight[kWaves] = {1.0, 0.45, 0.3};
        // Ripple index (wavelength / crest-to-trough height) of about 12.5: amplitude 1/25.
        constexpr double kHeightPerWavelength = 1.0 / 25.0;
        for (int m = 0; m < kWaves; ++m) {
            const double k = std::sqrt(kK[m][0] * kK[m][0] + kK[m][1] * kK[m][1]);
            waves[m] = Wave{kK[m][0], kK[m][1], kWeight[m] * kHeightPerWavelength / k,
                            mapUniform(seed, static_cast<std::uint32_t>(m))};
        }
        warp0 = Lattice::make(3, seed ^ 0x57A2B001u, false);
        warp1 = Lattice::make(6, seed ^ 0x57A2B002u, false);
    }

    // Asymmetric profile in the phase t (cycles): sin(2 pi t - q sin(2 pi t)) rises with slope
    // factor (1 - q) (gentle windward side) and falls with (1 + q) (steep lee side).
    static double profile(double t) {
        constexpr double kSkew = 0.5; // lee/stoss slope ratio (1 + q) / (1 - q) = 3
        const double a = kTwoPi * t;
        return std::sin(a - kSkew * std::sin(a));
    }

    double height(double x, double y) const {
        // Phase warp in cycles: bends and meanders the crests (gradient adds ~3 cycles/tile).
        const double w = 0.8 * warp0.value(x, y) + 0.3 * warp1.value(x, y);
        double h = 0.0;
        for (const Wave& wv : waves) {
            h += wv.amp * profile(wv.kx * x + wv.ky * y + wv.phase + w);
        }
        return h;
    }
};

// Fine isotropic detail: four octaves of tileable gradient noise, 8..64 cells per tile.
struct SmallField {
    static constexpr int kOctaves = 4;
    Lattice oct[kOctaves];
    static constexpr double kSlopeWeight[kOctaves] = {1.0, 0.8, 0.6, 0.45};
    static constexpr double kSlopeScale = 0.12; // sets the RMS slope to ~0.1 per axis

    explicit SmallField(std::uint32_t seed) {
        for (int o = 0; o < kOctaves; ++o) {
            oct[o] =
                Lattice::make(8 << o, seed + static_cast<std::uint32_t>(o) * 0x9E3779B9u, true);
        }
    }

    double height(double x, double y) const {
        double h = 0.0;
        for (int o = 0; o < kOctaves; ++o) {
            // Dividing by the cell count keeps each octave's slope independent of its frequency.
            h += kSlopeScale * kSlopeWeight[o] * oct[o].gradient(x, y) / oct[o].g;
        }
        return h;
    }
};

template <typename Field>
void heightGrid(const Field& field, int w, std::vector<double>& hgt) {
    hgt.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(w));
    parallelRows(w, [&](int j) {
        const double y = (j + 0.5) / w; // texel centres
        for (int i = 0; i < w; ++i) {
            hgt[static_cast<std::size_t>(j) * static_cast<std::size_t>(w) +
                static_cast<std::size_t>(i)] = field.height((i + 0.5) / w, y);
        }
    });
}

} // namespace

Texture makeGlitterMap(const GlitterMapParams& p) {
    checkSize("glitter map", p.size);
    checkRange("glitter map", "sigma", p.sigma, kGlitterSigmaRange);
    // Spec §9.1: 8-bit slope steps (0.0078) become visible for small sigma.
    const TexelFormat format = p.sigma < 0.1f ? TexelFormat::RGBA16 : TexelFormat::RGBA8;
    Texture tex = generatedTexture("glitter", format,
                                   {{"size", p.size},
                                    {"seed", p.seed},
                                    {"tile", p.tile},
                                    {"sigma", p.sigma},
                                    {"sharpMips", p.sharpMips ? 1.0 : 0.0}});
    const double sigma = static_cast<double>(p.sigma);
    if (p.sharpMips) {
        const int n = mipLevelCount(p.size, p.size);
        for (int l = 0; l < n; ++l) {
            tex.levels.push_back(
                glitterLevel(p.size >> l, glitterLevelSeed(p.seed, l), sigma, tex.format));
        }
    } else {
        tex.levels.push_back(glitterLevel(p.size, p.seed, sigma, tex.format));
        buildBoxMips(tex);
    }
    return tex;
}

Texture makeSparkleMap(const SparkleMapParams& p) {
    checkSize("sparkle map", p.size);
    checkRange("sparkle map", "density", p.density, kSparkleDensityRange);
    checkRange("sparkle map", "radius", p.radius, kSparkleRadiusRange);
    Texture tex = generatedTexture("sparkle", TexelFormat::R8,
                                   {{"size", p.size},
                                    {"seed", p.seed},
                                    {"tile", p.tile},
                                    {"density", p.density},
                                    {"radius", p.radius}});
    const int w = p.size;
    const double rho = static_cast<double>(p.density);
    // Spec §9.2, pass 1: centre amplitudes (0 where there is no centre).
    std::vector<double> amp(static_cast<std::size_t>(w) * static_cast<std::size_t>(w), 0.0);
    parallelRows(w, [&](int j) {
        for (int i = 0; i < w; ++i) {
            const std::uint32_t h1 = texelHash(p.seed, i, j, w);
            if (U01(h1) < rho) {
                amp[texelOffset(i, j, w, 1)] = 0.5 + 0.5 * U01(pcgHash(h1));
            }
        }
    });
    // Pass 2: max over the centres within radius r (wrap-around offsets; max is order-free).
    const double r = static_cast<double>(p.radius);
    const int reach = static_cast<int>(std::floor(r));
    TextureLevel lv = makeLevel(w, w, TexelFormat::R8);
    parallelRows(w, [&](int j) {
        for (int i = 0; i < w; ++i) {
            double v = 0.0;
            for (int dj = -reach; dj <= reach; ++dj) {
                for (int di = -reach; di <= reach; ++di) {
                    if (static_cast<double>(di * di + dj * dj) > r * r) {
                        continue;
                    }
                    const int ii = ((i + di) % w + w) % w, jj = ((j + dj) % w + w) % w;
                    v = std::max(v, amp[texelOffset(ii, jj, w, 1)]);
                }
            }
            lv.bytes[texelOffset(i, j, w, 1)] = static_cast<std::uint8_t>(std::lround(255.0 * v));
        }
    });
    tex.levels.push_back(std::move(lv));
    buildBoxMips(tex);
    return tex;
}

Texture makeDetailMap(const DetailMapParams& p) {
    checkSize("detail map", p.size);
    checkRange("detail map", "amplitude", p.amplitude, kDetailAmplitudeRange);
    const bool wavy = p.kind == DetailKind::Wavy;
    Texture tex = generatedTexture(
        wavy ? "detail-wavy" : "detail-small", TexelFormat::RGBA8,
        {{"size", p.size}, {"seed", p.seed}, {"tile", p.tile}, {"amplitude", p.amplitude}});
    const int w = p.size;
    std::vector<double> hgt;
    if (wavy) {
        heightGrid(WavyField(p.seed), w, hgt);
    } else {
        heightGrid(SmallField(p.seed), w, hgt);
    }
    // Central differences with wrap-around neighbours (the grid is one period of the field);
    // heights are in tile units, so (W / 2) * difference is the slope per unit of distance.
    const double amplitude = static_cast<double>(p.amplitude);
    const double scale = 0.5 * w * amplitude;
    TextureLevel lv = makeLevel(w, w, TexelFormat::RGBA8);
    parallelRows(w, [&](int j) {
        const int jm = (j + w - 1) % w, jp = (j + 1) % w;
        for (int i = 0; i < w; ++i) {
            const int im = (i + w - 1) % w, ip = (i + 1) % w;
            const double gx = hgt[texelOffset(ip, j, w, 1)] - hgt[texelOffset(im, j, w, 1)];
            const double gy = hgt[texelOffset(i, jp, w, 1)] - hgt[texelOffset(i, jm, w, 1)];
            // Height-field normal (-dh/dx, -dh/dy, 1), normalised (spec §8.1 tangent space).
            packNormal8(lv.bytes.data() + texelOffset(i, j, w, 4),
                        normalFromSlopes(-scale * gx, -scale * gy));
        }
    });
    tex.levels.push_back(std::move(lv));
    buildBoxMips(tex);
    return tex;
}

} // namespace sandref
