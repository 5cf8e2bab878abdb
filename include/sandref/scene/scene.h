// The in-memory scene: plain values produced by loadScene() (scene_loader.h) and consumed by
// the renderer. Units and conventions are those of core/types.h; docs/scene-format.md
// documents the JSON that maps onto these structs field by field.
// Defaults are the member initialisers; each field's key, range and description are in the
// scene loader's parameter table (src/scene/schema.h; docs/scene-format.md, section 4).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sandref/core/exr_compression.h"
#include "sandref/core/math.h"
#include "sandref/core/types.h"
#include "sandref/scene/debug_views.h"
#include "sandref/shading/compose_params.h"
#include "sandref/shading/lights.h" // Light
#include "sandref/shading/params.h"
#include "sandref/texture/params.h"

namespace sandref {

struct Camera {
    DVec3 eye{0.0, 2.0, 8.0};
    DVec3 target{0.0};
    DVec3 up{0.0, 1.0, 0.0};
    double fovYDeg = 45.0; // vertical field of view
    double near = 0.1;
    double far = 1000.0;
};

// A texture read from an image file (PNG/EXR/TIFF through OpenImageIO).
struct TextureFile {
    std::string path; // resolved against the scene file's folder
    ColorSpace colorSpace = ColorSpace::SRGB;
    SamplerDesc sampler;
};

// How a material's procedural maps are addressed: world XZ in metres (height fields) or the
// mesh's UVs scaled by uvScale metres per UV unit (OBJ meshes with texture coordinates).
enum class Mapping : std::uint8_t { WorldXZ, MeshUV };

struct DetailParams {
    bool enabled = false;
    float strength = 1.0f;       // k_d
    float steepnessPower = 1.0f; // p_s
    DetailMapParams wavy{DetailKind::Wavy, 512, 0xD371, 8.0f, 1.0f};
    DetailMapParams small{DetailKind::Small, 512, 0x5111, 1.0f, 1.0f};
    // Normal maps read from image files instead of being generated (linear by default);
    // the tile sizes above still apply. Only the path and colour space of these are used.
    std::optional<TextureFile> wavyFile, smallFile;
    SamplerDesc sampler;
};

struct GlitterParams {
    bool enabled = true;   // the glitter normal perturbation (feeds the glint layer)
    float strength = 1.0f; // k_g
    GlitterMapParams map;
    std::optional<TextureFile> file; // a normal map image instead of the generated map
    SamplerDesc sampler;
};

struct SparkleMapUse {
    SparkleMapParams map;
    std::optional<TextureFile> file; // a sparkle image (red channel) instead of the generated map
    // Spec §9.3: trilinear without anisotropy; its isolated texels would smear along the major
    // axis of an anisotropic footprint.
    SamplerDesc sampler{.filter = Filter::Trilinear, .maxAniso = 1};
};

struct Material {
    std::string name;
    Vec3 albedo{0.86f, 0.64f, 0.42f}; // linear RGB, used when there is no texture
    std::optional<TextureFile> albedoTexture;
    float roughness = 1.0f;
    float metalness = 0.0f; // stored, unused by the sand layers
    bool twoSided = false;
    Mapping mapping = Mapping::WorldXZ;
    float uvScale = 1.0f; // metres per UV unit for Mapping::MeshUV
    ShadingParams shading;
    GlitterParams glitter;
    SparkleMapUse sparkleMap;
    DetailParams detail;
};

// Procedural dune height field, centred on the mesh's local origin, in the XZ plane.
struct HeightFieldDesc {
    double sizeX = 200.0, sizeZ = 200.0; // metres
    int resX = 256, resZ = 256;          // grid cells (vertices = res + 1 per axis)
    std::uint32_t seed = 1;
    double duneHeight = 6.0;      // crest height scale, metres
    double duneWavelength = 40.0; // typical crest spacing, metres
    DVec2 wind{1.0, 0.3};         // prevailing wind direction (XZ), sets crest orientation
    double ripple = 0.0;          // optional small ripple amplitude in the geometry, metres
};

enum class MeshKind : std::uint8_t { Obj, HeightField, Gltf };

struct Transform {
    DVec3 translate{0.0};
    DVec3 rotateDeg{0.0}; // applied X, then Y, then Z (extrinsic), i.e. M = Rz * Ry * Rx
    DVec3 scale{1.0};
};

struct MeshDesc {
    std::string name; // optional label from the scene file (empty when not given)
    MeshKind kind = MeshKind::HeightField;
    std::string objPath;  // resolved
    std::string gltfPath; // resolved (.gltf or .glb)
    HeightFieldDesc heightField;
    Transform transform;
    int material = 0; // index into Scene::materials
};

enum class Derivatives : std::uint8_t { Coarse, Fine };

// Which vertex positions feed the attribute barycentrics (raster spec §4.4, spec §12.3):
// the snapped 24.8 positions coverage uses, or the unsnapped float window positions.
enum class InterpolationMode : std::uint8_t { Snapped, Unsnapped };
// Which edges own the samples exactly on them (raster spec §4.2), in y-down image space.
enum class FillRuleMode : std::uint8_t { TopLeft, BottomLeft };

// One switch for every map's sampler (docs/scene-format.md, "Sampling"): PerMap keeps each
// map's own sampler; the others set filter, maxAniso and lodBias of every map at once,
// following the per-map rules of spec §9.3 (the sparkle map never filters anisotropically).
// Wrap modes and the quantisation bits stay per map.
enum class Sampling : std::uint8_t {
    PerMap,
    NearestLod0,
    Trilinear,
    Aniso16,
    Aniso2,
    Aniso4,
    Aniso8
};
enum class MapRole : std::uint8_t { Glitter, Sparkle, Detail, Albedo };

// The sampler a map of `role` uses under `sampling`, given its own settings `perMap`:
//   perMap       perMap unchanged
//   nearestLod0  filter nearestLod0, maxAniso 1, lodBias 0 (every map)
//   trilinear    filter trilinear, maxAniso 1, lodBias 0 (every map)
//   aniso16      filter trilinear, lodBias 0; maxAniso 16 for glitter, detail and albedo,
//                1 for the sparkle map (spec §9.3)
//   aniso2/4/8   the same with maxAniso 2, 4 or 8 (for sweeps of the filter's cost)
[[nodiscard]] inline SamplerDesc effectiveSampler(Sampling sampling, MapRole role,
                                                  SamplerDesc perMap) noexcept {
    if (sampling == Sampling::PerMap) {
        return perMap;
    }
    perMap.lodBias = 0.0f;
    perMap.maxAniso = 1;
    perMap.filter = sampling == Sampling::NearestLod0 ? Filter::NearestLod0 : Filter::Trilinear;
    if (role != MapRole::Sparkle) {
        perMap.maxAniso = sampling == Sampling::Aniso16  ? 16
                          : sampling == Sampling::Aniso8 ? 8
                          : sampling == Sampling::Aniso4 ? 4
                          : sampling == Sampling::Aniso2 ? 2
                                                         : 1;
    }
    return perMap;
}

// Output channel groups (EXR). Beauty = R,G,B,A.
enum class Output : std::uint8_t {
    Beauty,
    Depth,
    Normal,
    Albedo,
    Roughness,
    Metalness,
    UV,
    Layers,
    ShadingNormal,
    WindowDepth,  // windowDepth: GL window depth d, 1 where nothing is drawn
    Position,     // P.X/Y/Z: the world position the lighting pass used
    Material,     // materialId: material index (scene order), -1 where nothing is drawn
    SparkleValue, // sparkleValue: the sampled sparkle value P (G2.b)
    SandMask,     // sandMask: 1 sand/snow material, 0 other or nothing drawn
    Compose,      // compose.R/G/B: the display values after Compose (or Copy), before encode8
    Count
};

[[nodiscard]] constexpr std::array<bool, static_cast<int>(Output::Count)> allOutputs() noexcept {
    std::array<bool, static_cast<int>(Output::Count)> a{};
    for (bool& b : a) {
        b = true;
    }
    return a;
}

// How the samples of one pixel are weighted when render.samplesPerPixel > 1 (docs/sampling.md):
// a box over the pixel, or a truncated Gaussian of the given radius (pixels) around its centre.
enum class PixelFilterType : std::uint8_t { Box, Gaussian };
struct PixelFilter {
    PixelFilterType type = PixelFilterType::Box;
    double radius = 1.0; // Gaussian only: support half-width in pixels (sigma = radius / 2)
};

// The arithmetic of the resolve, sampler, lighting and post (docs/accuracy.md): float32, what a
// GPU computes (match), or double, to measure float's own error and for the truth preset.
enum class Precision : std::uint8_t { Float, Double };

struct RenderSettings {
    int width = 1280;
    int height = 720;
    int tileSize = 64;
    std::array<bool, static_cast<int>(Layer::Count)> layers{true, true, true, true, true};
    std::array<bool, static_cast<int>(Output::Count)> outputs = allOutputs();
    Derivatives derivatives = Derivatives::Coarse;
    InterpolationMode interpolation = InterpolationMode::Snapped;
    FillRuleMode fillRule = FillRuleMode::TopLeft;
    Sampling sampling = Sampling::PerMap;
    ExrCompression exrCompression = ExrCompression::Rle; // every choice is lossless
    Vec3 background{0.0f};                               // linear radiance where nothing is drawn
    int samplesPerPixel = 1; // a power of two; 1 = one sample at the pixel centre (match mode)
    PixelFilter pixelFilter;
    Precision precision = Precision::Float;
    ComposeParams compose;
    // False-colour PNGs written beside the outputs, in the order given (docs/debug-views.md);
    // empty: none, and nothing of them is computed or allocated.
    std::vector<DebugView> debugViews;
};

struct Scene {
    int version = 1;
    std::string file;         // the scene file as given
    std::string sha256;       // hex SHA-256 of the file's bytes
    std::string resolvedJson; // the whole scene after defaults and --set overrides, as JSON
    Camera camera;
    std::vector<Light> lights;
    Vec3 ambient{0.0f};
    std::vector<Material> materials;
    std::vector<MeshDesc> meshes;
    RenderSettings render;

    [[nodiscard]] bool layerEnabled(Layer l) const noexcept {
        return render.layers[static_cast<int>(l)];
    }
    [[nodiscard]] bool outputWanted(Output o) const noexcept {
        return render.outputs[static_cast<int>(o)];
    }
};

} // namespace sandref
