// The software G-buffer: float32 planes (double for the double pipeline, GBufferT<double>) in
// structure-of-arrays form. Only the planes a scene
// needs are allocated (an empty vector means "not present"). Pixel (x, y) (row 0 at the top)
// lives at index y * width + x; a plane of n components holds them interleaved per pixel.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "sandref/core/buffer.h"
#include "sandref/core/types.h"

namespace sandref {

// Which planes to allocate.
struct GBufferLayout {
    bool viewDepth = false; // positive view-space depth, metres (EXR "Z")
    bool geoNormal = false; // interpolated geometric (vertex) normal, world space
    bool normal = true;     // final shading normal N (G1), world space, unit; zero where the
                            // vertex normals give no direction (shaded as +Y, spec §3)
    bool albedo = true;     // linear albedo (G0.rgb)
    bool roughness = false; // G2.r
    bool metalness = false;
    bool uv = false;            // mapping coordinates
    bool uvDerivatives = false; // their quad derivatives (the geometry pass computes them for
                                // texture lookups either way; stored for replay / inspection)
    bool sparkle = false;       // sparkle value P (G2.b)
    // Output-only planes, written by the resolve with the others (the lighting pass reads the
    // id and the material's sand flag, not these):
    bool materialId = false; // the id as a float, -1 where nothing is drawn (EXR "materialId")
    bool sandMask = false;   // M (G0.a): 1 sand/snow material, 0 other or nothing drawn
};

template <typename T>
struct GBufferT {
    int width = 0, height = 0;
    // Image position of the stored window's top-left pixel. A frame's G-buffer holds the whole
    // image (origin 0, 0); one may hold only a window of it (`sandref probe` keeps the probed
    // pixel's 2x2 quad, passes/pixel_frame.h). index() takes image coordinates either way.
    int originX = 0, originY = 0;
    GBufferLayout layout;
    Buffer<T> depth;                // window depth, 1.0 = nothing drawn (always present)
    Buffer<std::uint16_t> material; // material id, 0xFFFF = none (always present)
    Buffer<T> viewDepth;
    Buffer<T> geoNormal; // 3 per pixel
    Buffer<T> normal;    // 3 per pixel
    Buffer<T> albedo;    // 3 per pixel
    Buffer<T> roughness;
    Buffer<T> metalness;
    Buffer<T> uv;    // 2 per pixel: mapping coordinate in metres (WorldXZ) or
                     // uv * uvScale (MeshUV)
    Buffer<T> duvdx; // 2 per pixel, quad derivative along +x
    Buffer<T> duvdy; // 2 per pixel, quad derivative along +y (down the image)
    Buffer<T> sparkle;
    Buffer<T> materialId;
    Buffer<T> sandMask;

    static constexpr std::uint16_t kNoMaterial = 0xFFFF;

    // Sizes the planes layout l asks for (keeping an earlier frame's memory) and frees the
    // others. With fill, every pixel gets its nothing-drawn value; without, the values are
    // left to fillRect (a frame fills each tile just before resolving it, while it is in the
    // cache, instead of a separate pass over ~60-150 MB at 1080p).
    void allocate(int w, int h, const GBufferLayout& l, bool fill = true);
    // Sets every pixel of r (image coordinates, inside the stored window) to the
    // nothing-drawn values. Without `constantPlanes`, the planes that hold a constant of the
    // pixel's material (roughness, metalness, materialId, sandMask) are left as they are: the
    // resolve of r writes every pixel of those (surface/surface.h, resolveRect).
    void fillRect(const Rect& r, bool constantPlanes = true);
    // Whether v is one of those constant planes (the list storeConstantPlanes in
    // src/surface/surface.cpp writes; materialId holds the id itself).
    [[nodiscard]] bool isConstantPlane(const Buffer<T>& v) const noexcept {
        return &v == &roughness || &v == &metalness || &v == &materialId || &v == &sandMask;
    }
    [[nodiscard]] std::size_t index(int x, int y) const noexcept {
        return static_cast<std::size_t>(y - originY) * static_cast<std::size_t>(width) +
               static_cast<std::size_t>(x - originX);
    }
    [[nodiscard]] bool covered(std::size_t i) const noexcept { return material[i] != kNoMaterial; }
    // Bytes allocated by all planes (reported by --stats).
    [[nodiscard]] std::size_t bytes() const noexcept;

    // The float planes, listed once: f(plane, wanted by layout l, components per pixel, the
    // value of a pixel nothing covers).
    template <typename Self, typename F>
    static void forEachFloatPlane(Self& g, const GBufferLayout& l, F&& f) {
        f(g.depth, true, 1, T(1)); // window depth of the far plane
        f(g.viewDepth, l.viewDepth, 1, T(0));
        f(g.geoNormal, l.geoNormal, 3, T(0));
        f(g.normal, l.normal, 3, T(0));
        f(g.albedo, l.albedo, 3, T(0));
        f(g.roughness, l.roughness, 1, T(0));
        f(g.metalness, l.metalness, 1, T(0));
        f(g.uv, l.uv, 2, T(0));
        f(g.duvdx, l.uvDerivatives, 2, T(0));
        f(g.duvdy, l.uvDerivatives, 2, T(0));
        f(g.sparkle, l.sparkle, 1, T(0));
        f(g.materialId, l.materialId, 1, T(-1));
        f(g.sandMask, l.sandMask, 1, T(0));
    }
};

// The frame's G-buffer. The double pipeline resolves each tile into a GBufferT<double> window
// of its own (passes/render.cpp) and rounds to this one only the planes a file stores.
using GBuffer = GBufferT<float>;
extern template struct GBufferT<float>;
extern template struct GBufferT<double>;

} // namespace sandref
