// Textures on the GPU: every mip level of the texture module's textures uploaded as it is
// (never regenerated, never glGenerateMipmap), and the checksum of what the GPU holds.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "sandref/texture/params.h"
#include "sandref/texture/texture.h"
#include "sandref/texture/texture_set.h"

namespace sandref::gl {

// One GL texture object holding every level of a Texture.
struct GpuTexture {
    unsigned name = 0; // GL texture name
    const Texture* source = nullptr;
    int levels = 0;
};

// The textures of a frame, one GL texture per distinct Texture of a TextureSet.
class GpuTextureSet {
public:
    GpuTextureSet() = default;
    ~GpuTextureSet();
    GpuTextureSet(const GpuTextureSet&) = delete;
    GpuTextureSet& operator=(const GpuTextureSet&) = delete;

    // Uploads every texture of `set` level by level (glTexStorage2D + glTexSubImage2D), then
    // reads each level back (glGetTexImage) and compares its 64-bit FNV-1a with the checksum the
    // texture module gives for that level (the value `sandref textures` writes into the
    // manifest); a mismatch throws RenderError naming the texture and level.
    void upload(const TextureSet& set);
    // The GL texture of `t` (0 when t is null or not uploaded).
    [[nodiscard]] unsigned nameOf(const Texture* t) const noexcept;
    [[nodiscard]] const std::vector<GpuTexture>& textures() const noexcept { return mTextures; }

private:
    std::vector<GpuTexture> mTextures;
};

// The bytes of level `level` as the GPU holds them, read back with glGetTexImage in the
// texture's own format (R8, RGBA8, RGBA16 little-endian, RGBA32F), rows in upload order.
[[nodiscard]] std::vector<std::uint8_t> readBackLevel(const GpuTexture& t, int level);

// A GL sampler object for a SamplerDesc (wrap, min/mag filter, LOD bias, max anisotropy clamped
// to the device's); the caller deletes it. `hasMips` selects the mipmapped minification filter
// for trilinear.
[[nodiscard]] unsigned makeSampler(const SamplerDesc& s, bool hasMips, int deviceMaxAniso);

} // namespace sandref::gl
