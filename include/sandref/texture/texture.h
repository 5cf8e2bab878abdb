// Textures: a mip chain of texel bytes exactly as a GPU would receive them (glTexImage2D row
// order: row 0 is v in [0, 1/H)), plus the colour space used to decode them.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "sandref/core/srgb.h"
#include "sandref/core/types.h"
#include "sandref/texture/params.h"

namespace sandref {

enum class TexelFormat : std::uint8_t {
    R8,     // 1 byte, UNORM
    RGBA8,  // 4 bytes, UNORM (sRGB-decoded on fetch when colorSpace == SRGB)
    RGBA16, // 4 x uint16 little-endian, UNORM
    RGBA32F // 4 x float
};

[[nodiscard]] int bytesPerTexel(TexelFormat f) noexcept;
// Manifest spellings: "R8", "RGBA8", "RGBA16", "RGBA32F"; "linear", "srgb".
[[nodiscard]] const char* texelFormatName(TexelFormat f) noexcept;
[[nodiscard]] const char* colorSpaceName(ColorSpace cs) noexcept;

// sRGB decoding and encoding (srgb8ToLinearTable, encodeSrgb8Value) live in core/srgb.h.
// UNORM8 decode table: entry c is the float nearest to c / 255.
[[nodiscard]] const std::array<float, 256>& unorm8ToFloatTable() noexcept;

// Mip chain sizes, GL rule: each level is max(1, floor(size / 2)) per axis, down to 1x1.
[[nodiscard]] int mipLevelCount(int width, int height) noexcept;

// 64-bit FNV-1a (offset basis 0xcbf29ce484222325, prime 0x100000001b3, XOR then multiply) of
// `bytes`, continuing from `h`: the checksum of one level as the export manifest gives it
// (spec §9; a GPU port compares what it uploaded with it).
inline constexpr std::uint64_t kFnv1a64Basis = 0xcbf29ce484222325ull;
[[nodiscard]] std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes,
                                    std::uint64_t h = kFnv1a64Basis) noexcept;

struct TextureLevel {
    int width = 0, height = 0;
    std::vector<std::uint8_t> bytes; // width * height * bytesPerTexel, rows bottom-up in v
};

struct Texture {
    std::string name; // e.g. "glitter", "sparkle", "detail-wavy", or the file name
    TexelFormat format = TexelFormat::RGBA8;
    ColorSpace colorSpace = ColorSpace::Linear;
    std::vector<TextureLevel> levels; // level 0 first, down to 1x1 (or just level 0)
    // Where the texture came from, for the export manifest: "glitter", "sparkle",
    // "detail-wavy", "detail-small", "file" (or empty), plus its numeric parameters.
    std::string generator;
    std::vector<std::pair<std::string, double>> generatorParams;

    // Decoded texel (UNORM -> [0, 1], sRGB -> linear by the exact 256-entry table);
    // missing channels read as (0, 0, 0, 1) for R8. sRGB decoding applies to the 8-bit formats
    // only (R8's channel, RGBA8's RGB; alpha stays linear); RGBA16 and RGBA32F are always linear.
    // Out-of-range level / texel indices are clamped to the valid range (never read past the end).
    [[nodiscard]] Vec4 fetch(int level, int i, int j) const noexcept;
    // 64-bit FNV-1a over the bytes of every level, in level order.
    [[nodiscard]] std::uint64_t checksum() const noexcept;
    [[nodiscard]] std::size_t bytes() const noexcept;
};

// Replaces levels 1.. by a box-filtered chain built from level 0 down to 1x1 (GL sizes, see
// mipLevelCount). Each destination texel (x, y) averages source texels (2x + a, 2y + b),
// a, b in {0, 1}, with source indices clamped to the last row/column (a 1-texel axis repeats
// its texel; an odd axis drops its last source column/row, as a plain 2x2 box does).
// UNORM channels: exact average of the four codes rounded half up, i.e. round((c0+c1+c2+c3)/4);
// sRGB RGB channels: average of the four table-decoded values in linear space (double), then
// encodeSrgb8Value<double> (the exact OETF, rounded half up); RGBA32F: boxMean4 below.
void buildBoxMips(Texture& tex);
// The RGBA32F box mean ((a + b) + (c + d)) * 0.25 in float, overflow-safe: where the sums
// overflow for finite inputs (values near 3.4e38) it is computed as (a/4 + b/4) + (c/4 + d/4):
// quartering is exact there, so that is the value the first form would have with an unbounded
// exponent, and it is always finite. Everywhere else the first form is the result, bit for bit
// (ordinary textures keep their exact mips). Non-finite inputs propagate as in the first form.
[[nodiscard]] float boxMean4(float a, float b, float c, float d) noexcept;
// One box-filtered level from `src` by the rule above.
[[nodiscard]] TextureLevel boxFilterLevel(const TextureLevel& src, TexelFormat f, ColorSpace cs);

} // namespace sandref
