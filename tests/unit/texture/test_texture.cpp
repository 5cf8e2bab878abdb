// Texel formats, decode tables, FNV-1a checksums and the box-filtered mip rule.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "sandref/texture/texture.h"

using namespace sandref;

namespace {

// sRGB EOTF evaluated independently in long double (Khronos Data Format spec).
long double srgbEotf(long double c) {
    return c <= 0.04045L ? c / 12.92L : std::pow((c + 0.055L) / 1.055L, 2.4L);
}

Texture oneLevel(TexelFormat f, ColorSpace cs, int w, int h, std::vector<std::uint8_t> bytes) {
    Texture t;
    t.format = f;
    t.colorSpace = cs;
    t.levels.push_back(TextureLevel{w, h, std::move(bytes)});
    return t;
}

std::vector<std::uint8_t> floatBytes(const std::vector<float>& v) {
    std::vector<std::uint8_t> b(v.size() * sizeof(float));
    std::memcpy(b.data(), v.data(), b.size());
    return b;
}

} // namespace

TEST_CASE("bytesPerTexel: sizes of the four formats", "[texture]") {
    CHECK(bytesPerTexel(TexelFormat::R8) == 1);
    CHECK(bytesPerTexel(TexelFormat::RGBA8) == 4);
    CHECK(bytesPerTexel(TexelFormat::RGBA16) == 8);
    CHECK(bytesPerTexel(TexelFormat::RGBA32F) == 16);
}

TEST_CASE("checksum: FNV-1a 64 test vectors, levels concatenated in order", "[texture]") {
    Texture t;
    // Published FNV-1a 64 vectors: "" -> offset basis, "a", "foobar".
    CHECK(t.checksum() == 0xcbf29ce484222325ull);
    t.levels.push_back(TextureLevel{1, 1, {'a'}});
    CHECK(t.checksum() == 0xaf63dc4c8601ec8cull);
    t.levels[0] = TextureLevel{3, 1, {'f', 'o', 'o'}};
    t.levels.push_back(TextureLevel{3, 1, {'b', 'a', 'r'}});
    CHECK(t.checksum() == 0x85944171f73967e8ull);
    CHECK(t.bytes() == 6);
}

TEST_CASE("srgb8ToLinearTable: matches the EOTF for all 256 codes", "[texture][srgb]") {
    const auto& table = srgb8ToLinearTable();
    for (int c = 0; c < 256; ++c) {
        const float expected = static_cast<float>(srgbEotf(c / 255.0L));
        // Both are one rounding of the same real number; double vs long double may differ
        // only when that number lies within 2^-53 of a float rounding boundary.
        CHECK_THAT(table[static_cast<std::size_t>(c)], Catch::Matchers::WithinULP(expected, 1));
        if (c > 0) {
            CHECK(table[static_cast<std::size_t>(c)] > table[static_cast<std::size_t>(c - 1)]);
        }
    }
    CHECK(table[0] == 0.0f);
    CHECK(table[255] == 1.0f);
    // Code 10 is on the linear segment: 10/255/12.92.
    CHECK_THAT(table[10], Catch::Matchers::WithinULP(static_cast<float>(10.0 / 255.0 / 12.92), 1));
}

TEST_CASE("encodeSrgb8Value<double>, the sRGB mip encoder: inverts the decode table",
          "[texture][srgb]") {
    const auto& table = srgb8ToLinearTable();
    for (int c = 0; c < 256; ++c) {
        CHECK(static_cast<int>(
                  encodeSrgb8Value(static_cast<double>(table[static_cast<std::size_t>(c)]))) == c);
    }
    CHECK(encodeSrgb8Value(-1.0) == 0);
    CHECK(encodeSrgb8Value(2.0) == 255);
    CHECK(encodeSrgb8Value(std::nan("")) == 0);
}

TEST_CASE("unorm8ToFloatTable: c / 255 for every code", "[texture]") {
    const auto& table = unorm8ToFloatTable();
    for (int c = 0; c < 256; ++c) {
        CHECK(table[static_cast<std::size_t>(c)] == static_cast<float>(c) / 255.0f);
    }
}

TEST_CASE("fetch: decodes each format and clamps indices", "[texture]") {
    SECTION("R8 reads (r, 0, 0, 1)") {
        const Texture t = oneLevel(TexelFormat::R8, ColorSpace::Linear, 2, 1, {51, 255});
        CHECK(t.fetch(0, 0, 0) == Vec4(0.2f, 0.0f, 0.0f, 1.0f));
        CHECK(t.fetch(0, 7, -3) == Vec4(1.0f, 0.0f, 0.0f, 1.0f)); // clamped to (1, 0)
    }
    SECTION("RGBA8 sRGB decodes RGB, not alpha") {
        const Texture t = oneLevel(TexelFormat::RGBA8, ColorSpace::SRGB, 1, 1, {128, 0, 255, 128});
        const Vec4 v = t.fetch(0, 0, 0);
        CHECK(v.x == srgb8ToLinearTable()[128]);
        CHECK(v.y == 0.0f);
        CHECK(v.z == 1.0f);
        CHECK(v.w == 128.0f / 255.0f);
    }
    SECTION("RGBA16 is little-endian UNORM") {
        const Texture t = oneLevel(TexelFormat::RGBA16, ColorSpace::Linear, 1, 1,
                                   {0x00, 0x80, 0xFF, 0xFF, 0x00, 0x00, 0x01, 0x00});
        const Vec4 v = t.fetch(0, 0, 0);
        CHECK(v.x == 32768.0f / 65535.0f);
        CHECK(v.y == 1.0f);
        CHECK(v.z == 0.0f);
        CHECK(v.w == 1.0f / 65535.0f);
    }
    SECTION("RGBA32F is raw floats") {
        const Texture t = oneLevel(TexelFormat::RGBA32F, ColorSpace::Linear, 1, 1,
                                   floatBytes({-2.5f, 1e30f, 0.125f, 7.0f}));
        CHECK(t.fetch(0, 0, 0) == Vec4(-2.5f, 1e30f, 0.125f, 7.0f));
    }
}

TEST_CASE("mipLevelCount: GL floor(size/2) chain down to 1x1", "[texture][mip]") {
    CHECK(mipLevelCount(1024, 1024) == 11);
    CHECK(mipLevelCount(1, 1) == 1);
    CHECK(mipLevelCount(5, 3) == 3);  // 5x3 -> 2x1 -> 1x1
    CHECK(mipLevelCount(16, 1) == 5); // 16, 8, 4, 2, 1
}

TEST_CASE("buildBoxMips: hand-computed 2x2 averages per format", "[texture][mip]") {
    SECTION("UNORM8 rounds the exact mean half up") {
        Texture t =
            oneLevel(TexelFormat::RGBA8, ColorSpace::Linear, 2, 2,
                     {0, 10, 255, 1, /**/ 1, 10, 255, 1, /**/ 2, 11, 0, 1, /**/ 3, 11, 0, 2});
        buildBoxMips(t);
        REQUIRE(t.levels.size() == 2);
        REQUIRE(t.levels[1].width == 1);
        // (0+1+2+3)/4 = 1.5 -> 2; 42/4 = 10.5 -> 11; 510/4 = 127.5 -> 128; 5/4 = 1.25 -> 1.
        CHECK(t.levels[1].bytes == std::vector<std::uint8_t>{2, 11, 128, 1});
    }
    SECTION("sRGB averages in linear space") {
        Texture t = oneLevel(
            TexelFormat::RGBA8, ColorSpace::SRGB, 2, 2,
            {0, 0, 0, 0, /**/ 255, 255, 255, 255, /**/ 0, 100, 0, 0, /**/ 255, 200, 255, 255});
        buildBoxMips(t);
        // Linear mean of {0, 1, 0, 1} = 0.5 -> OETF 0.73535 * 255 = 187.52 -> 188, not 128.
        // Codes {0, 255, 100, 200}: OETF of the mean linear value * 255 = 174.55 -> 175.
        // Alpha is linear: (0 + 255 + 0 + 255) / 4 = 127.5 -> 128.
        CHECK(t.levels[1].bytes == std::vector<std::uint8_t>{188, 175, 188, 128});
    }
    SECTION("RGBA16 exact mean") {
        Texture t = oneLevel(TexelFormat::RGBA16, ColorSpace::Linear, 2, 1,
                             {0xFF, 0xFF, 0, 0, 0, 0, 0, 0, /**/ 0x01, 0x00, 0, 0, 0, 0, 0, 0});
        buildBoxMips(t);
        // Width 2 -> 1, height 1 repeats its row: (65535 + 1 + 65535 + 1) / 4 = 32768.
        CHECK(t.levels[1].bytes == std::vector<std::uint8_t>{0x00, 0x80, 0, 0, 0, 0, 0, 0});
    }
    SECTION("RGBA32F float mean") {
        Texture t = oneLevel(TexelFormat::RGBA32F, ColorSpace::Linear, 2, 2,
                             floatBytes({1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, 10, 0, 0, 4}));
        buildBoxMips(t);
        CHECK(t.fetch(1, 0, 0) == Vec4(4.0f, 0.0f, 0.0f, 1.0f));
    }
    SECTION("odd sizes drop the last column and row") {
        std::vector<std::uint8_t> b(9);
        for (int k = 0; k < 9; ++k) {
            b[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(k * 10); // 3x3 rows 0..2
        }
        Texture t = oneLevel(TexelFormat::R8, ColorSpace::Linear, 3, 3, b);
        buildBoxMips(t);
        REQUIRE(t.levels.size() == 2);
        // Texels (0,0), (1,0), (0,1), (1,1): 0, 10, 30, 40 -> 20.
        CHECK(t.levels[1].bytes == std::vector<std::uint8_t>{20});
    }
}

TEST_CASE("buildBoxMips: RGBA32F means never overflow to Inf", "[texture][mip]") {
    const float big = 3.4e38f, top = std::numeric_limits<float>::max();
    // 8x4: every channel holds one value; levels 8x4 -> 4x2 -> 2x1 -> 1x1.
    std::vector<float> px;
    for (int k = 0; k < 32; ++k) {
        px.insert(px.end(), {big, -big, top, k % 2 == 0 ? top : -top});
    }
    Texture t = oneLevel(TexelFormat::RGBA32F, ColorSpace::Linear, 8, 4, floatBytes(px));
    buildBoxMips(t);
    REQUIRE(t.levels.size() == 4);
    for (int l = 1; l < 4; ++l) {
        INFO("level " << l);
        for (int j = 0; j < t.levels[static_cast<std::size_t>(l)].height; ++j) {
            for (int i = 0; i < t.levels[static_cast<std::size_t>(l)].width; ++i) {
                // The exact means: 3.4e38, -3.4e38, the largest float, and 0 (columns alternate).
                CHECK(t.fetch(l, i, j) == Vec4(big, -big, top, 0.0f));
            }
        }
    }
    // The fallback and the ordinary form, one by one.
    CHECK(boxMean4(top, top, top, top) == top);
    CHECK(boxMean4(-top, -top, -top, -top) == -top);
    CHECK(boxMean4(top, top, top, 0.0f) == static_cast<float>(0.75 * static_cast<double>(top)));
    CHECK(boxMean4(top, top, -top, -top) == 0.0f); // (inf) + (-inf) would be NaN
    CHECK(boxMean4(top, 1e-45f, top, -2.0f) == top * 0.5f);
    CHECK(std::isinf(boxMean4(std::numeric_limits<float>::infinity(), 0, 0, 0))); // Inf stays
    CHECK(std::isnan(boxMean4(std::numeric_limits<float>::quiet_NaN(), top, top, top)));
}

TEST_CASE("buildBoxMips: ordinary float texels keep their exact mips", "[texture][mip]") {
    // Bit for bit the ordinary ((t0 + t1) + (t2 + t3)) * 0.25 for values whose sums stay finite:
    // normal, subnormal, zero, signed zero, large (1e38, the sum of four still finite).
    std::mt19937 rng(7u);
    const auto next = [&] {
        const std::uint32_t bits = rng();
        float v = static_cast<float>(static_cast<std::int32_t>(bits)) * (1.0f / 2147483648.0f);
        switch (bits % 6) {
        case 0: return v * 1e30f;
        case 1: return v * 8.0e37f; // |sum of four| < 3.2e38
        case 2: return v * 1e-40f;  // subnormal
        case 3: return (bits & 64u) != 0 ? -0.0f : 0.0f;
        default: return v * 1000.0f;
        }
    };
    for (int k = 0; k < 200000; ++k) {
        const float a = next(), b = next(), c = next(), d = next();
        const float ordinary = ((a + b) + (c + d)) * 0.25f;
        const float got = boxMean4(a, b, c, d);
        REQUIRE(std::memcmp(&got, &ordinary, sizeof got) == 0);
    }
    // A whole chain, pinned: the FNV-1a checksum the code gave before the overflow fallback.
    Texture t;
    t.format = TexelFormat::RGBA32F;
    const int w = 37, h = 23;
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(w) * h * 16);
    std::mt19937 gen(12345);
    for (std::size_t k = 0; k < bytes.size() / 4; ++k) {
        float v = static_cast<float>(static_cast<std::int32_t>(gen())) * (1000.0f / 2147483648.0f);
        if (k % 7 == 0) {
            v *= 1e30f;
        }
        if (k % 11 == 0) {
            v *= 1e-40f;
        }
        std::memcpy(bytes.data() + 4 * k, &v, 4);
    }
    t.levels.push_back(TextureLevel{w, h, bytes});
    buildBoxMips(t);
    CHECK(t.levels.size() == 6);
    CHECK(t.checksum() == 0x98adde277d7e999bull);
}
