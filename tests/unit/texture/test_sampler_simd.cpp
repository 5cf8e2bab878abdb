// The sampler's vector kernels: on every SIMD target this CPU runs, random lookups (every
// format and colour space, wrap mode and filter, anisotropy up to 16, magnified and minified,
// non-power-of-two sizes, extreme derivatives, NaN/Inf coordinates) return exactly the bits of
// the SCALAR target, and a batch of lookups (a lane per lookup) returns the bits of the same
// lookups one by one, whatever the batch size (docs/performance.md, "Sampler (SIMD)"). The
// probe's scalar trace of a lookup (texture/sampler_trace.h) returns the kernels' bits too.
#include <catch2/catch.hpp>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "sandref/core/simd.h"
#include "sandref/texture/sampler.h"
#include "sandref/texture/sampler_trace.h"
#include "sandref/texture/texture.h"
#include "src/texture/sampler_lookups.h"
#include "support/bits.h"
#include "support/simd.h"

using namespace sandref;

namespace {

std::uint32_t bitsOf(float f) {
    std::uint32_t u = 0;
    std::memcpy(&u, &f, sizeof u);
    return u;
}

struct Case {
    std::string name;
    TexelFormat format;
    ColorSpace cs;
    int w, h;
};

// Random texel bytes at level 0, box-filtered mips; RGBA32F holds random finite floats.
Texture randomTexture(const Case& c, std::mt19937& rng) {
    Texture t;
    t.name = c.name;
    t.format = c.format;
    t.colorSpace = c.cs;
    const std::size_t n = static_cast<std::size_t>(c.w) * static_cast<std::size_t>(c.h);
    TextureLevel lv{
        c.w, c.h, std::vector<std::uint8_t>(n * static_cast<std::size_t>(bytesPerTexel(c.format)))};
    if (c.format == TexelFormat::RGBA32F) {
        std::uniform_real_distribution<float> val(-4.0f, 4.0f);
        for (std::size_t k = 0; k < 4 * n; ++k) {
            const float f = val(rng);
            std::memcpy(lv.bytes.data() + 4 * k, &f, 4);
        }
    } else {
        for (std::uint8_t& b : lv.bytes) {
            b = static_cast<std::uint8_t>(rng() & 0xff);
        }
    }
    t.levels.push_back(std::move(lv));
    buildBoxMips(t);
    return t;
}

std::vector<Texture> randomTextures(const std::vector<Case>& cases, std::mt19937& rng) {
    std::vector<Texture> textures;
    for (const Case& c : cases) {
        textures.push_back(randomTexture(c, rng));
    }
    return textures;
}

// One texture of each texel format and colour space the batch tests cover.
std::vector<Case> everyFormat() {
    return {
        {"rgba8", TexelFormat::RGBA8, ColorSpace::Linear, 256, 128},
        {"rgba8-srgb", TexelFormat::RGBA8, ColorSpace::SRGB, 37, 19},
        {"r8", TexelFormat::R8, ColorSpace::Linear, 13, 7},
        {"rgba16", TexelFormat::RGBA16, ColorSpace::Linear, 33, 64},
        {"rgba32f", TexelFormat::RGBA32F, ColorSpace::Linear, 20, 12},
    };
}

struct Lookup {
    SamplerDesc s;
    Vec2 uv, dx, dy;
};

float randomCoordinate(std::mt19937& rng) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    std::uniform_real_distribution<float> unit(-0.25f, 1.25f);
    switch (rng() % 16) {
    case 0: return nan;
    case 1: return inf;
    case 2: return -inf;
    case 3: return std::uniform_real_distribution<float>(-3e9f, 3e9f)(rng); // past +-2^30
    case 4: return std::uniform_real_distribution<float>(-200.0f, 200.0f)(rng);
    case 5: return -0.0f;
    case 6: return -1e-9f; // u - floor(u) rounds to 1
    default: return unit(rng);
    }
}

float randomDerivative(std::mt19937& rng) {
    switch (rng() % 24) {
    case 0: return 0.0f;
    case 1: return std::numeric_limits<float>::quiet_NaN();
    case 2: return std::numeric_limits<float>::infinity();
    case 3: return 3e38f; // squares overflow
    default: {
        // |d| log-uniform over 1e-7 .. 10 (normalised units): magnified to heavily minified.
        const float e = std::uniform_real_distribution<float>(-7.0f, 1.0f)(rng);
        const float mag = std::pow(10.0f, e);
        return (rng() & 1) ? mag : -mag;
    }
    }
}

Lookup randomLookup(std::mt19937& rng) {
    Lookup l;
    const Filter filters[] = {Filter::Nearest,   Filter::Bilinear,  Filter::Trilinear,
                              Filter::Trilinear, Filter::Trilinear, Filter::NearestLod0};
    const Wrap wraps[] = {Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat};
    l.s.filter = filters[rng() % 6];
    l.s.wrapU = wraps[rng() % 3];
    l.s.wrapV = wraps[rng() % 3];
    const int anisos[] = {1, 2, 4, 5, 8, 11, 16, 16, 16, 40};
    l.s.maxAniso = anisos[rng() % 10];
    if (rng() % 5 == 0) {
        l.s.lodBias = std::uniform_real_distribution<float>(-3.0f, 3.0f)(rng);
    }
    if (rng() % 6 == 0) {
        l.s.subTexelBits = static_cast<int>(rng() % 30);
        l.s.mipFractionBits = static_cast<int>(rng() % 30);
    }
    l.uv = Vec2(randomCoordinate(rng), randomCoordinate(rng));
    l.dx = Vec2(randomDerivative(rng), randomDerivative(rng));
    if (rng() % 4 == 0) { // a long thin footprint: the minor axis a fraction of the major one
        const float k = std::uniform_real_distribution<float>(0.0f, 0.2f)(rng);
        l.dy = Vec2(-l.dx.y * k, l.dx.x * k);
    } else {
        l.dy = Vec2(randomDerivative(rng), randomDerivative(rng));
    }
    return l;
}

// sample() and sampleRgb() of every lookup on every texture, as bits.
std::vector<std::uint32_t> runAll(const std::vector<Texture>& textures,
                                  const std::vector<Lookup>& lookups) {
    std::vector<std::uint32_t> out;
    out.reserve(textures.size() * lookups.size() * 7);
    for (const Texture& t : textures) {
        for (const Lookup& l : lookups) {
            const Vec4 c = sample(t, l.s, l.uv, l.dx, l.dy);
            const Vec3 rgb = sampleRgb(t, l.s, l.uv, l.dx, l.dy);
            for (int k = 0; k < 4; ++k) {
                out.push_back(bitsOf(c[k]));
            }
            for (int k = 0; k < 3; ++k) {
                out.push_back(bitsOf(rgb[k]));
            }
        }
    }
    return out;
}

} // namespace

TEST_CASE("sample: every SIMD target returns the SCALAR target's bits",
          "[texture][sampler][simd]") {
    std::mt19937 rng(0x5A3F1E);
    const std::vector<Case> cases = {
        {"rgba8", TexelFormat::RGBA8, ColorSpace::Linear, 64, 32},
        {"rgba8-srgb", TexelFormat::RGBA8, ColorSpace::SRGB, 37, 19},
        {"r8", TexelFormat::R8, ColorSpace::Linear, 13, 7},
        {"r8-srgb", TexelFormat::R8, ColorSpace::SRGB, 16, 16},
        {"rgba16", TexelFormat::RGBA16, ColorSpace::Linear, 33, 64},
        {"rgba32f", TexelFormat::RGBA32F, ColorSpace::Linear, 20, 12},
        {"rgba8-1x1", TexelFormat::RGBA8, ColorSpace::Linear, 1, 1},
        {"rgba8-strip", TexelFormat::RGBA8, ColorSpace::Linear, 128, 3},
    };
    const std::vector<Texture> textures = randomTextures(cases, rng);
    std::vector<Lookup> lookups;
    for (int k = 0; k < 4000; ++k) {
        lookups.push_back(randomLookup(rng));
    }

    std::vector<std::uint32_t> reference;
    {
        const test::SimdTargetReset reset;
        forceSimdTarget("SCALAR");
        reference = runAll(textures, lookups);
    }
    // sampleRgb is sample's x, y, z.
    std::size_t rgbDiff = 0;
    for (std::size_t k = 0; k < reference.size(); k += 7) {
        for (std::size_t c = 0; c < 3; ++c) {
            rgbDiff += reference[k + c] == reference[k + 4 + c] ? 0 : 1;
        }
    }
    CHECK(rgbDiff == 0);

    test::forEachSimdTarget([&](const SimdTarget&) {
        const std::vector<std::uint32_t> got = runAll(textures, lookups);
        REQUIRE(got.size() == reference.size());
        std::size_t diff = 0;
        for (std::size_t k = 0; k < got.size(); ++k) {
            diff += got[k] == reference[k] ? 0 : 1;
        }
        CHECK(diff == 0);
    });
}

TEST_CASE("sample: 8-bit UNORM decode is the correctly rounded division c / 255",
          "[texture][sampler][simd]") {
    // The table by its definition.
    const std::array<float, 256>& table = unorm8ToFloatTable();
    int diff = 0;
    for (int c = 0; c < 256; ++c) {
        diff += bitsOf(table[static_cast<std::size_t>(c)]) == bitsOf(static_cast<float>(c) / 255.0f)
                    ? 0
                    : 1;
    }
    CHECK(diff == 0);
    // The vector kernel (a division per channel): a 256x1 RGBA8 texture holding every code
    // in each channel, read by bilinear lookups at texel centres (weights exactly 0 and 1, so
    // the result is the decoded texel), in one batch and one by one, on every target.
    Texture t;
    t.format = TexelFormat::RGBA8;
    t.colorSpace = ColorSpace::Linear;
    TextureLevel lv{256, 1, std::vector<std::uint8_t>(256 * 4)};
    for (int c = 0; c < 256; ++c) {
        const auto k = static_cast<std::size_t>(c);
        lv.bytes[4 * k + 0] = static_cast<std::uint8_t>(c);
        lv.bytes[4 * k + 1] = static_cast<std::uint8_t>(255 - c);
        lv.bytes[4 * k + 2] = static_cast<std::uint8_t>((c * 7) & 255);
        lv.bytes[4 * k + 3] = static_cast<std::uint8_t>((c * 13 + 5) & 255);
    }
    t.levels.push_back(lv);
    SamplerDesc s;
    s.filter = Filter::Bilinear;
    s.wrapU = s.wrapV = Wrap::ClampToEdge;
    std::vector<Vec2> uv(256), zero(256, Vec2(0.0f));
    for (int c = 0; c < 256; ++c) {
        uv[static_cast<std::size_t>(c)] = Vec2((static_cast<float>(c) + 0.5f) / 256.0f, 0.5f);
    }
    test::forEachSimdTarget([&](const SimdTarget&) {
        std::vector<Vec4> batch(256);
        sampleBatch(t, s, 256, uv.data(), zero.data(), zero.data(), batch.data());
        int wrong = 0;
        for (int c = 0; c < 256; ++c) {
            const auto k = static_cast<std::size_t>(c);
            const Vec4 one = sample(t, s, uv[k], zero[k], zero[k]);
            for (int ch = 0; ch < 4; ++ch) {
                const float want = table[lv.bytes[4 * k + static_cast<std::size_t>(ch)]];
                wrong += bitsOf(batch[k][ch]) == bitsOf(want) ? 0 : 1;
                wrong += bitsOf(one[ch]) == bitsOf(want) ? 0 : 1;
            }
        }
        CHECK(wrong == 0);
    });
}

TEST_CASE("sampleBatch: a batch returns the bits of its lookups one by one, on every target",
          "[texture][sampler][simd]") {
    std::mt19937 rng(0xB47C4);
    const std::vector<Texture> textures = randomTextures(everyFormat(), rng);
    // One sampler per batch (a batch shares its SamplerDesc), lookups of every footprint, so a
    // batch mixes first mip levels, blend weights and probe counts; sizes cross the sampler's
    // 64-lookup chunks and the 4-lane small-batch path. A vector with a NaN, infinite or huge
    // lane takes the sampler's checked texel coordinates (FloorToInt with the NaN replacement
    // and clamp), a lone finite lookup the unchecked ones, so this also compares the two.
    std::vector<SamplerDesc> samplers;
    for (int k = 0; k < 12; ++k) {
        samplers.push_back(randomLookup(rng).s);
    }
    const std::size_t sizes[] = {1, 2, 4, 5, 17, 64, 65, 150};
    test::forEachSimdTarget([&](const SimdTarget&) {
        std::size_t diff = 0, compared = 0;
        for (const Texture& t : textures) {
            for (const SamplerDesc& sd : samplers) {
                for (const std::size_t n : sizes) {
                    std::vector<Vec2> uv(n), dx(n), dy(n);
                    for (std::size_t k = 0; k < n; ++k) {
                        const Lookup l = randomLookup(rng);
                        uv[k] = l.uv;
                        dx[k] = l.dx;
                        dy[k] = l.dy;
                    }
                    std::vector<Vec4> all(n), rgb(n);
                    sampleBatch(t, sd, n, uv.data(), dx.data(), dy.data(), all.data());
                    sampleRgbBatch(t, sd, n, uv.data(), dx.data(), dy.data(), rgb.data());
                    for (std::size_t k = 0; k < n; ++k) {
                        const Vec4 one = sample(t, sd, uv[k], dx[k], dy[k]);
                        const Vec3 oneRgb = sampleRgb(t, sd, uv[k], dx[k], dy[k]);
                        for (int c = 0; c < 4; ++c) {
                            diff += test::sameBits(all[k][c], one[c]) ? 0 : 1;
                        }
                        for (int c = 0; c < 3; ++c) {
                            diff += test::sameBits(rgb[k][c], oneRgb[c]) ? 0 : 1;
                        }
                        compared += 7;
                    }
                }
            }
        }
        CHECK(compared == 5u * 12u * 308u * 7u);
        CHECK(diff == 0);
    });
}

TEST_CASE("sampleColumns: lookups as columns return the bits of each lookup alone, on every target",
          "[texture][sampler][simd]") {
    // The column form the resolve uses: for every filter and format, sizes across the 64-lookup
    // chunks, a scale of 1 (values unchanged) and of 1/3 (compared with pairs scaled by the
    // caller), batches whose lookups share one footprint (the sampler's whole-chunk group,
    // stored a vector at a time) and batches of mixed footprints (one group per first level),
    // and with some output columns null. A null column and, for channels 3, the fourth one
    // must be left as they were.
    std::mt19937 rng(0xC01C5);
    std::vector<Texture> textures = randomTextures(everyFormat(), rng);
    textures.push_back(Texture{}); // no texels: 0 (alpha 1)
    std::vector<SamplerDesc> samplers;
    for (int k = 0; k < 8; ++k) {
        samplers.push_back(randomLookup(rng).s);
    }
    samplers[0].filter = Filter::Trilinear;
    samplers[0].maxAniso = 16;
    samplers[1].filter = Filter::Nearest;
    samplers[2].filter = Filter::NearestLod0;
    const std::size_t sizes[] = {1, 3, 4, 5, 17, 64, 65, 150};
    const float sentinel = -7.25f;
    test::forEachSimdTarget([&](const SimdTarget&) {
        std::size_t diff = 0, untouched = 0, compared = 0;
        for (const Texture& t : textures) {
            for (const SamplerDesc& sd : samplers) {
                for (const std::size_t n : sizes) {
                    for (int variant = 0; variant < 4; ++variant) {
                        const bool shared = (variant & 1) != 0; // one footprint for the batch
                        const float scale = (variant & 2) != 0 ? 1.0f / 3.0f : 1.0f;
                        std::vector<float> col[6];
                        for (auto& c : col) {
                            c.resize(n);
                        }
                        const Lookup base = randomLookup(rng);
                        for (std::size_t k = 0; k < n; ++k) {
                            const Lookup l = randomLookup(rng);
                            const Lookup& f = shared ? base : l;
                            col[0][k] = std::uniform_real_distribution<float>(-2.0f, 3.0f)(rng);
                            col[1][k] = l.uv.y;
                            col[2][k] = f.dx.x;
                            col[3][k] = f.dx.y;
                            col[4][k] = f.dy.x;
                            col[5][k] = f.dy.y;
                        }
                        LookupColumns in;
                        in.u = col[0].data();
                        in.v = col[1].data();
                        in.dudx = col[2].data();
                        in.dvdx = col[3].data();
                        in.dudy = col[4].data();
                        in.dvdy = col[5].data();
                        in.scale = scale;
                        std::vector<Vec2> uv(n), dx(n), dy(n);
                        for (std::size_t k = 0; k < n; ++k) {
                            uv[k] = Vec2(col[0][k], col[1][k]) * scale;
                            dx[k] = Vec2(col[2][k], col[3][k]) * scale;
                            dy[k] = Vec2(col[4][k], col[5][k]) * scale;
                        }
                        // The reference: each lookup alone (sample() is a batch of one, which
                        // takes none of the whole-vector paths).
                        std::vector<Vec4> all(n), rgb(n);
                        for (std::size_t k = 0; k < n; ++k) {
                            all[k] = sample(t, sd, uv[k], dx[k], dy[k]);
                            rgb[k] = Vec4(sampleRgb(t, sd, uv[k], dx[k], dy[k]), 0.0f);
                        }
                        for (const int channels : {3, 4}) {
                            std::vector<float> out[4];
                            for (auto& o : out) {
                                o.assign(n, sentinel);
                            }
                            // Column 1 null in every other call.
                            const bool skip1 = (variant + channels) % 2 == 0;
                            float* const cols[4] = {out[0].data(), skip1 ? nullptr : out[1].data(),
                                                    out[2].data(), out[3].data()};
                            sampleColumns(t, sd, n, in, cols, channels);
                            for (std::size_t k = 0; k < n; ++k) {
                                const Vec4& want = channels == 3 ? rgb[k] : all[k];
                                for (int c = 0; c < 4; ++c) {
                                    const float got = out[c][k];
                                    if ((c == 1 && skip1) || (c == 3 && channels == 3)) {
                                        untouched += test::sameBits(got, sentinel) ? 1 : 0;
                                        continue;
                                    }
                                    diff += test::sameBits(got, want[c]) ? 0 : 1;
                                    ++compared;
                                }
                            }
                        }
                    }
                }
            }
        }
        // Per texture, sampler and variant: 309 lookups; channels 3 compares 3 columns and leaves
        // 1 (column 3), channels 4 compares 4; column 1 is skipped in one of the two calls.
        CHECK(compared == 6u * 8u * 4u * 309u * 6u);
        CHECK(untouched == 6u * 8u * 4u * 309u * 2u);
        CHECK(diff == 0);
    });
}

TEST_CASE("sampleBatch: the unchecked texel coordinates equal the checked ones up to their limit",
          "[texture][sampler][simd]") {
    // A vector whose lookups all lie below 2^21 texels at level 0 takes FloorToInt's unchecked
    // form (the floor's integer from the bits of f + 1.5 2^23); a vector with a NaN lane takes
    // the checked form (conversion instruction). Lookups on both sides of the limit, negative
    // and positive, each alone (unchecked where in range) and in a batch where every fourth
    // lookup is NaN (so that every vector of every target takes the checked form), must give
    // the same bits. 16x anisotropic, so the probes move along the footprint.
    std::mt19937 rng(0x5EED21);
    const std::vector<Case> cases = {
        {"rgba8", TexelFormat::RGBA8, ColorSpace::Linear, 256, 128},
        {"rgba16", TexelFormat::RGBA16, ColorSpace::Linear, 64, 32},
    };
    const std::vector<Texture> textures = randomTextures(cases, rng);
    SamplerDesc sd;
    sd.filter = Filter::Trilinear;
    sd.maxAniso = 16;
    test::forEachSimdTarget([&](const SimdTarget&) {
        std::size_t diff = 0, compared = 0;
        for (const Texture& t : textures) {
            const float w = static_cast<float>(t.levels[0].width);
            const float limitU = 2097152.0f / w; // 2^21 texels
            const Vec2 nan(std::numeric_limits<float>::quiet_NaN(), 0.5f);
            std::vector<Vec2> uv;
            for (const float s : {0.25f, 0.5f, 0.9f, 0.99f, 0.999f, 1.001f, 1.5f, 1.99f}) {
                for (const float sign : {1.0f, -1.0f}) {
                    const float jitter = std::uniform_real_distribution<float>(0.0f, 1.0f)(rng);
                    uv.push_back(nan);
                    uv.emplace_back(sign * (s * limitU + jitter), 0.37f * jitter);
                    uv.emplace_back(0.3f * jitter, sign * (s * limitU - jitter));
                    uv.emplace_back(sign * s * limitU, -sign * s * limitU * 0.5f);
                }
            }
            const std::size_t n = uv.size();
            // Footprints of 8 texels along u (or v) and 1 across: 8 probes, level 0 to 1.
            std::vector<Vec2> dx(n, Vec2(8.5f / w, 0.0f)), dy(n, Vec2(0.0f, 1.0f / w));
            std::vector<Vec4> all(n);
            sampleBatch(t, sd, n, uv.data(), dx.data(), dy.data(), all.data());
            for (std::size_t k = 0; k < n; ++k) {
                if (k % 4 == 0) {
                    continue; // the NaN lookups
                }
                const Vec4 one = sample(t, sd, uv[k], dx[k], dy[k]);
                for (int c = 0; c < 4; ++c) {
                    diff += test::sameBits(all[k][c], one[c]) ? 0 : 1;
                    // A finite, filtered result: the lookups were not all thrown out.
                    CHECK(std::isfinite(one[c]));
                }
                compared += 4;
            }
        }
        CHECK(compared == 2u * 48u * 4u);
        CHECK(diff == 0);
    });
}

TEST_CASE("traceLookup: the scalar trace returns the kernels' value bit for bit, float and double",
          "[texture][sampler][simd][probe]") {
    // Random lookups of every kind (randomLookup: NaN, infinite and huge coordinates, every
    // filter, wrap, anisotropy, bias and quantisation) on every format, and a texture without
    // texels: the trace's value has sample()'s bits, and in double the double sampleBatch's.
    std::mt19937 rng(0x7ACE5);
    std::vector<Texture> textures = randomTextures(everyFormat(), rng);
    textures.push_back(Texture{});
    std::size_t diff = 0, diffDouble = 0, compared = 0, probesSeen = 0, twoLevels = 0;
    for (int k = 0; k < 3000; ++k) {
        const Lookup l = randomLookup(rng);
        for (const Texture& t : textures) {
            const Vec4 want = sample(t, l.s, l.uv, l.dx, l.dy);
            const LookupTrace tr = traceLookup(t, l.s, l.uv, l.dx, l.dy);
            const DVec2 uv(l.uv), dx(l.dx), dy(l.dy);
            DVec4 wantD;
            sampleBatch(t, l.s, 1, &uv, &dx, &dy, &wantD);
            const LookupTraceT<double> trD = traceLookup(t, l.s, uv, dx, dy);
            for (int c = 0; c < 4; ++c) {
                diff += test::sameBitsOrNaN(tr.value[c], want[c]) ? 0 : 1;
                diffDouble += std::bit_cast<std::uint64_t>(trD.value[c]) ==
                                          std::bit_cast<std::uint64_t>(wantD[c]) ||
                                      (std::isnan(trD.value[c]) && std::isnan(wantD[c]))
                                  ? 0
                                  : 1;
            }
            compared += 4;
            probesSeen += tr.probes.size() > 1 ? 1 : 0;
            twoLevels += !tr.probes.empty() && tr.probes[0].levels.size() == 2 ? 1 : 0;
            // The footprint the trace reports is computeLod's.
            if (!t.levels.empty()) {
                const LodInfo lod = computeLod(t, l.s, l.dx, l.dy);
                diff += test::sameBitsOrNaN(lod.lambda, tr.lambda) ? 0 : 1;
                diff += lod.probes == tr.probeCount ? 0 : 1;
            }
        }
    }
    CHECK(compared == 3000u * 6u * 4u);
    CHECK(diff == 0);
    CHECK(diffDouble == 0);
    // The random lookups exercise the anisotropic and the two-level paths.
    CHECK(probesSeen > 500);
    CHECK(twoLevels > 500);
}

TEST_CASE("traceLookup: texel indices, weights and edge distance by hand", "[texture][probe]") {
    // An 8x4 RGBA8 texture whose texel (i, j) holds codes (i, j, 10 i + j, 255).
    Texture t;
    t.format = TexelFormat::RGBA8;
    TextureLevel lv{8, 4, std::vector<std::uint8_t>(8 * 4 * 4)};
    for (int j = 0; j < 4; ++j) {
        for (int i = 0; i < 8; ++i) {
            std::uint8_t* p = lv.bytes.data() + 4 * (j * 8 + i);
            p[0] = static_cast<std::uint8_t>(i);
            p[1] = static_cast<std::uint8_t>(j);
            p[2] = static_cast<std::uint8_t>(10 * i + j);
            p[3] = 255;
        }
    }
    t.levels.push_back(lv);
    SamplerDesc s;
    s.filter = Filter::Nearest;
    // u W = 2.9995 (texel 2, 0.0005 from its right edge), v H = 1.25 (texel 1, 0.25 from its
    // lower edge); repeat wraps u = 1.375 to texel 3.
    const LookupTrace a =
        traceLookup(t, s, Vec2(2.9995f / 8.0f, 1.25f / 4.0f), Vec2(0.0f), Vec2(0.0f));
    REQUIRE(a.probes.size() == 1);
    REQUIRE(a.probes[0].levels[0].texels.size() == 1);
    const TexelRead& r = a.probes[0].levels[0].texels[0];
    CHECK(r.i == 2);
    CHECK(r.j == 1);
    CHECK(r.index == 10u);
    CHECK(r.stored == std::vector<double>{2.0, 1.0, 21.0, 255.0});
    CHECK(a.edgeDistance.x == Approx(0.0005f).margin(1e-6));
    CHECK(a.edgeDistance.y == 0.25f);
    CHECK(a.nearestEdge == a.edgeDistance.x);
    const LookupTrace w = traceLookup(t, s, Vec2(1.375f, 0.0f), Vec2(0.0f), Vec2(0.0f));
    CHECK(w.probes[0].levels[0].texels[0].i == 3);
    // Bilinear at texel coordinate (x, y) = (u W - 1/2, v H - 1/2) = (1.25, 2.5): texels
    // (1, 2), (2, 2), (1, 3), (2, 3) with weights 0.75 0.5, 0.25 0.5, 0.75 0.5, 0.25 0.5.
    s.filter = Filter::Bilinear;
    const LookupTrace b =
        traceLookup(t, s, Vec2(1.75f / 8.0f, 3.0f / 4.0f), Vec2(0.0f), Vec2(0.0f));
    const LevelRead& br = b.probes[0].levels[0];
    CHECK(br.texel == Vec2(1.25f, 2.5f));
    REQUIRE(br.texels.size() == 4);
    const int wantI[4] = {1, 2, 1, 2}, wantJ[4] = {2, 2, 3, 3};
    const double wantW[4] = {0.375, 0.125, 0.375, 0.125};
    for (int k = 0; k < 4; ++k) {
        CHECK(br.texels[static_cast<std::size_t>(k)].i == wantI[k]);
        CHECK(br.texels[static_cast<std::size_t>(k)].j == wantJ[k]);
        CHECK(br.texels[static_cast<std::size_t>(k)].weight == wantW[k]);
    }
    CHECK(b.value.x == sample(t, s, Vec2(1.75f / 8.0f, 3.0f / 4.0f), Vec2(0.0f), Vec2(0.0f)).x);
}
