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
// attribute a is interpolated as sum_i w_i * a_i with w = evalPixel(...).weights.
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
// triangle's double plane equations (see SetupTriangle::lc), then perspective correction. One
// lane of the vector evaluation of raster/planes-inl.h (EvalPlanes), which the resolve runs on
// whole quads (in float, or in double for the double pipeline), so both give the same bits.
[[nodiscard]] PixelEval evalPixel(const SetupTriangle& tri, int px, int py) noexcept;

// What the plane evaluation on lanes reads of up to kCap set-up triangles, one array per value
// (raster/planes-inl.h): the barycentric planes and their anchor, 1/w and the source weights
// of the set-up vertices (in T), and the depth plane. The arrays are padded so that a vector of
// up to kPad lanes can be loaded from any of the kCap entries.
template <typename T, int kCap>
struct PlaneTableT {
    static constexpr int kPad = 16;
    static constexpr int kSize = kCap + kPad;
    double lc[3][kSize]{}, la[3][kSize]{}, lb[3][kSize]{};
    double ax[kSize]{}, ay[kSize]{}; // pixelBounds' top-left pixel
    double z0[kSize]{}, zdx[kSize]{}, zdy[kSize]{};
    double x0[kSize]{}, y0[kSize]{};       // vertex 0 in pixel units (detail::pixelCoord)
    T invW[3][kSize]{}, sw[3][3][kSize]{}; // sw[k][c]: component c of srcWeights[k]
    // Entry i from `tri`.
    void set(int i, const SetupTriangle& tri) noexcept;
};

namespace detail {
// Vertex position in pixel-index units (centre of pixel p <-> p). Exact in double: the 24.8
// value has at most 25 significant bits.
[[nodiscard]] inline double pixelCoord(std::int32_t fixed) noexcept {
    return (static_cast<double>(fixed) - 128.0) / 256.0;
}
} // namespace detail

template <typename T, int kCap>
void PlaneTableT<T, kCap>::set(int i, const SetupTriangle& tri) noexcept {
    const auto k0 = static_cast<std::size_t>(i);
    for (int k = 0; k < 3; ++k) {
        lc[k][k0] = tri.lc[k];
        la[k][k0] = tri.la[k];
        lb[k][k0] = tri.lb[k];
        invW[k][k0] = static_cast<T>(tri.invW[k]);
        for (int c = 0; c < 3; ++c) {
            sw[k][c][k0] = static_cast<T>(tri.srcWeights[k][c]);
        }
    }
    ax[k0] = static_cast<double>(tri.pixelBounds.x0);
    ay[k0] = static_cast<double>(tri.pixelBounds.y0);
    z0[k0] = static_cast<double>(tri.z[0]);
    zdx[k0] = tri.zdx;
    zdy[k0] = tri.zdy;
    x0[k0] = detail::pixelCoord(tri.x[0]);
    y0[k0] = detail::pixelCoord(tri.y[0]);
}

// Window depth of `tri`'s plane at the centre of pixel (px, py), clamped to [0, 1]. This is the
// value the depth test uses and the one evalPixel returns, bit for bit.
[[nodiscard]] float evalDepth(const SetupTriangle& tri, int px, int py) noexcept;

// Guard band: window x/y may reach this many pixels beyond each side of the viewport before a
// triangle is clipped against the guard-band planes (docs/rasterizer.md, "Fixed-point bit budget").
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
