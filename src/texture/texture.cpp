// Texel formats, decoding tables, checksums and box-filtered mip chains (spec §9, 9.3).
#include "sandref/texture/texture.h"
#include "sandref/core/parallel.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "texel_decode.h"

namespace sandref {

using detail::load16;

int bytesPerTexel(TexelFormat f) noexcept {
    switch (f) {
    case TexelFormat::R8: return 1;
    case TexelFormat::RGBA8: return 4;
    case TexelFormat::RGBA16: return 8;
    case TexelFormat::RGBA32F: return 16;
    }
    return 0;
}

const char* texelFormatName(TexelFormat f) noexcept {
    switch (f) {
    case TexelFormat::R8: return "R8";
    case TexelFormat::RGBA8: return "RGBA8";
    case TexelFormat::RGBA16: return "RGBA16";
    case TexelFormat::RGBA32F: return "RGBA32F";
    }
    return "?";
}

const char* colorSpaceName(ColorSpace cs) noexcept {
    return cs == ColorSpace::SRGB ? "srgb" : "linear";
}

const std::array<float, 256>& unorm8ToFloatTable() noexcept {
    static const std::array<float, 256> table = [] {
        std::array<float, 256> t{};
        for (int c = 0; c < 256; ++c) {
            // Correctly rounded float division: the value GLSL's float(c) / 255.0 gives.
            t[static_cast<std::size_t>(c)] = static_cast<float>(c) / 255.0f;
        }
        return t;
    }();
    return table;
}

int mipLevelCount(int width, int height) noexcept {
    int n = 1;
    while (width > 1 || height > 1) {
        width = std::max(1, width / 2);
        height = std::max(1, height / 2);
        ++n;
    }
    return n;
}

Vec4 Texture::fetch(int level, int i, int j) const noexcept {
    if (levels.empty()) {
        return Vec4(0.0f, 0.0f, 0.0f, 1.0f);
    }
    const TextureLevel& lv =
        levels[static_cast<std::size_t>(std::clamp(level, 0, static_cast<int>(levels.size()) - 1))];
    if (lv.width <= 0 || lv.height <= 0) {
        return Vec4(0.0f, 0.0f, 0.0f, 1.0f);
    }
    // Clamped indices: a debugging/probing accessor must never read outside the level.
    i = std::clamp(i, 0, lv.width - 1);
    j = std::clamp(j, 0, lv.height - 1);
    const std::size_t idx = static_cast<std::size_t>(j) * static_cast<std::size_t>(lv.width) +
                            static_cast<std::size_t>(i);
    const std::uint8_t* p = lv.bytes.data() + idx * static_cast<std::size_t>(bytesPerTexel(format));
    return detail::decodeTexel(format, colorSpace, p);
}

std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes, std::uint64_t h) noexcept {
    for (const std::uint8_t b : bytes) {
        h ^= b;
        h *= 0x100000001b3ull; // FNV-1a 64-bit prime
    }
    return h;
}

std::uint64_t Texture::checksum() const noexcept {
    std::uint64_t h = kFnv1a64Basis;
    for (const TextureLevel& lv : levels) {
        h = fnv1a64(lv.bytes, h);
    }
    return h;
}

std::size_t Texture::bytes() const noexcept {
    std::size_t n = 0;
    for (const TextureLevel& lv : levels) {
        n += lv.bytes.size();
    }
    return n;
}

float boxMean4(float a, float b, float c, float d) noexcept {
    const float m = ((a + b) + (c + d)) * 0.25f; // fixed order
    if (std::isfinite(m) ||
        !(std::isfinite(a) && std::isfinite(b) && std::isfinite(c) && std::isfinite(d))) {
        return m;
    }
    // The sums overflowed (finite inputs near the float maximum): quarter first. Scaling by a
    // power of two is exact and commutes with rounding, so this is the value the line above
    // would give with an unbounded exponent, and it cannot overflow: each partial sum is at
    // most half, then all, of the largest float.
    return (a * 0.25f + b * 0.25f) + (c * 0.25f + d * 0.25f);
}

TextureLevel boxFilterLevel(const TextureLevel& src, TexelFormat f, ColorSpace cs) {
    TextureLevel dst;
    dst.width = std::max(1, src.width / 2);
    dst.height = std::max(1, src.height / 2);
    const int bpt = bytesPerTexel(f);
    dst.bytes.assign(static_cast<std::size_t>(dst.width) * static_cast<std::size_t>(dst.height) *
                         static_cast<std::size_t>(bpt),
                     0);
    const bool srgb = cs == ColorSpace::SRGB;
    const auto& srgbTable = srgb8ToLinearTable();
    const auto texel = [&](int x, int y) {
        x = std::min(x, src.width - 1);
        y = std::min(y, src.height - 1);
        return src.bytes.data() +
               (static_cast<std::size_t>(y) * static_cast<std::size_t>(src.width) +
                static_cast<std::size_t>(x)) *
                   static_cast<std::size_t>(bpt);
    };
    parallelFor(tbb::blocked_range<int>(0, dst.height), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y) {
            for (int x = 0; x < dst.width; ++x) {
                const std::uint8_t* t[4] = {texel(2 * x, 2 * y), texel(2 * x + 1, 2 * y),
                                            texel(2 * x, 2 * y + 1), texel(2 * x + 1, 2 * y + 1)};
                std::uint8_t* out = dst.bytes.data() + (static_cast<std::size_t>(y) *
                                                            static_cast<std::size_t>(dst.width) +
                                                        static_cast<std::size_t>(x)) *
                                                           static_cast<std::size_t>(bpt);
                switch (f) {
                case TexelFormat::R8:
                case TexelFormat::RGBA8: {
                    const int channels = f == TexelFormat::R8 ? 1 : 4;
                    for (int c = 0; c < channels; ++c) {
                        if (srgb && c < 3) {
                            // Average in linear space (spec §1: sRGB data are filtered
                            // linearly).
                            const double sum = (static_cast<double>(srgbTable[t[0][c]]) +
                                                static_cast<double>(srgbTable[t[1][c]])) +
                                               (static_cast<double>(srgbTable[t[2][c]]) +
                                                static_cast<double>(srgbTable[t[3][c]]));
                            out[c] = encodeSrgb8Value(0.25 * sum);
                        } else {
                            // Exact: the mean of four codes is sum/4; +2 rounds halves up.
                            const int sum = t[0][c] + t[1][c] + t[2][c] + t[3][c];
                            out[c] = static_cast<std::uint8_t>((sum + 2) / 4);
                        }
                    }
                    break;
                }
                case TexelFormat::RGBA16:
                    for (int c = 0; c < 4; ++c) {
                        const int sum = load16(t[0] + 2 * c) + load16(t[1] + 2 * c) +
                                        load16(t[2] + 2 * c) + load16(t[3] + 2 * c);
                        const int v = (sum + 2) / 4; // exact mean, halves rounded up
                        out[2 * c] = static_cast<std::uint8_t>(v & 0xFF);
                        out[2 * c + 1] = static_cast<std::uint8_t>(v >> 8);
                    }
                    break;
                case TexelFormat::RGBA32F:
                    for (int c = 0; c < 4; ++c) {
                        float v[4];
                        for (int k = 0; k < 4; ++k) {
                            std::memcpy(&v[k], t[k] + 4 * c, sizeof(float));
                        }
                        const float m = boxMean4(v[0], v[1], v[2], v[3]);
                        std::memcpy(out + 4 * c, &m, sizeof(float));
                    }
                    break;
                }
            }
        }
    });
    return dst;
}

void buildBoxMips(Texture& tex) {
    if (tex.levels.empty()) {
        return;
    }
    tex.levels.resize(1);
    const int n = mipLevelCount(tex.levels[0].width, tex.levels[0].height);
    tex.levels.reserve(static_cast<std::size_t>(n));
    for (int l = 1; l < n; ++l) {
        tex.levels.push_back(boxFilterLevel(tex.levels.back(), tex.format, tex.colorSpace));
    }
}

} // namespace sandref
