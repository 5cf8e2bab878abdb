// The frame pipeline. Every stage takes plain values and returns plain values:
//
//   Scene --prepareGeometry--> Geometry --prepareTextures--> MaterialTextures
//         --makeCameraSetup--> CameraSetup
//   (Geometry, CameraSetup) --raster::rasterize--> visibility, per tile --resolveTile--> GBuffer
//   (GBuffer, Scene, CameraSetup) --lightingPass--> LayerBuffers (beauty + one plane per layer)
//   LayerBuffers.beauty --postProcess--> display RGB --encodeSrgb8--> PNG bytes
//
// render() runs all of them; the stages are public so tests, `sandref probe` and later a
// G-buffer replay can run any of them alone.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sandref/core/buffer.h"
#include "sandref/core/types.h"
#include "sandref/gbuffer/gbuffer.h"
#include "sandref/mesh/mesh.h"
#include "sandref/post/compose.h"
#include "sandref/raster/raster.h"
#include "sandref/scene/scene.h"
#include "sandref/texture/texture.h"

namespace sandref {

// All meshes of a scene concatenated, in world space.
struct Geometry {
    std::vector<Vec3> positions;
    std::vector<Vec3> normals;  // unit
    std::vector<Vec4> tangents; // xyz = T, w = handedness (B = w * cross(N, T))
    std::vector<Vec2> uvs;      // mesh UVs (zero where the mesh has none)
    std::vector<std::uint32_t> indices;
    std::vector<std::uint16_t> triangleMaterial; // per triangle
    std::vector<raster::DrawRange> draws;        // one per mesh
    [[nodiscard]] std::size_t triangleCount() const noexcept { return indices.size() / 3; }
};

// Textures a material uses; null where the material (or the scene's layer switches) does not
// need the map. Textures are shared between materials with equal parameters.
struct MaterialTextures {
    const Texture* albedo = nullptr;
    const Texture* glitter = nullptr;
    const Texture* sparkle = nullptr;
    const Texture* wavy = nullptr;
    const Texture* small = nullptr;
};

struct TextureSet {
    std::vector<std::unique_ptr<Texture>> owned;
    std::vector<MaterialTextures> perMaterial;
    double generateMs = 0.0;
};

// What the enabled layers and requested outputs need, per material and for the frame.
struct FrameNeeds {
    std::vector<ShadingParams> shading; // per material, with the scene's layer switches applied
    std::array<bool, static_cast<int>(ELayer::Count)> layer{}; // enabled in at least one material
    GBufferLayout gbuffer;
};

struct CameraSetup {
    DMat4 view{1.0};       // world -> camera (right-handed, camera looks down -z)
    DMat4 proj{1.0};       // camera -> clip (OpenGL, z_ndc in [-1, 1])
    DMat4 viewProj{1.0};   // world -> clip
    Mat4 invViewProjF{1.0f}; // float inverse used for the spec's position reconstruction
    Vec3 eye{0.0f};
    Vec3 forward{0.0f, 0.0f, -1.0f};
    int width = 0, height = 0;
};

struct StageTimes {
    double load = 0.0, textures = 0.0, setup = 0.0, binning = 0.0, raster = 0.0, gbuffer = 0.0,
           lighting = 0.0, post = 0.0, output = 0.0, total = 0.0; // milliseconds
};

struct RenderStats {
    raster::RasterStats raster;
    StageTimes ms;
    std::uint64_t pixelsShaded = 0;     // covered pixels through the lighting pass
    std::uint64_t tilesShaded = 0;      // tiles with coverage (others skipped)
    std::uint64_t lightEvaluations = 0; // (pixel, light) pairs shaded
    std::uint64_t lightsSkipped = 0;    // (pixel, light) pairs skipped: out of range / zero
    std::uint64_t badNormals = 0;       // zero/NaN G-buffer normals replaced by +Y (spec 3)
    std::size_t gbufferBytes = 0;
    std::size_t layerBufferBytes = 0;
    std::size_t textureBytes = 0;
    int texturesGenerated = 0;
    int threads = 0;
};

// Accumulation buffers: beauty (RGBA, A = coverage) and one RGB plane per enabled layer.
struct LayerBuffers {
    int width = 0, height = 0;
    Buffer<float> beauty; // 4 per pixel
    std::array<Buffer<float>, static_cast<int>(ELayer::Count)> layer; // 3 per pixel or empty
};

struct Frame {
    GBuffer gbuffer;
    LayerBuffers layers;
    Buffer<float> display;       // 3 per pixel, post-processed, before the sRGB OETF
    Buffer<std::uint8_t> srgb8;  // 3 per pixel, the PNG
    CameraSetup camera;
    RenderStats stats;
};

struct RenderOptions {
    int threads = 0;        // 0 = all cores (applied by render(); renderPrepared leaves it to the caller)
    // Called from worker threads with the fraction of tiles done (resolve + lighting); must be
    // thread-safe. Null: no progress reports.
    std::function<void(double)> progress;
    ComposeProbe* composeProbe = nullptr; // records one pixel's Compose steps (sandref probe)
};

[[nodiscard]] Geometry prepareGeometry(const Scene& scene);
[[nodiscard]] FrameNeeds analyseNeeds(const Scene& scene);
[[nodiscard]] TextureSet prepareTextures(const Scene& scene, const FrameNeeds& needs);
[[nodiscard]] CameraSetup makeCameraSetup(const Camera& camera, int width, int height);

// Clip-space positions of every vertex (computed in double, rounded to float once).
[[nodiscard]] std::vector<Vec4> transformVertices(const Geometry& geo, const CameraSetup& cam);

// Fills the G-buffer inside `rect` from the visibility buffer (geometry-pass "fragment shader":
// attributes, quad derivatives, texture lookups, shading normal).
struct ResolveContext {
    const Scene* scene = nullptr;
    const Geometry* geometry = nullptr;
    const TextureSet* textures = nullptr;
    const FrameNeeds* needs = nullptr;
    const raster::RasterResult* raster = nullptr;
    Derivatives derivatives = Derivatives::Coarse;
};
void resolveTile(const ResolveContext& ctx, const Rect& rect, GBuffer& gb);

// Lighting pass over covered pixels of the tiles marked in `tileHasCoverage` (row-major tiles of
// tileSize); fills `out` (allocated by the caller through allocateLayerBuffers, which sets the
// beauty plane to the background with alpha 0 and the layer planes to 0).
void allocateLayerBuffers(LayerBuffers& out, int width, int height, const FrameNeeds& needs,
                          bool wantLayerPlanes, const Vec3& background);
void lightingPass(const Scene& scene, const FrameNeeds& needs, const CameraSetup& cam,
                  const GBuffer& gb, int tileSize, const std::vector<std::uint8_t>& tileHasCoverage,
                  LayerBuffers& out, RenderStats& stats);

// Everything before the G-buffer resolve: geometry, textures, camera, visibility.
struct PreparedFrame {
    Geometry geometry;
    FrameNeeds needs;
    TextureSet textures;
    CameraSetup camera;
    raster::RasterResult raster;
    std::vector<std::uint8_t> tileHasCoverage; // row-major tiles of render.tileSize
    [[nodiscard]] ResolveContext resolveContext(const Scene& scene) const noexcept {
        return ResolveContext{&scene, &geometry, &textures, &needs, &raster,
                              scene.render.derivatives};
    }
};

// Runs the stages up to and including rasterization; fills the matching fields of `stats`.
// `recycle` (optional) donates the buffers of an earlier frame of the same size, so repeated
// renders (benchmarks, interactive use) do not pay first-touch page faults again.
[[nodiscard]] PreparedFrame prepareFrame(const Scene& scene, RenderStats& stats,
                                         PreparedFrame&& recycle = {});

[[nodiscard]] Frame render(const Scene& scene, const RenderOptions& options = {});
// The stages after prepareFrame (G-buffer resolve, lighting, post); render() is
// prepareFrame + renderPrepared. `recycle` donates an earlier frame's buffers.
[[nodiscard]] Frame renderPrepared(const Scene& scene, const PreparedFrame& pf,
                                   const RenderOptions& options, RenderStats stats,
                                   Frame&& recycle = {});

} // namespace sandref
