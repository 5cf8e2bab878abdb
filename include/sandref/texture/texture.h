// Textures: a mip chain of texel bytes exactly as a GPU would receive them (glTexImage2D row
// order: row 0 is v in [0, 1/H)), plus the colour space used to decode them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sandref/core/types.h"
#include "sandref/texture/params.h"

namespace sandref {

enum class TexelFormat : std::uint8_t {
    R8,      // 1 byte, UNORM
    RGBA8,   // 4 bytes, UNORM (sRGB-decoded on fetch when colorSpace == SRGB)
    RGBA16,  // 4 x uint16 little-endian, UNORM
    RGBA32F  // 4 x float
};

[[nodiscard]] int bytesPerTexel(TexelFormat f) noexcept;

struct TextureLevel {
    int width = 0, height = 0;
    std::vector<std::uint8_t> bytes; // width * height * bytesPerTexel, rows bottom-up in v
};

struct Texture {
    std::string name;  // e.g. "glitter", "sparkle", "detail-wavy", or the file name
    TexelFormat format = TexelFormat::RGBA8;
    ColorSpace colorSpace = ColorSpace::Linear;
    std::vector<TextureLevel> levels; // level 0 first, down to 1x1 (or just level 0)

    // Decoded texel (UNORM -> [0, 1], sRGB -> linear by the exact 256-entry table);
    // missing channels read as (0, 0, 0, 1) for R8.
    [[nodiscard]] Vec4 fetch(int level, int i, int j) const noexcept;
    // 64-bit FNV-1a over the bytes of every level, in level order.
    [[nodiscard]] std::uint64_t checksum() const noexcept;
    [[nodiscard]] std::size_t bytes() const noexcept;
};

} // namespace sandref
