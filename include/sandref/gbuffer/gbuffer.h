// The software G-buffer: float32 planes in structure-of-arrays form. Only the planes a scene
// needs are allocated (an empty vector means "not present"). Pixel (x, y) (row 0 at the top)
// of sample s lives at index (y * width + x) * samples + s; match mode uses samples = 1, the
// per-sample dimension is there for a converged "truth" mode.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "sandref/core/buffer.h"
#include "sandref/core/types.h"

namespace sandref {

// Which planes to allocate.
struct GBufferLayout {
    bool position = false;    // world position xyz (otherwise reconstructed from depth)
    bool viewDepth = false;   // positive view-space depth, metres (EXR "Z")
    bool geoNormal = false;   // interpolated geometric (vertex) normal, world space
    bool normal = true;       // final shading normal N (G1), world space, unit; zero where the
                              // vertex normals give no direction (shaded as +Y, spec 3)
    bool albedo = true;       // linear albedo (G0.rgb)
    bool roughness = false;   // G2.r
    bool metalness = false;
    bool uv = false;          // mapping coordinates
    bool uvDerivatives = false; // their quad derivatives (the geometry pass computes them for
                                // texture lookups either way; stored for replay / inspection)
    bool sparkle = false;     // sparkle value P (G2.b)
};

struct GBuffer {
    int width = 0, height = 0, samples = 1;
    GBufferLayout layout;
    Buffer<float> depth;            // window depth, 1.0 = nothing drawn (always present)
    Buffer<std::uint16_t> material; // material id, 0xFFFF = none (always present)
    Buffer<float> viewDepth;
    Buffer<float> position;   // 3 per sample
    Buffer<float> geoNormal;  // 3 per sample
    Buffer<float> normal;     // 3 per sample
    Buffer<float> albedo;     // 3 per sample
    Buffer<float> sandMask;   // G0.a (allocated with albedo)
    Buffer<float> roughness;
    Buffer<float> metalness;
    Buffer<float> uv;         // 2 per sample: mapping coordinate in metres (WorldXZ) or
                                   // uv * uvScale (MeshUV)
    Buffer<float> duvdx;      // 2 per sample, quad derivative along +x
    Buffer<float> duvdy;      // 2 per sample, quad derivative along +y (down the image)
    Buffer<float> sparkle;

    static constexpr std::uint16_t kNoMaterial = 0xFFFF;

    void allocate(int w, int h, const GBufferLayout& l, int samplesPerPixel = 1);
    [[nodiscard]] std::size_t index(int x, int y, int s = 0) const noexcept {
        return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                static_cast<std::size_t>(x)) * static_cast<std::size_t>(samples) +
               static_cast<std::size_t>(s);
    }
    [[nodiscard]] bool covered(std::size_t i) const noexcept { return material[i] != kNoMaterial; }
    // Bytes allocated by all planes (reported by --stats).
    [[nodiscard]] std::size_t bytes() const noexcept;
};

} // namespace sandref
