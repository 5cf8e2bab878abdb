// The deferred lighting pass, apart from the scene and the rasterizer: it reads a G-buffer view
// (planes of the frame's own G-buffer, or of a stored one for `sandref relight`), a lighting
// frame (camera, ambient, lights) and per-material constants, and nothing else. The per-pixel
// work, shadeGBufferPixel, is the one definition the pass and `sandref probe` share.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "sandref/passes/frame.h"
#include "sandref/shading/lights.h"
#include "sandref/shading/shader.h"

namespace sandref {

// One channel of a G-buffer plane: pixel i (row-major, top row first) holds data[i * stride].
// A null `data` means the channel is absent.
// T: float, or double for the double pipeline's tile G-buffers (docs/accuracy.md).
template <typename T>
struct GBufferChannelT {
    const T* data = nullptr;
    std::size_t stride = 1;
    [[nodiscard]] bool present() const noexcept { return data != nullptr; }
    [[nodiscard]] T at(std::size_t i) const noexcept { return data[i * stride]; }
};
using GBufferChannel = GBufferChannelT<float>;

// The G-buffer as the lighting pass reads it (spec §2, "G-buffer" and "Per-pixel inputs"). Each
// plane is one channel per component; a plane is present when all its channels are, and an
// absent plane takes the default named beside it.
template <typename T>
struct GBufferViewT {
    int width = 0, height = 0;
    // Image coordinates of the view's first pixel: non-zero for a window (the probe's quad,
    // passes/pixel_frame.h); index() takes image coordinates either way.
    int originX = 0, originY = 0;
    // Material index per pixel, GBuffer::kNoMaterial where nothing is drawn. Required: coverage
    // comes from it (a pixel is shaded exactly when it names a material).
    const std::uint16_t* material = nullptr;
    using Channel = GBufferChannelT<T>;
    Channel windowDepth;             // d; P is reconstructed from it (spec §2) ...
    std::array<Channel, 3> position; // ... unless the world position is stored
    std::array<Channel, 3> normal;   // N (G1); absent: (0, 0, 0), shaded as +Y (spec §3)
    std::array<Channel, 3> albedo;   // A (G0.rgb); absent: (1, 1, 1)
    Channel roughness;               // rho_r (G2.r); absent: 1
    Channel sparkle;                 // P (G2.b); absent: 0
    Channel sandMask;                // M (G0.a), sand when >= 0.5; absent: the material's
    // The values of absent planes named above.
    static constexpr float kAbsentNormal = 0.0f, kAbsentAlbedo = 1.0f, kAbsentRoughness = 1.0f,
                           kAbsentSparkle = 0.0f;
    // A three-channel plane is present when all its channels are.
    [[nodiscard]] static bool present(const std::array<Channel, 3>& plane) noexcept {
        return plane[0].present() && plane[1].present() && plane[2].present();
    }
    [[nodiscard]] bool hasPosition() const noexcept { return present(position); }
    [[nodiscard]] std::size_t index(int x, int y) const noexcept {
        return static_cast<std::size_t>(y - originY) * static_cast<std::size_t>(width) +
               static_cast<std::size_t>(x - originX);
    }
};

using GBufferView = GBufferViewT<float>;

// The frame's own G-buffer as a view (every allocated plane; the position is reconstructed).
[[nodiscard]] GBufferView gbufferView(const GBuffer& gb) noexcept;
[[nodiscard]] GBufferViewT<double> gbufferView(const GBufferT<double>& gb) noexcept;

// A material's constants for the pixels of either mask value: terms[0] shades M = 0 (plain
// Lambert), terms[1] M = 1 (sand), both resolved once from the frame's ShadingParams, in T
// (float, or double for the double pipeline).
template <typename T>
struct MaterialConstantsT {
    bool sand = true; // the material's own flag: M where the G-buffer stores no mask
    std::array<MaterialTerms<T>, 2> terms;
    [[nodiscard]] const MaterialTerms<T>& of(bool sandMask) const noexcept {
        return terms[sandMask ? 1 : 0];
    }
};
using MaterialConstants = MaterialConstantsT<float>;

// Both mask values' terms of one material.
template <typename T = float>
[[nodiscard]] MaterialConstantsT<T> materialConstants(const ShadingParams& p);

// Everything the lighting pass reads besides the G-buffer, for the pipeline of precision T: the
// float pipeline's LightingFrame, the double pipeline's LightingFrameD. Both hold the same
// camera; the lights' C I and the materials' terms are formed in T.
template <typename T>
struct LightingFrameT {
    CameraSetup camera;
    // inverseViewProj<T>(camera), for the position reconstruction: set with the camera
    // (makeLightingFrame does).
    Mat4T<T> invViewProj{T(1)};
    Vec3 ambient{0.0f};
    std::vector<FrameLightT<T>> lights;
    std::vector<MaterialConstantsT<T>> materials; // scene order, from FrameNeeds::shading
    // shadeTile first drops the lights that provably add nothing to the tile (a point light
    // whose range misses the tile's positions, a directional light below every normal of the
    // tile): the same bits, less work (docs/performance.md, "Lights culled per tile"). Tests
    // switch it off to compare.
    bool cullLightsPerTile = true;
};
using LightingFrame = LightingFrameT<float>;
using LightingFrameD = LightingFrameT<double>;

template <typename T = float>
[[nodiscard]] std::vector<FrameLightT<T>> frameLights(const Scene& scene);
template <typename T = float>
[[nodiscard]] LightingFrameT<T> makeLightingFrame(const Scene& scene, const FrameNeeds& needs,
                                                  const CameraSetup& cam);

// World position from window depth by the reconstruction of spec §2, in float.
[[nodiscard]] Vec3 reconstructPosition(const CameraSetup& cam, int x, int y, float depth) noexcept;
// The same with inverseViewProj<float>(cam) given, for a caller that reconstructs every pixel.
[[nodiscard]] Vec3 reconstructPosition(const CameraSetup& cam, const Mat4& invViewProj, int x,
                                       int y, float depth) noexcept;

// One covered G-buffer pixel, shaded.
struct ShadedPixel {
    Vec3 P{0.0f};                    // world position: stored, or reconstructed from the depth
    bool sand = true;                // M the pixel was shaded with
    std::size_t lightsReaching = 0;  // lights gathered and shaded
    std::uint64_t lightsSkipped = 0; // lights that do not reach P
    ShadeResult<float> result;
};

// The lighting pass's work for covered pixel (x, y), the one definition the pass and the probe
// share: P from the view's position plane when present, else reconstructed from its window depth
// (spec §2); V (ViewVector, shading/lights-inl.h); N, albedo, roughness, sparkle and M from their
// planes (the defaults of GBufferView where absent); the lights that reach P; and shadePixel with
// the material's constants. `lights` is scratch space for lf.lights.size() samples; `trace` (may be
// null) receives shadePixel's trace.
[[nodiscard]] ShadedPixel shadeGBufferPixel(const LightingFrame& lf, const GBufferView& gb, int x,
                                            int y, ShadeTrace<float>* trace) noexcept;

// The counters of the lighting pass (RenderStats' pixelsShaded ... tilesShaded), summed over
// the tiles shaded.
struct LightingCounts {
    std::uint64_t shaded = 0, evaluations = 0, skipped = 0, badNormals = 0, tiles = 0;
    std::uint64_t tileLightsCulled = 0; // (tile, light) pairs culled before shading
    std::uint64_t sand = 0;             // pixels shaded with the sand terms (M = 1)
    LightingCounts& operator+=(const LightingCounts& o) noexcept;
};
// Writes c into the matching fields of `stats`.
void storeLightingCounts(const LightingCounts& c, RenderStats& stats) noexcept;

// Sizes the accumulation buffers for a frame: beauty always, a layer plane where the scene
// needs the layer and wantLayerPlanes is set, the position plane where wantPosition is set
// (keeping an earlier frame's memory; the others are freed). With fill, every pixel gets its
// nothing-drawn value (fillLayerRect); without, the caller fills each tile before shading it.
void allocateLayerBuffers(LayerBuffers& out, int width, int height, const FrameNeeds& needs,
                          bool wantLayerPlanes, bool wantPosition, const Vec3& background,
                          bool fill = true);
// The nothing-drawn values inside r (image coordinates): beauty = (background, alpha 0), the
// layer and position planes 0.
template <typename T>
void fillLayerRect(LayerBuffersT<T>& out, const Rect& r, const Vec3& background) noexcept;

// Shades every covered pixel of tile r of `gb` into `out` (grouped by material and mask, then
// full vectors) and adds its figures to `counts`; a tile without coverage costs one scan of
// its material ids and counts nothing. With `background`, the tile's uncovered pixels get the
// nothing-drawn values of fillLayerRect on that scan (the tile then needs no fill first);
// without, they are left as they are. The pixels outside r are not touched, so tiles may be
// shaded in parallel and in any order.
void shadeTile(const LightingFrame& lf, const GBufferView& gb, const Rect& r, LayerBuffers& out,
               LightingCounts& counts, const Vec3* background = nullptr);
// The same in double (the double pipeline): a tile's double G-buffer window into a double
// window of layer buffers with the same origin and size, every term in double lanes.
void shadeTile(const LightingFrameD& lf, const GBufferViewT<double>& gb, const Rect& r,
               LayerBuffersT<double>& out, LightingCounts& counts,
               const Vec3* background = nullptr);

// How many of lf.lights shadeTile shades in tile r: those its per-tile culling keeps (all of
// them when lf.cullLightsPerTile is off). The debug view lights-per-tile (docs/debug-views.md).
[[nodiscard]] std::size_t tileLightsKept(const LightingFrame& lf, const GBufferView& gb,
                                         const Rect& r);

// Lighting pass over every covered pixel of `gb`: shadeTile over tiles of tileSize in
// parallel, into `out` as allocateLayerBuffers filled it.
void lightingPass(const LightingFrame& lf, const GBufferView& gb, int tileSize, LayerBuffers& out,
                  RenderStats& stats);

} // namespace sandref
