// chooseLevel and texelAt (texture/level_choice.h) make the choice the sampler's kernels make:
// the first level and blend fraction read back through sample() bit for bit, the texel a
// nearest lookup reads, on many footprints at once (the kernels' grouped batches) and one by
// one.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "sandref/texture/level_choice.h"
#include "src/texture/sampler_lookups.h"

using namespace sandref;

namespace {

// RGBA32F, w x h at level 0 down to 1x1; texel (i, j) of level l holds texel(l, i, j).
template <typename F>
Texture levelsOf(int w, int h, F&& texel) {
    Texture t;
    t.format = TexelFormat::RGBA32F;
    for (int l = 0;; ++l) {
        const int lw = std::max(1, w >> l), lh = std::max(1, h >> l);
        TextureLevel lv{lw, lh, std::vector<std::uint8_t>(static_cast<std::size_t>(lw * lh) * 16)};
        for (int j = 0; j < lh; ++j) {
            for (int i = 0; i < lw; ++i) {
                const std::array<float, 4> px = texel(l, i, j);
                std::memcpy(lv.bytes.data() + static_cast<std::size_t>(j * lw + i) * 16, px.data(),
                            16);
            }
        }
        t.levels.push_back(std::move(lv));
        if (lw == 1 && lh == 1) {
            return t;
        }
    }
}

// Every texel of level l holds (l, 1, 0, 1).
Texture constantLevels(int w, int h) {
    return levelsOf(w, h, [](int l, int, int) {
        return std::array<float, 4>{static_cast<float>(l), 1.0f, 0.0f, 1.0f};
    });
}

// Texel (i, j) of level l holds (i, j, l, 1).
Texture indexTexture(int w, int h) {
    return levelsOf(w, h, [](int l, int i, int j) {
        return std::array<float, 4>{static_cast<float>(i), static_cast<float>(j),
                                    static_cast<float>(l), 1.0f};
    });
}

struct Footprint {
    Vec2 dx, dy;
};

// Magnified, isotropic at several levels, anisotropic up to and past the cap, degenerate,
// far past the last level, non-finite.
std::vector<Footprint> footprints() {
    std::vector<Footprint> f;
    for (float rho : {0.25f, 0.9f, 1.0f, 1.3f, 2.0f, 3.7f, 5.5f, 17.0f, 40.0f, 90.0f, 1e4f}) {
        f.push_back({Vec2(rho / 64.0f, 0.0f), Vec2(0.0f, rho / 64.0f)});
        f.push_back({Vec2(rho / 64.0f, 0.3f * rho / 64.0f), Vec2(0.0f, 0.21f * rho / 64.0f)});
        f.push_back({Vec2(0.0f, 0.07f * rho / 64.0f), Vec2(rho / 64.0f, 0.0f)});
        f.push_back({Vec2(rho / 64.0f, 0.0f), Vec2(0.0f)});
    }
    f.push_back({Vec2(std::numeric_limits<float>::quiet_NaN(), 0.0f), Vec2(0.0f, 0.1f)});
    f.push_back({Vec2(std::numeric_limits<float>::infinity(), 0.0f), Vec2(0.0f, 0.1f)});
    return f;
}

// What sample() returns for constantLevels under the choice c: the kernels' arithmetic on the
// texel values (bilinear of equal texels with 8-bit weights is the texel exactly), the blend of
// the two levels, N probes summed in order and divided by N.
float expectedRed(const LevelChoice& c, int levels) {
    const float c0 = static_cast<float>(c.level);
    const float c1 = static_cast<float>(std::min(c.level + 1, levels - 1));
    const float blend = c.fraction > 0.0f ? c0 * (1.0f - c.fraction) + c1 * c.fraction : c0;
    float sum = 0.0f;
    for (int i = 0; i < c.lod.probes; ++i) {
        sum += blend;
    }
    return sum / static_cast<float>(c.lod.probes);
}

} // namespace

TEST_CASE("chooseLevel: the first level and fraction are what sample() blends, bit for bit",
          "[texture][lod][level]") {
    const Texture t = constantLevels(64, 32); // 7 levels
    const std::vector<Footprint> fps = footprints();
    std::size_t blended = 0, anisotropic = 0, atLast = 0;
    for (const int bits : {0, 3, 8}) {
        for (const int aniso : {1, 4, 16}) {
            for (const float bias : {0.0f, -0.6f, 1.25f}) {
                SamplerDesc s;
                s.filter = Filter::Trilinear;
                s.maxAniso = aniso;
                s.lodBias = bias;
                s.subTexelBits = 8; // equal texels then filter to themselves exactly
                s.mipFractionBits = bits;
                std::vector<Vec2> uv, dx, dy;
                for (const Footprint& f : fps) {
                    uv.push_back(Vec2(0.37f, 0.61f));
                    dx.push_back(f.dx);
                    dy.push_back(f.dy);
                }
                std::vector<Vec4> batch(fps.size());
                sampleBatch(t, s, fps.size(), uv.data(), dx.data(), dy.data(), batch.data());
                for (std::size_t k = 0; k < fps.size(); ++k) {
                    const LevelChoice c = chooseLevel(t, s, dx[k], dy[k]);
                    INFO("bits " << bits << " aniso " << aniso << " bias " << bias << " fp " << k
                                 << ": level " << c.level << " fraction " << c.fraction
                                 << " probes " << c.lod.probes);
                    const float want = expectedRed(c, static_cast<int>(t.levels.size()));
                    CHECK(std::bit_cast<std::uint32_t>(batch[k].x) ==
                          std::bit_cast<std::uint32_t>(want));
                    CHECK(std::bit_cast<std::uint32_t>(sample(t, s, uv[k], dx[k], dy[k]).x) ==
                          std::bit_cast<std::uint32_t>(want));
                    CHECK(c.level >= 0);
                    CHECK(c.level < static_cast<int>(t.levels.size()));
                    blended += c.fraction > 0.0f ? 1u : 0u;
                    anisotropic += c.lod.probes > 1 ? 1u : 0u;
                    atLast += c.level == static_cast<int>(t.levels.size()) - 1 ? 1u : 0u;
                }
            }
        }
    }
    // The footprints reach every case: blends, several probes, the last level.
    CHECK(blended > 100);
    CHECK(anisotropic > 50);
    CHECK(atLast > 10);
}

TEST_CASE("chooseLevel: quantised fractions and the last level", "[texture][lod][level]") {
    const Texture t = constantLevels(64, 64); // 7 levels
    SamplerDesc s;
    s.filter = Filter::Trilinear;
    s.maxAniso = 1;
    // rho = 4 * 2^0.3: lambda = 2.3; 2 fraction bits round 0.3 to 0.25, 1 bit to 0.5 (half up).
    const float rho = 4.0f * std::exp2(0.3f);
    const Vec2 dx(rho / 64.0f, 0.0f), dy(0.0f, rho / 64.0f);
    LevelChoice c = chooseLevel(t, s, dx, dy);
    CHECK(c.level == 2);
    CHECK_THAT(c.fraction, Catch::Matchers::WithinAbs(0.3, 1e-5));
    s.mipFractionBits = 2;
    CHECK(chooseLevel(t, s, dx, dy).fraction == 0.25f);
    s.mipFractionBits = 1;
    CHECK(chooseLevel(t, s, dx, dy).fraction == 0.5f);
    // Far past the last level: the last level alone.
    c = chooseLevel(t, s, Vec2(1e3f, 0.0f), Vec2(0.0f, 1e3f));
    CHECK(c.level == 6);
    CHECK(c.fraction == 0.0f);
    // Anisotropic: ratio 4 under the cap of 16 gives 4 probes, ratio reported before the cap.
    s.maxAniso = 16;
    c = chooseLevel(t, s, Vec2(32.0f / 64.0f, 0.0f), Vec2(0.0f, 8.0f / 64.0f));
    CHECK(c.lod.probes == 4);
    CHECK(c.ratio == 4.0f);
    CHECK(c.level == 3); // log2(32 / 4)
    // Bilinear reads level 0 with one probe, whatever the footprint.
    s.filter = Filter::Bilinear;
    c = chooseLevel(t, s, Vec2(0.5f, 0.0f), Vec2(0.0f, 0.01f));
    CHECK(c.level == 0);
    CHECK(c.fraction == 0.0f);
    CHECK(c.lod.probes == 1);
}

TEST_CASE("texelAt: the texel a nearest lookup reads", "[texture][lod][texel]") {
    const Texture t = indexTexture(16, 8);
    const Wrap wraps[] = {Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat};
    std::size_t checked = 0;
    for (const Filter f : {Filter::Nearest, Filter::NearestLod0}) {
        for (const Wrap w : wraps) {
            SamplerDesc s;
            s.filter = f;
            s.wrapU = w;
            s.wrapV = w;
            for (int k = -40; k <= 40; ++k) {
                const Vec2 uv(0.0371f * static_cast<float>(k) + 0.013f,
                              -0.0529f * static_cast<float>(k) + 0.5f);
                const TexelIndex ti = texelAt(t, s, 0, uv);
                const Vec4 c = sample(t, s, uv, Vec2(0.0f), Vec2(0.0f));
                INFO("filter " << static_cast<int>(f) << " wrap " << static_cast<int>(w) << " uv "
                               << uv.x << ", " << uv.y);
                CHECK(static_cast<float>(ti.ix) == c.x);
                CHECK(static_cast<float>(ti.iy) == c.y);
                CHECK(ti.level == 0);
                ++checked;
            }
        }
    }
    CHECK(checked == 2 * 3 * 81);
    // A filtered lookup's texel: the one under its centre at the level asked for.
    SamplerDesc s;
    s.filter = Filter::Trilinear;
    const TexelIndex ti = texelAt(t, s, 2, Vec2(0.7f, 0.3f)); // level 2: 4 x 2 texels
    CHECK(ti == TexelIndex{2, 2, 0});
    CHECK(texelAt(t, s, 2, Vec2(-0.1f, 1.6f)) == TexelIndex{2, 3, 1}); // repeat
}
