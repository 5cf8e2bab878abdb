// Procedural maps (spec §9.0-§9.3, 8.3): hash values, statistics, checksums, tiling.
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include <tbb/task_arena.h>

#include "sandref/core/error.h"
#include "sandref/texture/procedural.h"

using namespace sandref;

namespace {

constexpr double kStdRelTol = 0.03;    // spec §9.1 / 9.3: sigma within 3 %
constexpr double kMeanStdErrors = 5.0; // |mean| below 5 standard errors of the mean
constexpr double kUnitTol = 0.012;     // |n| of an 8-bit normal: 3 components off by <= 1/255
constexpr double kSeamRatio = 1.25;    // seam differences at most 25 % above interior ones

struct SlopeStats {
    double meanX = 0, meanY = 0, stdX = 0, stdY = 0, skewX = 0;
    bool allUp = true;
    std::size_t n = 0;
};

// Decodes an RGBA8 or RGBA16 normal level and returns statistics of the slopes -n.x/n.z, -n.y/n.z.
SlopeStats slopeStats(const Texture& t, int level) {
    const TextureLevel& lv = t.levels[static_cast<std::size_t>(level)];
    SlopeStats s;
    std::vector<double> sx, sy;
    for (int j = 0; j < lv.height; ++j) {
        for (int i = 0; i < lv.width; ++i) {
            const Vec4 c = t.fetch(level, i, j);
            const DVec3 n = 2.0 * DVec3(c) - 1.0;
            const double nx = n.x, ny = n.y, nz = n.z;
            s.allUp = s.allUp && nz > 0.0;
            sx.push_back(-nx / nz);
            sy.push_back(-ny / nz);
        }
    }
    s.n = sx.size();
    for (std::size_t k = 0; k < s.n; ++k) {
        s.meanX += sx[k];
        s.meanY += sy[k];
    }
    s.meanX /= static_cast<double>(s.n);
    s.meanY /= static_cast<double>(s.n);
    double m3 = 0;
    for (std::size_t k = 0; k < s.n; ++k) {
        const double dx = sx[k] - s.meanX, dy = sy[k] - s.meanY;
        s.stdX += dx * dx;
        s.stdY += dy * dy;
        m3 += dx * dx * dx;
    }
    s.stdX = std::sqrt(s.stdX / static_cast<double>(s.n));
    s.stdY = std::sqrt(s.stdY / static_cast<double>(s.n));
    s.skewX = m3 / static_cast<double>(s.n) / (s.stdX * s.stdX * s.stdX);
    return s;
}

// The default texture set of the scene defaults (scene.h): glitter, sparkle, wavy, small.
const DetailMapParams kWavy{DetailKind::Wavy, 512, 0xD371, 8.0f, 1.0f};
const DetailMapParams kSmall{DetailKind::Small, 512, 0x5111, 1.0f, 1.0f};

std::vector<std::uint64_t> defaultChecksums() {
    return {makeGlitterMap(GlitterMapParams{}).checksum(),
            makeSparkleMap(SparkleMapParams{}).checksum(), makeDetailMap(kWavy).checksum(),
            makeDetailMap(kSmall).checksum()};
}

// Independent 64-bit evaluation of spec §9.0, reduced mod 2^32 after each step.
std::uint32_t pcgBy64(std::uint64_t x) {
    constexpr std::uint64_t kMod = 1ull << 32;
    const std::uint64_t s = (x * 747796405ull + 2891336453ull) % kMod;
    const std::uint64_t t = (s >> ((s >> 28) + 4)) ^ s;
    const std::uint64_t w = (t * 277803737ull) % kMod;
    return static_cast<std::uint32_t>((w >> 22) ^ w);
}

} // namespace

TEST_CASE("pcgHash: equals the spec 9.0 formula evaluated by hand", "[texture][hash]") {
    // x = 0: s = 2891336453 = 0xAC564B05, s >> 28 = 10, shift 14: s >> 14 = 176473,
    // 176473 ^ 2891336453 = 2891250268; w = 2891250268 * 277803737 mod 2^32 = 129708028;
    // w >> 22 = 30; 30 ^ 129708028 = 129708002.
    CHECK((2891336453u >> 14) == 176473u);
    CHECK((176473u ^ 2891336453u) == 2891250268u);
    CHECK(static_cast<std::uint32_t>(2891250268ull * 277803737ull % (1ull << 32)) == 129708028u);
    CHECK(pcgHash(0u) == 129708002u);
    // x = 1: s = 747796405 + 2891336453 = 3639132858 = 0xD8E8C2BA, shift 13 + 4 = 17,
    // t = 3639127758, w = 2831083678, w >> 22 = 674, pcg = 2831084092.
    CHECK(3639132858u >> 28 == 13u);
    CHECK(((3639132858u >> 17) ^ 3639132858u) == 3639127758u);
    CHECK(pcgHash(1u) == 2831084092u);
    // x = 0x6C17 (the glitter seed): s = 2013227080 = 0x77FF6848, shift 7 + 4 = 11,
    // t = 2012321701, w = 2057929949, w >> 22 = 490, pcg = 2057930039.
    CHECK(((2013227080u >> 11) ^ 2013227080u) == 2012321701u);
    CHECK(pcgHash(0x6C17u) == 2057930039u);
    static_assert(pcgHash(0u) == 129708002u, "pcgHash must be usable in constant expressions");
    for (std::uint32_t x : {0u, 1u, 0x6C17u, 0xFFFFFFFFu, 123456789u}) {
        CHECK(pcgHash(x) == pcgBy64(x));
    }
}

TEST_CASE("U01: [0, 1) and U01pos: (0, 1] with 2^-24 steps", "[texture][hash]") {
    CHECK(U01(0u) == 0.0);
    CHECK(U01(0xFFu) == 0.0); // the low 8 bits are dropped
    CHECK(U01(0x100u) == 0x1p-24);
    CHECK(U01(0xFFFFFFFFu) == 1.0 - 0x1p-24);
    CHECK(U01pos(0u) == 0x1p-24);
    CHECK(U01pos(0xFFFFFFFFu) == 1.0);
    for (std::uint32_t x = 0; x < 1000; ++x) {
        const std::uint32_t h = pcgHash(x);
        CHECK((U01(h) >= 0.0 && U01(h) < 1.0));
        CHECK((U01pos(h) > 0.0 && U01pos(h) <= 1.0));
    }
}

TEST_CASE("makeGlitterMap: Gaussian slopes with std sigma, every normal up", "[texture][glitter]") {
    const GlitterMapParams p;
    const Texture t = makeGlitterMap(p);
    REQUIRE(t.format == TexelFormat::RGBA8);
    REQUIRE(t.levels.size() == 11);
    const SlopeStats s = slopeStats(t, 0);
    const double sigma = static_cast<double>(p.sigma);
    const double meanTol = kMeanStdErrors * sigma / std::sqrt(static_cast<double>(s.n));
    CHECK(std::abs(s.meanX) < meanTol);
    CHECK(std::abs(s.meanY) < meanTol);
    CHECK_THAT(s.stdX, Catch::Matchers::WithinRel(sigma, kStdRelTol));
    CHECK_THAT(s.stdY, Catch::Matchers::WithinRel(sigma, kStdRelTol));
    CHECK(s.allUp);
    for (std::size_t k = 3; k < t.levels[0].bytes.size(); k += 4) {
        REQUIRE(t.levels[0].bytes[k] == 255);
    }
}

TEST_CASE("makeGlitterMap: sharp mips are statistically identical per level",
          "[texture][glitter]") {
    const GlitterMapParams p;
    const Texture sharp = makeGlitterMap(p);
    const double sigma = static_cast<double>(p.sigma);
    for (int l = 0; l < static_cast<int>(sharp.levels.size()); ++l) {
        REQUIRE(sharp.levels[static_cast<std::size_t>(l)].width == (p.size >> l));
        if ((p.size >> l) < 64) {
            continue; // too few texels for a 3 % test
        }
        const SlopeStats s = slopeStats(sharp, l);
        CHECK_THAT(s.stdX, Catch::Matchers::WithinRel(sigma, kStdRelTol));
        CHECK_THAT(s.stdY, Catch::Matchers::WithinRel(sigma, kStdRelTol));
    }
    // Level 1 is its own draw with seed + 0x9E3779B9: equal to a fresh level-0 map of that seed.
    GlitterMapParams q = p;
    q.size = p.size / 2;
    q.seed = p.seed + 0x9E3779B9u;
    CHECK(makeGlitterMap(q).levels[0].bytes == sharp.levels[1].bytes);
    // Box-filtered mips average four independent slopes: the std halves.
    q = p;
    q.sharpMips = false;
    const Texture boxed = makeGlitterMap(q);
    CHECK(boxed.levels[0].bytes == sharp.levels[0].bytes);
    CHECK_THAT(slopeStats(boxed, 1).stdX, Catch::Matchers::WithinRel(0.5 * sigma, 0.1));
}

TEST_CASE("makeGlitterMap: RGBA16 below sigma 0.1 with the same statistics", "[texture][glitter]") {
    GlitterMapParams p;
    p.size = 512;
    p.sigma = 0.05f;
    const Texture t = makeGlitterMap(p);
    REQUIRE(t.format == TexelFormat::RGBA16);
    const SlopeStats s = slopeStats(t, 0);
    CHECK_THAT(s.stdX, Catch::Matchers::WithinRel(0.05, kStdRelTol));
    CHECK_THAT(s.stdY, Catch::Matchers::WithinRel(0.05, kStdRelTol));
    CHECK(s.allUp);
}

TEST_CASE("makeSparkleMap: centre density within 3 binomial sigmas of rho", "[texture][sparkle]") {
    const SparkleMapParams p;
    const Texture t = makeSparkleMap(p);
    REQUIRE(t.format == TexelFormat::R8);
    const double texels = static_cast<double>(p.size) * p.size;
    std::size_t nonZero = 0;
    for (const std::uint8_t b : t.levels[0].bytes) {
        if (b != 0) {
            ++nonZero;
            CHECK(b >= 128); // amplitude 0.5 + 0.5 U01 -> round(255 a) in [128, 255]
        }
    }
    const double rho = static_cast<double>(p.density);
    const double frac = static_cast<double>(nonZero) / texels;
    CHECK(std::abs(frac - rho) <= 3.0 * std::sqrt(rho * (1.0 - rho) / texels));
    CHECK(t.levels.size() == 10);
}

TEST_CASE("makeSparkleMap: radius stamps the max over centres with wrap-around",
          "[texture][sparkle]") {
    SparkleMapParams p;
    p.size = 64;
    p.density = 0.05f;
    const Texture dots = makeSparkleMap(p);
    p.radius = 1.5f; // offsets with di^2 + dj^2 <= 2.25: the full 3x3 block
    const Texture blobs = makeSparkleMap(p);
    const int w = p.size;
    const auto& d = dots.levels[0].bytes;
    for (int j = 0; j < w; ++j) {
        for (int i = 0; i < w; ++i) {
            std::uint8_t expected = 0;
            for (int dj = -1; dj <= 1; ++dj) {
                for (int di = -1; di <= 1; ++di) {
                    const int ii = (i + di + w) % w, jj = (j + dj + w) % w;
                    expected = std::max(expected, d[static_cast<std::size_t>(jj * w + ii)]);
                }
            }
            REQUIRE(blobs.levels[0].bytes[static_cast<std::size_t>(j * w + i)] == expected);
        }
    }
}

TEST_CASE("procedural maps: default checksums, identical under 1 and 2 threads",
          "[texture][checksum]") {
    std::vector<std::uint64_t> one, two;
    tbb::task_arena(1).execute([&] { one = defaultChecksums(); });
    tbb::task_arena(2).execute([&] { two = defaultChecksums(); });
    CHECK(one == two);
    // Regression guard for bit-reproducibility (glibc libm, x86-64): glitter, sparkle, wavy, small.
    const std::vector<std::uint64_t> expected = {0xe54f5460682fe68eull, 0x70dc88d6cb1a4e22ull,
                                                 0xc6fb8a59c50cd4fbull, 0x752b1f2956a4182bull};
    for (std::size_t k = 0; k < one.size(); ++k) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(one[k]));
        INFO("texture " << k << " checksum " << buf);
        CHECK(one[k] == expected[k]);
    }
}

TEST_CASE("makeDetailMap: unit normals that tile seamlessly", "[texture][detail]") {
    for (const DetailMapParams& p : {kWavy, kSmall}) {
        const Texture t = makeDetailMap(p);
        INFO(t.name);
        REQUIRE(t.format == TexelFormat::RGBA8);
        REQUIRE(t.levels.size() == 10);
        const int w = p.size;
        const auto normal = [&](int i, int j) { return 2.0f * Vec3(t.fetch(0, i, j)) - 1.0f; };
        double seamU = 0, seamV = 0, inner = 0;
        for (int j = 0; j < w; ++j) {
            for (int i = 0; i < w; ++i) {
                const float len = glm::length(normal(i, j));
                REQUIRE(std::abs(static_cast<double>(len) - 1.0) < kUnitTol);
                if (i + 1 < w) {
                    inner += static_cast<double>(glm::length(normal(i + 1, j) - normal(i, j)));
                }
            }
            seamU += static_cast<double>(glm::length(normal(0, j) - normal(w - 1, j)));
            seamV += static_cast<double>(glm::length(normal(j, 0) - normal(j, w - 1)));
        }
        const double innerMean = inner / (static_cast<double>(w) * (w - 1));
        CHECK(innerMean > 1e-3); // the map is not flat
        CHECK(seamU / w < kSeamRatio * innerMean);
        CHECK(seamV / w < kSeamRatio * innerMean);
    }
}

TEST_CASE("makeDetailMap: wavy ripples cross the wind with a steep lee side", "[texture][detail]") {
    const Texture t = makeDetailMap(kWavy);
    const SlopeStats s = slopeStats(t, 0);
    // Crests run across x (wind along +x): slopes along x dominate.
    CHECK(s.stdX > 2.0 * s.stdY);
    // Gentle rise, steep fall along +x: dh/dx is negatively skewed.
    CHECK(s.skewX < -0.3);
    // Small detail is isotropic.
    const SlopeStats q = slopeStats(makeDetailMap(kSmall), 0);
    CHECK_THAT(q.stdX, Catch::Matchers::WithinRel(q.stdY, 0.1));
}

TEST_CASE("procedural maps: invalid parameters raise InputError", "[texture]") {
    GlitterMapParams g;
    g.size = 1000;
    CHECK_THROWS_AS(makeGlitterMap(g), InputError);
    g.size = 64;
    g.sigma = 0.0f;
    CHECK_THROWS_AS(makeGlitterMap(g), InputError);
    SparkleMapParams s;
    s.density = 0.5f;
    CHECK_THROWS_AS(makeSparkleMap(s), InputError);
    DetailMapParams d;
    d.size = 0;
    CHECK_THROWS_AS(makeDetailMap(d), InputError);
}

TEST_CASE("procedural maps: generation time of the default set", "[.benchmark]") {
    for (int threads : {1, 2}) {
        tbb::task_arena arena(threads);
        double best = 1e30;
        for (int rep = 0; rep < 5; ++rep) {
            const auto t0 = std::chrono::steady_clock::now();
            arena.execute([&] {
                const Texture a = makeGlitterMap(GlitterMapParams{});
                const Texture b = makeSparkleMap(SparkleMapParams{});
                const Texture c = makeDetailMap(kWavy);
                const Texture d = makeDetailMap(kSmall);
            });
            const auto t1 = std::chrono::steady_clock::now();
            best = std::min(best, std::chrono::duration<double, std::milli>(t1 - t0).count());
        }
        std::printf("default texture set, %d thread(s): %.1f ms (best of 5)\n", threads, best);
    }
    SUCCEED();
}
