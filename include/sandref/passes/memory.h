// How much memory a frame will take, estimated from the scene before anything is allocated, and
// the limit a render is refused beyond (docs/reliability.md, "Resources").
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "sandref/passes/frame.h"

namespace sandref {

// Bytes per part of the frame. Per-pixel parts are exact for the planes that the scene's layers
// and outputs allocate; geometry counts the height fields exactly and an OBJ file as a bound
// derived from its size; textures count every level of every map (files from their header).
struct MemoryEstimate {
    std::uint64_t gbuffer = 0;  // G-buffer planes (sandref/gbuffer/gbuffer.h)
    std::uint64_t layers = 0;   // beauty + layer planes
    std::uint64_t raster = 0;   // visibility buffer (depth + triangle id)
    std::uint64_t post = 0;     // Compose input/output copies, bloom planes, the 8-bit image
    std::uint64_t output = 0;   // EXR band buffer
    std::uint64_t geometry = 0; // vertices, indices, clip positions, set-up triangles
    std::uint64_t textures = 0; // every map and mip level the scene generates or loads
    // samplesPerPixel > 1: the double sums of beauty and layers, and the samples' own
    // visibility buffer (the pixel-centre one is kept for the G-buffer outputs)
    std::uint64_t accumulation = 0;
    // The texture file whose header asks for the most (empty when no file is read).
    struct TextureFileSize {
        std::string path;
        int width = 0, height = 0;
        std::uint64_t bytes = 0;
    } largestTexture;
    [[nodiscard]] std::uint64_t total() const noexcept {
        return gbuffer + layers + raster + post + output + geometry + textures + accumulation;
    }
};

[[nodiscard]] MemoryEstimate estimateMemory(const Scene& scene, const FrameNeeds& needs);

// The default limit: 3/4 of the machine's physical memory (what a render may take without
// pushing the rest of the system into swap or the kernel's out-of-memory killer).
[[nodiscard]] std::uint64_t defaultMemoryLimit() noexcept;

// "512M", "8G", "1.5G", "3000000" (bytes); K/M/G/T are binary (KiB...). Throws InputError
// naming `option` for anything else, zero or a value beyond 2^60.
[[nodiscard]] std::uint64_t parseMemorySize(const std::string& text, const std::string& option);

// "12.3 GiB" style text.
[[nodiscard]] std::string formatBytes(std::uint64_t bytes);

// Throws InputError "<scene>: the render needs about X (gbuffer A, layers B, ...), more than the
// memory limit Y (--max-memory)" when estimate.total() > limit. When one texture file takes
// more than half of X, the line starts with it: "<texture>: the texture's header asks for WxH
// texels, about T; <scene>: the render needs about X ...".
void checkMemory(const Scene& scene, const MemoryEstimate& estimate, std::uint64_t limit,
                 const std::string& limitSource);

} // namespace sandref
