// GPU-rule sampling: wrap modes, bilinear, trilinear, LOD, anisotropic probes, nearest-lod0, sRGB.
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

#include "sandref/texture/procedural.h"
#include "sandref/texture/sampler.h"
#include "src/texture/sampler_lookups.h"

using namespace sandref;

namespace {

constexpr float kFloatTol = 1e-6f; // a few float roundings on values of order 1..30

// Single-level RGBA32F texture with red = i + 10 j (a linear function: bilinear is exact on it).
Texture rampTexture(int w, int h) {
    Texture t;
    t.format = TexelFormat::RGBA32F;
    TextureLevel lv{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w * h) * 16)};
    for (int j = 0; j < h; ++j) {
        for (int i = 0; i < w; ++i) {
            const float px[4] = {static_cast<float>(i + 10 * j), 1.0f, 0.0f, 1.0f};
            std::memcpy(lv.bytes.data() + static_cast<std::size_t>(j * w + i) * 16, px, 16);
        }
    }
    t.levels.push_back(std::move(lv));
    return t;
}

// R8 texture whose level l holds the constant code 10 l (for trilinear blends).
Texture levelTexture(int w) {
    Texture t;
    t.format = TexelFormat::R8;
    for (int l = 0; w >> l >= 1; ++l) {
        const int s = w >> l;
        t.levels.push_back(
            TextureLevel{s, s,
                         std::vector<std::uint8_t>(static_cast<std::size_t>(s * s),
                                                   static_cast<std::uint8_t>(10 * l))});
    }
    return t;
}

SamplerDesc desc(Filter f, Wrap wu = Wrap::Repeat, Wrap wv = Wrap::Repeat, int aniso = 16) {
    SamplerDesc s;
    s.filter = f;
    s.wrapU = wu;
    s.wrapV = wv;
    s.maxAniso = aniso;
    return s;
}

const Vec2 kNoDeriv(0.0f);

} // namespace

TEST_CASE("sample: bilinear on a 4x4 texture reproduces hand values", "[texture][sampler]") {
    const Texture t = rampTexture(4, 4);
    const SamplerDesc s = desc(Filter::Bilinear);
    // u W - 0.5 = 1.25 (i0 = 1, a = 0.25); v H - 0.5 = 2.5 (j0 = 2, b = 0.5): 1.25 + 25.
    CHECK(sample(t, s, Vec2(1.75f / 4, 3.0f / 4), kNoDeriv, kNoDeriv).x == 26.25f);
    // At a texel centre the weights are 0: the texel itself.
    CHECK(sample(t, s, Vec2(2.5f / 4, 0.5f / 4), kNoDeriv, kNoDeriv).x == 2.0f);
    CHECK(sample(t, s, Vec2(1.75f / 4, 3.0f / 4), kNoDeriv, kNoDeriv).y == 1.0f);
}

TEST_CASE("sample: bilinear wrap modes at the edges", "[texture][sampler]") {
    const Texture t = rampTexture(4, 4);
    const float v = 0.5f / 4; // row 0 centre: red = i
    // u = 0: x = -0.5, i0 = -1, i1 = 0, a = 0.5.
    CHECK(sample(t, desc(Filter::Bilinear, Wrap::Repeat), Vec2(0.0f, v), kNoDeriv, kNoDeriv).x ==
          1.5f); // (3 + 0) / 2
    CHECK(
        sample(t, desc(Filter::Bilinear, Wrap::ClampToEdge), Vec2(0.0f, v), kNoDeriv, kNoDeriv).x ==
        0.0f); // (0 + 0) / 2
    CHECK(sample(t, desc(Filter::Bilinear, Wrap::MirroredRepeat), Vec2(0.0f, v), kNoDeriv, kNoDeriv)
              .x == 0.0f); // -1 mirrors to 0
    // u = 1: x = 3.5, i0 = 3, i1 = 4.
    CHECK(sample(t, desc(Filter::Bilinear, Wrap::Repeat), Vec2(1.0f, v), kNoDeriv, kNoDeriv).x ==
          1.5f);
    CHECK(
        sample(t, desc(Filter::Bilinear, Wrap::ClampToEdge), Vec2(1.0f, v), kNoDeriv, kNoDeriv).x ==
        3.0f);
    CHECK(sample(t, desc(Filter::Bilinear, Wrap::MirroredRepeat), Vec2(1.0f, v), kNoDeriv, kNoDeriv)
              .x == 3.0f); // 4 mirrors to 3
    // v wraps independently: v = 0 with repeat mixes rows 3 and 0 (30 and 0), u at column 1.
    CHECK(sample(t, desc(Filter::Bilinear, Wrap::ClampToEdge, Wrap::Repeat), Vec2(1.5f / 4, 0.0f),
                 kNoDeriv, kNoDeriv)
              .x == 16.0f); // 1 + (30 + 0) / 2
}

TEST_CASE("sample: nearest applies the wrap modes to integer indices", "[texture][sampler]") {
    const Texture t = rampTexture(4, 1);
    for (int i = -8; i < 12; ++i) {
        const Vec2 uv((static_cast<float>(i) + 0.5f) / 4.0f, 0.5f);
        const int rep = ((i % 4) + 4) % 4;
        const int clampI = std::clamp(i, 0, 3);
        const int p = ((i % 8) + 8) % 8; // mirrored: 0 1 2 3 3 2 1 0 repeating
        const int mir = p < 4 ? p : 7 - p;
        INFO("i = " << i);
        CHECK(sample(t, desc(Filter::Nearest, Wrap::Repeat), uv, kNoDeriv, kNoDeriv).x ==
              static_cast<float>(rep));
        CHECK(sample(t, desc(Filter::Nearest, Wrap::ClampToEdge), uv, kNoDeriv, kNoDeriv).x ==
              static_cast<float>(clampI));
        CHECK(sample(t, desc(Filter::Nearest, Wrap::MirroredRepeat), uv, kNoDeriv, kNoDeriv).x ==
              static_cast<float>(mir));
    }
    // Repeat on a non-power-of-two width: u = -0.1 on 3 texels is texel floor(-0.3) = -1 -> 2.
    CHECK(
        sample(rampTexture(3, 1), desc(Filter::Nearest), Vec2(-0.1f, 0.5f), kNoDeriv, kNoDeriv).x ==
        2.0f);
}

TEST_CASE("computeLod: rho is the exact derivative length in texels", "[texture][lod]") {
    const Texture t = levelTexture(64); // 7 levels
    const SamplerDesc iso = desc(Filter::Trilinear, Wrap::Repeat, Wrap::Repeat, 1);
    // du/dx = 4/W, dv/dy = 4/H: rho = 4, lambda = 2.
    LodInfo lod = computeLod(t, iso, Vec2(4.0f / 64, 0.0f), Vec2(0.0f, 4.0f / 64));
    CHECK(lod.rhoMax == 4.0f);
    CHECK(lod.lambda == 2.0f);
    CHECK(lod.probes == 1);
    // (3, 4) texels: length 5, not max(3, 4) or 3 + 4.
    lod = computeLod(t, iso, Vec2(3.0f / 64, 4.0f / 64), Vec2(0.0f, 1.0f / 64));
    CHECK(lod.rhoMax == 5.0f);
    CHECK_THAT(lod.lambda, Catch::Matchers::WithinAbs(std::log2(5.0), kFloatTol));
    // Bias is added, then lambda is clamped to [0, levels - 1].
    SamplerDesc biased = iso;
    biased.lodBias = 1.0f;
    CHECK(computeLod(t, biased, Vec2(4.0f / 64, 0.0f), Vec2(0.0f, 4.0f / 64)).lambda == 3.0f);
    CHECK(computeLod(t, iso, Vec2(1e4f, 0.0f), Vec2(0.0f, 1e4f)).lambda == 6.0f);
    // Magnification: half a texel per pixel -> lambda 0, one probe.
    lod = computeLod(t, desc(Filter::Trilinear), Vec2(0.5f / 64, 0.0f), Vec2(0.0f, 0.125f / 64));
    CHECK(lod.lambda == 0.0f);
    CHECK(lod.probes == 1);
}

TEST_CASE("computeLod: non-square textures scale u by W and v by H", "[texture][lod]") {
    Texture t = levelTexture(64);
    t.levels.resize(1);
    t.levels[0] = TextureLevel{64, 16, std::vector<std::uint8_t>(64 * 16, 0)};
    const LodInfo lod = computeLod(t, desc(Filter::Trilinear, Wrap::Repeat, Wrap::Repeat, 1),
                                   Vec2(0.0f, 2.0f / 16), Vec2(1.0f / 64, 0.0f));
    CHECK(lod.rhoMax == 2.0f);
    CHECK(lod.rhoMin == 1.0f);
    CHECK(lod.majorAxis == Vec2(0.0f, 2.0f / 16));
}

TEST_CASE("computeLod: anisotropic probe count and level", "[texture][lod][aniso]") {
    const Texture t = levelTexture(64);
    const SamplerDesc s = desc(Filter::Trilinear);
    // 4:1 footprint of 16 x 4 texels: N = 4, lambda = log2(16 / 4) = 2, major axis = d/dx.
    LodInfo lod = computeLod(t, s, Vec2(16.0f / 64, 0.0f), Vec2(0.0f, 4.0f / 64));
    CHECK(lod.rhoMax == 16.0f);
    CHECK(lod.rhoMin == 4.0f);
    CHECK(lod.probes == 4);
    CHECK(lod.lambda == 2.0f);
    CHECK(lod.majorAxis == Vec2(16.0f / 64, 0.0f));
    // Ratio 2.5 rounds up to 3 probes.
    lod = computeLod(t, s, Vec2(0.0f, 2.0f / 64), Vec2(5.0f / 64, 0.0f));
    CHECK(lod.probes == 3);
    CHECK(lod.majorAxis == Vec2(5.0f / 64, 0.0f));
    // Ratio 100 is clamped to maxAniso = 16: lambda = log2(32 / 16) = 1.
    lod = computeLod(t, s, Vec2(32.0f / 64, 0.0f), Vec2(0.0f, 0.32f / 64));
    CHECK(lod.probes == 16);
    CHECK(lod.lambda == 1.0f);
    // A degenerate (line) footprint: rho_min = 0 -> N = maxAniso.
    lod = computeLod(t, s, Vec2(32.0f / 64, 0.0f), Vec2(0.0f));
    CHECK(lod.probes == 16);
    // maxAniso = 1 is isotropic: lambda = log2(rho_max).
    lod = computeLod(t, desc(Filter::Trilinear, Wrap::Repeat, Wrap::Repeat, 1),
                     Vec2(16.0f / 64, 0.0f), Vec2(0.0f, 4.0f / 64));
    CHECK(lod.probes == 1);
    CHECK(lod.lambda == 4.0f);
}

TEST_CASE("computeLod: NaN or infinite derivatives force lambda 0", "[texture][lod]") {
    const Texture t = levelTexture(64);
    const SamplerDesc s = desc(Filter::Trilinear);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    for (const Vec2 d : {Vec2(nan, 0.0f), Vec2(0.0f, inf), Vec2(-inf, nan)}) {
        const LodInfo lod = computeLod(t, s, d, Vec2(0.0f, 8.0f / 64));
        CHECK(lod.lambda == 0.0f);
        CHECK(lod.probes == 1);
        // The sample is then bilinear at level 0 (code 0 everywhere), and finite.
        CHECK(sample(t, s, Vec2(0.3f, 0.7f), d, Vec2(0.0f, 8.0f / 64)).x == 0.0f);
    }
}

TEST_CASE("sample: trilinear blends the two levels around lambda", "[texture][sampler]") {
    const Texture t = levelTexture(64); // level l reads 10 l / 255
    SamplerDesc s = desc(Filter::Trilinear, Wrap::Repeat, Wrap::Repeat, 1);
    const Vec2 dx(2.0f / 64, 0.0f), dy(0.0f, 2.0f / 64); // lambda = 1
    // mix(t, t, a) = t (1 - a) + t a may differ from t by a rounding: compare within kFloatTol.
    CHECK_THAT(sample(t, s, Vec2(0.3f, 0.6f), dx, dy).x,
               Catch::Matchers::WithinAbs(10.0f / 255.0f, kFloatTol));
    s.lodBias = 0.25f; // lambda = 1.25: 0.75 * level 1 + 0.25 * level 2
    const float expected = (10.0f / 255.0f) * 0.75f + (20.0f / 255.0f) * 0.25f;
    CHECK_THAT(sample(t, s, Vec2(0.3f, 0.6f), dx, dy).x,
               Catch::Matchers::WithinAbs(expected, kFloatTol));
    s.lodBias = 10.0f; // clamped to the last level (1x1, code 60)
    CHECK_THAT(sample(t, s, Vec2(0.3f, 0.6f), dx, dy).x,
               Catch::Matchers::WithinAbs(60.0f / 255.0f, kFloatTol));
    s.lodBias = 0.0f;
    s.mipFractionBits = 1; // quantised fraction: 0.585 -> 0.5
    const float q = sample(t, s, Vec2(0.3f, 0.6f), Vec2(3.0f / 64, 0.0f), Vec2(0.0f, 3.0f / 64)).x;
    CHECK_THAT(q, Catch::Matchers::WithinAbs(0.5f * (10.0f + 20.0f) / 255.0f, kFloatTol));
}

TEST_CASE("sample: anisotropic result is the mean of N probes along the major axis",
          "[texture][sampler][aniso]") {
    GlitterMapParams gp;
    gp.size = 64;
    const Texture t = makeGlitterMap(gp); // varied content on every level
    const SamplerDesc aniso = desc(Filter::Trilinear);
    const SamplerDesc iso = desc(Filter::Trilinear, Wrap::Repeat, Wrap::Repeat, 1);
    const Vec2 uv(0.37f, 0.61f);
    const Vec2 major(16.0f / 64, 0.0f), minor(0.0f, 4.0f / 64);
    // Each probe is an isotropic trilinear lookup at lambda = 2 (footprint 4 x 4 texels),
    // at uv + (i / 5 - 1/2) * major, i = 1..4: offsets -0.3, -0.1, 0.1, 0.3 of the major axis.
    const Vec2 probeDx(4.0f / 64, 0.0f), probeDy(0.0f, 4.0f / 64);
    Vec4 sum(0.0f);
    for (int i = 1; i <= 4; ++i) {
        const float off = static_cast<float>(i) / 5.0f - 0.5f;
        sum += sample(t, iso, uv + off * major, probeDx, probeDy);
    }
    const Vec4 expected = sum / 4.0f;
    const Vec4 got = sample(t, aniso, uv, major, minor);
    for (int c = 0; c < 4; ++c) {
        CHECK_THAT(got[c], Catch::Matchers::WithinAbs(expected[c], kFloatTol));
    }
    // And it is not the single isotropic probe at uv.
    CHECK(glm::length(got - sample(t, iso, uv, probeDx, probeDy)) > 1e-3f);
}

TEST_CASE("sample: nearest-lod0 uses min(floor(frac(u) W), W - 1)", "[texture][sampler]") {
    const Texture t = rampTexture(4, 4);
    const SamplerDesc s = desc(Filter::NearestLod0, Wrap::ClampToEdge, Wrap::ClampToEdge);
    // u slightly negative: u - floor(u) rounds to 1.0f, floor(4.0) = 4 -> min -> texel 3.
    REQUIRE(-1e-9f - std::floor(-1e-9f) == 1.0f);
    CHECK(sample(t, s, Vec2(-1e-9f, 0.1f), kNoDeriv, kNoDeriv).x == 3.0f);
    // Repeat semantics whatever the wrap mode: u = -0.25 -> 0.75 -> texel 3; u = 1 -> texel 0.
    CHECK(sample(t, s, Vec2(-0.25f, 0.1f), kNoDeriv, kNoDeriv).x == 3.0f);
    CHECK(sample(t, s, Vec2(1.0f, 0.1f), kNoDeriv, kNoDeriv).x == 0.0f);
    CHECK(sample(t, s, Vec2(0.49f, 0.76f), kNoDeriv, kNoDeriv).x == 31.0f); // (1, 3)
    // Derivatives are ignored: level 0 always.
    CHECK(sample(t, s, Vec2(0.49f, 0.76f), Vec2(100.0f, 0.0f), kNoDeriv).x == 31.0f);
}

TEST_CASE("sample: sRGB texels are decoded before filtering", "[texture][sampler][srgb]") {
    Texture t;
    t.format = TexelFormat::RGBA8;
    t.colorSpace = ColorSpace::SRGB;
    t.levels.push_back(TextureLevel{2, 1, {0, 0, 0, 0, 255, 255, 255, 255}});
    const Vec4 mid = sample(t, desc(Filter::Bilinear, Wrap::ClampToEdge, Wrap::ClampToEdge),
                            Vec2(0.5f, 0.5f), kNoDeriv, kNoDeriv);
    CHECK(mid.x == 0.5f); // 50/50 of linear 0 and 1
    CHECK(mid.w == 0.5f); // alpha is linear too
    // Decoding after filtering would give the 50 % code's value 0.2159.
    CHECK(std::abs(mid.x - srgb8ToLinearTable()[128]) > 0.25f);
}

TEST_CASE("sample: nearest fetch equals Texture::fetch for every format", "[texture][sampler]") {
    GlitterMapParams g;
    g.size = 16;
    GlitterMapParams g16 = g;
    g16.sigma = 0.05f;
    SparkleMapParams sp;
    sp.size = 16;
    sp.density = 0.05f;
    Texture srgb = makeGlitterMap(g);
    srgb.colorSpace = ColorSpace::SRGB;
    const std::vector<Texture> texs = {makeGlitterMap(g), makeGlitterMap(g16), makeSparkleMap(sp),
                                       rampTexture(16, 16), srgb};
    for (const Texture& t : texs) {
        for (int j = 0; j < 16; ++j) {
            for (int i = 0; i < 16; ++i) {
                const Vec2 uv((i + 0.5f) / 16.0f, (j + 0.5f) / 16.0f);
                REQUIRE(sample(t, desc(Filter::Nearest), uv, kNoDeriv, kNoDeriv) ==
                        t.fetch(0, i, j));
                REQUIRE(sample(t, desc(Filter::Bilinear), uv, kNoDeriv, kNoDeriv) ==
                        t.fetch(0, i, j));
            }
        }
    }
}

TEST_CASE("sample: optional sub-texel weight quantisation", "[texture][sampler]") {
    const Texture t = rampTexture(4, 1);
    SamplerDesc s = desc(Filter::Bilinear);
    s.subTexelBits = 4;
    // x = 0.3 * 4 - 0.5 = 0.7 -> weight round(0.7 * 16) / 16 = 11/16.
    CHECK(sample(t, s, Vec2(0.3f, 0.5f), kNoDeriv, kNoDeriv).x == 11.0f / 16.0f);
}

TEST_CASE("sample: speed of trilinear and 16x anisotropic lookups", "[.benchmark]") {
    const Texture t = makeGlitterMap(GlitterMapParams{});
    const SamplerDesc s = desc(Filter::Trilinear);
    constexpr int kSamples = 1 << 20;
    const auto run = [&](Vec2 dx, Vec2 dy, const char* what) {
        Vec4 acc(0.0f);
        const auto t0 = std::chrono::steady_clock::now();
        for (int k = 0; k < kSamples; ++k) {
            // A pixel row walking across the map, as a scanline of the G-buffer pass would.
            const Vec2 uv(static_cast<float>(k & 1023) * dx.x + 0.01f,
                          static_cast<float>(k >> 10) * (1.0f / 1024.0f));
            acc += sample(t, s, uv, dx, dy);
        }
        const auto t1 = std::chrono::steady_clock::now();
        const double ns = std::chrono::duration<double, std::nano>(t1 - t0).count() / kSamples;
        std::printf("%s: %.1f ns per sample (checksum %g)\n", what, ns, static_cast<double>(acc.x));
    };
    // The same walk through sampleBatch, 64 lookups per call (as the resolve calls it).
    const auto runBatch = [&](Vec2 dx, Vec2 dy, const char* what) {
        constexpr int kBatch = 64;
        std::vector<Vec2> uv(kBatch), dxs(kBatch, dx), dys(kBatch, dy);
        std::vector<Vec4> out(kBatch);
        Vec4 acc(0.0f);
        const auto t0 = std::chrono::steady_clock::now();
        for (int k0 = 0; k0 < kSamples; k0 += kBatch) {
            for (int j = 0; j < kBatch; ++j) {
                const int k = k0 + j;
                uv[static_cast<std::size_t>(j)] =
                    Vec2(static_cast<float>(k & 1023) * dx.x + 0.01f,
                         static_cast<float>(k >> 10) * (1.0f / 1024.0f));
            }
            sampleBatch(t, s, kBatch, uv.data(), dxs.data(), dys.data(), out.data());
            for (const Vec4& c : out) {
                acc += c;
            }
        }
        const auto t1 = std::chrono::steady_clock::now();
        const double ns = std::chrono::duration<double, std::nano>(t1 - t0).count() / kSamples;
        std::printf("%s, batches of %d: %.1f ns per sample (checksum %g)\n", what, kBatch, ns,
                    static_cast<double>(acc.x));
    };
    run(Vec2(1.5f / 1024, 0.0f), Vec2(0.0f, 1.5f / 1024), "trilinear, 1.5 texels/px");
    run(Vec2(24.0f / 1024, 0.0f), Vec2(0.0f, 1.5f / 1024), "16x aniso, 24 x 1.5 texels/px");
    runBatch(Vec2(1.5f / 1024, 0.0f), Vec2(0.0f, 1.5f / 1024), "trilinear, 1.5 texels/px");
    runBatch(Vec2(24.0f / 1024, 0.0f), Vec2(0.0f, 1.5f / 1024), "16x aniso, 24 x 1.5 texels/px");
    SUCCEED();
}
