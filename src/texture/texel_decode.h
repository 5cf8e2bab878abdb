// The texel decoder: stored texel bytes (texture.h's formats) to floats. The sampler
// instantiates it per format so its inner loops carry no per-texel switch; Texture::fetch
// dispatches to the same code at run time, so the two cannot decode differently.
#pragma once

#include <cstdint>
#include <cstring>

#include "sandref/core/srgb.h"
#include "sandref/texture/texture.h"

namespace sandref::detail {

// A little-endian uint16 (RGBA16 channels are stored little-endian by definition).
[[nodiscard]] inline std::uint16_t load16(const std::uint8_t* p) noexcept {
    return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

// TexelDecoder<F, Srgb>{}(p) decodes the texel whose first byte is `p`: UNORM -> [0, 1] (8-bit
// codes through unorm8ToFloatTable), sRGB codes -> linear through srgb8ToLinearTable (R8's
// channel, RGBA8's RGB; alpha stays linear), RGBA16 and RGBA32F always linear; R8 reads as
// (r, 0, 0, 1). kBytes is the texel size. The tables are looked up once, when the decoder is
// made, not per texel.
template <TexelFormat F, bool Srgb>
struct TexelDecoder;

template <bool Srgb>
struct TexelDecoder<TexelFormat::R8, Srgb> {
    static constexpr int kBytes = 1;
    const float* table = Srgb ? srgb8ToLinearTable().data() : unorm8ToFloatTable().data();
    Vec4 operator()(const std::uint8_t* p) const noexcept {
        return Vec4(table[p[0]], 0.0f, 0.0f, 1.0f);
    }
};

template <bool Srgb>
struct TexelDecoder<TexelFormat::RGBA8, Srgb> {
    static constexpr int kBytes = 4;
    const float* unorm = unorm8ToFloatTable().data();
    const float* rgb = Srgb ? srgb8ToLinearTable().data() : unorm; // decoded before filtering
    Vec4 operator()(const std::uint8_t* p) const noexcept {
        return Vec4(rgb[p[0]], rgb[p[1]], rgb[p[2]], unorm[p[3]]);
    }
};

template <bool Srgb>
struct TexelDecoder<TexelFormat::RGBA16, Srgb> {
    static constexpr int kBytes = 8;
    Vec4 operator()(const std::uint8_t* p) const noexcept {
        Vec4 v;
        for (int c = 0; c < 4; ++c) {
            v[c] = static_cast<float>(load16(p + 2 * c)) / 65535.0f; // UNORM16
        }
        return v;
    }
};

template <bool Srgb>
struct TexelDecoder<TexelFormat::RGBA32F, Srgb> {
    static constexpr int kBytes = 16;
    Vec4 operator()(const std::uint8_t* p) const noexcept {
        Vec4 v;
        std::memcpy(&v[0], p, sizeof(float) * 4);
        return v;
    }
};

// The same decoder chosen at run time, for one-off reads (Texture::fetch).
[[nodiscard]] inline Vec4 decodeTexel(TexelFormat f, ColorSpace cs,
                                      const std::uint8_t* p) noexcept {
    const bool srgb = cs == ColorSpace::SRGB;
    switch (f) {
    case TexelFormat::R8:
        return srgb ? TexelDecoder<TexelFormat::R8, true>{}(p)
                    : TexelDecoder<TexelFormat::R8, false>{}(p);
    case TexelFormat::RGBA8:
        return srgb ? TexelDecoder<TexelFormat::RGBA8, true>{}(p)
                    : TexelDecoder<TexelFormat::RGBA8, false>{}(p);
    case TexelFormat::RGBA16: return TexelDecoder<TexelFormat::RGBA16, false>{}(p);
    case TexelFormat::RGBA32F: return TexelDecoder<TexelFormat::RGBA32F, false>{}(p);
    }
    return Vec4(0.0f, 0.0f, 0.0f, 1.0f);
}

} // namespace sandref::detail
