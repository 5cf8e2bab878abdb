// Tile-based triangle rasterizer following the GPU rules (docs/rasterizer.md):
//   clip-space input -> homogeneous near/far clipping (before the divide) -> viewport ->
//   24.8 fixed-point snap -> exact integer area (degenerate / cull) -> binning into tiles
//   (TBB, submission order kept per tile) -> per-tile coverage with the top-left fill rule,
//   one sample at each pixel centre, window depth interpolated linearly, LESS depth test.
// Output is a visibility buffer (depth + triangle id per pixel) plus the set-up triangles,
// from which attributes, helper pixels and quad derivatives are evaluated exactly.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "sandref/core/buffer.h"
#include "sandref/core/types.h"

namespace sandref::raster {

inline constexpr int kSubpixelBits = 8;
inline constexpr int kSubpixelScale = 1 << kSubpixelBits; // 24.8 fixed point
inline constexpr std::uint32_t kNoTriangle = 0xFFFFFFFFu;

enum class CullMode : std::uint8_t { None, Back };
// Which edges own the samples that lie exactly on them (y-down screen space).
enum class FillRule : std::uint8_t { TopLeft, BottomLeft };
// Which vertex positions the attribute barycentrics come from (raster spec §4.4): the snapped
// 24.8 positions coverage uses, or the unsnapped window positions rounded to float (llvmpipe's
// attribute planes). Coverage and depth always use the snapped integers.
enum class Interpolation : std::uint8_t { Snapped, Unsnapped };

// A run of triangles drawn with one cull mode (one mesh / material).
struct DrawRange {
    std::uint32_t firstTriangle = 0;
    std::uint32_t triangleCount = 0;
    CullMode cull = CullMode::Back;
};

// Front faces are counter-clockwise in normalised device coordinates (OpenGL, y up).
struct DrawInput {
    int width = 0;
    int height = 0;
    int tileSize = 64; // [8, 256]
    FillRule fillRule = FillRule::TopLeft;
    Interpolation interpolation = Interpolation::Snapped;
    // Pixels rasterized; empty = the whole viewport. Setup is the same either way (every
    // triangle, same ids, same planes); binning and coverage skip what lies outside, which stays
    // cleared (depth 1, kNoTriangle). Inside it the visibility is bit-identical to a full frame's.
    Rect scissor{};
    std::span<const Vec4> clipPositions;    // per vertex
    std::span<const std::uint32_t> indices; // 3 per triangle
    std::span<const DrawRange> draws;       // cover every triangle exactly once
};

// A triangle after clipping and setup. Vertex k of the set-up triangle is the combination
// srcWeights[k] of the three vertices of the source triangle (in clip space), so any vertex
// attribute a is interpolated as sum_i w_i * a_i with w = evalWeights(...).
struct SetupTriangle {
    std::uint32_t sourceTriangle = 0; // index into DrawInput's triangles
    std::int32_t x[3]{}, y[3]{};      // snapped window coordinates, 24.8, y-down
    float z[3]{};                     // window depth in [0, 1]
    float invW[3]{};                  // 1 / w_clip
    Vec3 srcWeights[3]{};
    std::int64_t area2 = 0; // twice the signed area in fixed point, > 0 (vertices
                            // reordered so that every triangle winds one way)
    bool frontFacing = true;
    Rect pixelBounds;            // pixels whose centres lie in the snapped bounding box,
                                 // clipped to the viewport (never empty)
    double zdx = 0.0, zdy = 0.0; // window-depth gradient per pixel step (see evalDepth)
    // Screen-space barycentric planes anchored at pixelBounds' top-left pixel (ax, ay):
    // l_i(px, py) = (lc[i] + la[i] * (px - ax)) + lb[i] * (py - ay). Snapped interpolation:
    // lc is the exact integer edge function at the anchor's centre divided once by area2, and
    // la/lb are the per-pixel steps 256 * dE/dx / area2, 256 * dE/dy / area2 (double).
    // Unsnapped: the same edge functions in double from the float window positions, in pixels
    // (see DrawInput::interpolation).
    double lc[3]{}, la[3]{}, lb[3]{};
};

// Per-pixel result of evaluating a set-up triangle at a pixel centre (inside or outside it:
// helper pixels use the same plane equations).
// T is float, or double for the double pipeline (docs/accuracy.md).
template <typename T>
struct PixelEvalT {
    Vec3T<T> weights{T(0)}; // perspective-correct weights of the *source* triangle's vertices
    T depth = T(1);         // window depth, linear in screen space
    T invW = T(0);          // perspective-correct 1/w (view depth = 1 / invW)
};
using PixelEval = PixelEvalT<float>;

// Evaluates `tri` at the centre of pixel (px, py) (y-down): screen-space barycentrics from the
// triangle's double plane equations (see SetupTriangle::lc), then perspective correction.
[[nodiscard]] PixelEval evalPixel(const SetupTriangle& tri, int px, int py) noexcept;
// evalPixel without the depth (helper-pixel attribute evaluation); weights and invW are
// bit-identical to evalPixel's.
[[nodiscard]] PixelEval evalWeights(const SetupTriangle& tri, int px, int py) noexcept;
// The same two in T: for float they are evalPixel and evalWeights; for double the planes are
// not rounded to float and the perspective correction is in double (the depth is the double
// plane value, clamped to [0, 1] like evalDepth).
template <typename T>
[[nodiscard]] PixelEvalT<T> evalPixelT(const SetupTriangle& tri, int px, int py) noexcept;
// Defined here, so that the resolve inlines it in its helper-pixel evaluations.
template <typename T>
[[nodiscard]] inline PixelEvalT<T> evalWeightsT(const SetupTriangle& tri, int px, int py) noexcept {
    // Screen-space barycentrics from the double planes (fixed order, no contraction), rounded
    // to float once (kept in double by the double pipeline). Within a triangle's bounds the
    // planes reproduce E_i / area2 to a few double ulps, far below float resolution.
    const double dx = static_cast<double>(px - tri.pixelBounds.x0);
    const double dy = static_cast<double>(py - tri.pixelBounds.y0);
    T l[3];
    for (int i = 0; i < 3; ++i) {
        l[i] = static_cast<T>((tri.lc[i] + tri.la[i] * dx) + tri.lb[i] * dy);
    }
    // Perspective correction in T, in this order: s_i = l_i invW_i, sum = (s0 + s1) + s2.
    const T s0 = l[0] * T(tri.invW[0]), s1 = l[1] * T(tri.invW[1]), s2 = l[2] * T(tri.invW[2]);
    const T sum = (s0 + s1) + s2;
    T b0 = l[0], b1 = l[1], b2 = l[2];
    // A helper pixel beyond the plane's horizon has no perspective-correct weights (1/w <= 0);
    // it falls back to the screen-space barycentrics.
    if (sum > T(0)) {
        b0 = s0 / sum;
        b1 = s1 / sum;
        b2 = s2 / sum;
    }
    PixelEvalT<T> r;
    r.weights = (Vec3T<T>(tri.srcWeights[0]) * b0 + Vec3T<T>(tri.srcWeights[1]) * b1) +
                Vec3T<T>(tri.srcWeights[2]) * b2;
    r.invW = sum;
    return r;
}

// Window depth of `tri`'s plane at the centre of pixel (px, py), clamped to [0, 1]. This is the
// value the depth test uses and the one evalPixel returns, bit for bit.
[[nodiscard]] float evalDepth(const SetupTriangle& tri, int px, int py) noexcept;

// Guard band: window x/y may reach this many pixels beyond each side of the viewport before a
// triangle is clipped against the guard-band planes (docs/rasterizer.md, "Bit budget").
inline constexpr int kGuardBandPx = 1 << 14;
// Largest accepted viewport side; together with the guard band it bounds |x|, |y| < 2^24 in 24.8.
inline constexpr int kMaxViewportPx = 1 << 14;

struct VisBuffer {
    int width = 0, height = 0;
    Buffer<float> depth;            // cleared to 1.0
    Buffer<std::uint32_t> triangle; // index into RasterResult::triangles, or kNoTriangle
};

struct RasterStats {
    std::uint64_t trianglesIn = 0;
    std::uint64_t culled = 0;        // back faces
    std::uint64_t clipped = 0;       // triangles that needed near/far (or guard-band) clipping
    std::uint64_t outside = 0;       // entirely outside the view volume or the viewport
    std::uint64_t degenerate = 0;    // zero snapped area
    std::uint64_t dropped = 0;       // NaN/Inf vertex positions
    std::uint64_t setup = 0;         // set-up triangles produced (after clipping)
    std::uint64_t binned = 0;        // (triangle, tile) bin entries
    std::uint64_t pixelsCovered = 0; // samples that passed coverage and depth (last writer)
    std::uint64_t tilesNonEmpty = 0;
    double setupMs = 0.0, binningMs = 0.0, rasterMs = 0.0;
};

struct RasterResult {
    std::vector<SetupTriangle> triangles;
    VisBuffer vis;
    RasterStats stats;
};

// Rasterizes everything. `onTileDone(rect)` (optional) runs in the task that finished the tile,
// right after its visibility is final; it may read vis inside rect and write other per-pixel
// buffers inside rect. Tiles run in parallel on the current TBB arena. Results are identical
// for any thread count and tile size. Tiles that no set-up triangle was binned to are left
// cleared (depth 1, kNoTriangle) and onTileDone is NOT called for them.
// Throws RenderError for an invalid size, tile size or draw list, InputError for an index that
// does not name a vertex; nothing throws once rasterization has started.
[[nodiscard]] RasterResult rasterize(const DrawInput& input,
                                     const std::function<void(const Rect&)>& onTileDone = {});

// Same, writing into `result` and reusing the capacity of its vectors, so repeated frames do
// not pay for fresh pages (page faults dominate the first frame on small VMs). Every field of
// `result` is overwritten; the output is identical to rasterize(input).
void rasterizeInto(const DrawInput& input, RasterResult& result,
                   const std::function<void(const Rect&)>& onTileDone = {});

} // namespace sandref::raster
