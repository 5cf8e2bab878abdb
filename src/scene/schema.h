// The scene parameter table: every key of the scene file, with its type, default, range and a
// one-line description, defined once (docs/scene-format.md, section 4, is generated from it).
//
// Each section is a function templated on a visitor. The visitor's calls name the key, the
// struct field (whose default member initialiser is the default), the range and the
// description; three visitors walk the same functions:
//   * ObjectReader (object_reader.h) reads and validates a scene file and writes the resolved
//     JSON; the keys an object allows are the ones its function asks for;
//   * KeyCollector (object_reader.h) lists those keys, for the unknown-key check;
//   * ParamLister (schema.cpp) lists the parameters for `sandref params` and the tables of
//     docs/scene-format.md, visiting default-constructed structs, so context-dependent
//     defaults (a glint lobe is not an ocean lobe) come out right.
// Keys that need more than one typed value (the output list, the light type, material
// references, obj vs heightField) are `custom` entries or `rule`s: custom code, with the
// text the tables show for them given here. Rules run, in the reader only, at their place in
// the order, so errors come in the order the keys are listed.
#pragma once

#include <cstddef>
#include <numbers>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "object_reader.h"
#include "sandref/scene/scene.h"
#include "sandref/shading/common.h"
#include "value_readers.h"

namespace sandref::detail {

// ----------------------------------------------------------------------------------------
// Limits. Their descriptions for the docs are the limits list of schema.cpp.

inline constexpr int kMaxImageSide = 16384;            // largest render width / height
inline constexpr int kMaxSamplesPerPixel = 1024;       // render.samplesPerPixel
inline constexpr int kMaxMapSize = 8192;               // largest procedural map side
inline constexpr int kMaxHeightFieldRes = 4096;        // cells per axis
inline constexpr double kMaxHeightFieldVerts = 16.8e6; // keeps vertex indices and memory sane
inline constexpr double kParallelSinTol = 1e-6;        // |sin| below which up counts as parallel
inline constexpr std::size_t kMaxMaterials = 0xFFFF;   // G-buffer ids are 16-bit; 0xFFFF = none

// A procedural map parameter's range (texture/params.h) as the loader's closed Range.
constexpr Range mapRange(const MapParamRange& r) noexcept {
    return Range{r.lo, r.hi};
}

// ----------------------------------------------------------------------------------------
// Enumerations as spelled in the file. Tables, one row per value: their rows look alike by
// design (a duplicate-code scan lists them as pairs).

inline const EnumTable<Wrap> kWraps{{"repeat", Wrap::Repeat},
                                    {"clampToEdge", Wrap::ClampToEdge},
                                    {"mirroredRepeat", Wrap::MirroredRepeat}};
inline const EnumTable<Filter> kFilters{{"nearest", Filter::Nearest},
                                        {"bilinear", Filter::Bilinear},
                                        {"trilinear", Filter::Trilinear},
                                        {"nearestLod0", Filter::NearestLod0}};
inline const EnumTable<ColorSpace> kColorSpaces{{"srgb", ColorSpace::SRGB},
                                                {"linear", ColorSpace::Linear}};
inline const EnumTable<Mapping> kMappings{{"worldXZ", Mapping::WorldXZ},
                                          {"meshUV", Mapping::MeshUV}};
inline const EnumTable<DiffuseModel> kDiffuseModels{
    {"contrast", DiffuseModel::Contrast},
    {"lambert", DiffuseModel::Lambert},
    {"orenNayar", DiffuseModel::OrenNayar},
    {"orenNayarContrast", DiffuseModel::OrenNayarContrast}};
inline const EnumTable<LightType> kLightTypes{{"directional", LightType::Directional},
                                              {"point", LightType::Point}};
inline const EnumTable<Falloff> kFalloffs{{"inverseSquare", Falloff::InverseSquare},
                                          {"none", Falloff::None}};
inline const EnumTable<Derivatives> kDerivatives{{"coarse", Derivatives::Coarse},
                                                 {"fine", Derivatives::Fine}};
inline const EnumTable<InterpolationMode> kInterpolations{
    {"snapped", InterpolationMode::Snapped}, {"unsnapped", InterpolationMode::Unsnapped}};
inline const EnumTable<ExrCompression> kExrCompressions{{"zip", ExrCompression::Zip},
                                                        {"zips", ExrCompression::Zips},
                                                        {"piz", ExrCompression::Piz},
                                                        {"none", ExrCompression::None},
                                                        {"rle", ExrCompression::Rle}};
inline const EnumTable<PixelFilterType> kPixelFilters{{"box", PixelFilterType::Box},
                                                      {"gaussian", PixelFilterType::Gaussian}};
inline const EnumTable<Precision> kPrecisions{{"float", Precision::Float},
                                              {"double", Precision::Double}};
inline const EnumTable<FillRuleMode> kFillRules{{"topLeft", FillRuleMode::TopLeft},
                                                {"bottomLeft", FillRuleMode::BottomLeft}};
inline const EnumTable<Sampling> kSamplings{
    {"perMap", Sampling::PerMap},       {"nearestLod0", Sampling::NearestLod0},
    {"trilinear", Sampling::Trilinear}, {"aniso2", Sampling::Aniso2},
    {"aniso4", Sampling::Aniso4},       {"aniso8", Sampling::Aniso8},
    {"aniso16", Sampling::Aniso16}};
inline const EnumTable<Output> kOutputs{{"beauty", Output::Beauty},
                                        {"depth", Output::Depth},
                                        {"normal", Output::Normal},
                                        {"albedo", Output::Albedo},
                                        {"roughness", Output::Roughness},
                                        {"metalness", Output::Metalness},
                                        {"uv", Output::UV},
                                        {"layers", Output::Layers},
                                        {"shadingNormal", Output::ShadingNormal},
                                        {"windowDepth", Output::WindowDepth},
                                        {"position", Output::Position},
                                        {"material", Output::Material},
                                        {"sparkleValue", Output::SparkleValue},
                                        {"sandMask", Output::SandMask},
                                        {"compose", Output::Compose}};

// ----------------------------------------------------------------------------------------
// Keys read by custom code (scene_loader.cpp).

void readFormat(ObjectReader& o);
void readVersion(ObjectReader& o, Scene& s);
void readOutputs(ObjectReader& o, RenderSettings& r);
void readDebugViews(ObjectReader& o, RenderSettings& r);
void readLights(ObjectReader& o, Scene& s);
void readMaterials(ObjectReader& o, Scene& s);
void readMeshes(ObjectReader& o, Scene& s);

// Material names -> index, and the names in file order (for suggestions).
struct MaterialIndex {
    std::unordered_map<std::string_view, int> byName;
    std::vector<std::string_view> names;
};
void readMaterialName(ObjectReader& o, const MaterialIndex& materials, MeshDesc& m);

// "all", or the names of the outputs that are on.
inline std::string outputsText(const RenderSettings& r) {
    std::string names;
    bool all = true;
    for (const auto& [name, e] : kOutputs) {
        if (r.outputs[static_cast<int>(e)]) {
            names += (names.empty() ? "" : ", ") + std::string(name);
        } else {
            all = false;
        }
    }
    return all ? "all" : names;
}

// ----------------------------------------------------------------------------------------
// Sections.

template <typename V>
void visitSampler(V& v, SamplerDesc& s) {
    v.enumeration("wrapU", s.wrapU, kWraps, "addressing outside [0, 1] along u");
    v.enumeration("wrapV", s.wrapV, kWraps, "addressing outside [0, 1] along v");
    v.enumeration("filter", s.filter, kFilters,
                  "nearest and bilinear read level 0 only; nearestLod0 is the texel-exact mode");
    v.integer("maxAniso", s.maxAniso, 1, 16, "largest anisotropy ratio; 1 = off");
    // Beyond +-16 every mip chain is clamped anyway.
    v.number("lodBias", s.lodBias, Range{-16.0, 16.0}, "added to the level of detail");
    // GPU-like weight quantisation; 16 bits is already finer than any GPU (8 typical).
    v.integer("subTexelBits", s.subTexelBits, 0, 16,
              "fraction bits of the bilinear weights; 0 = unquantised float");
    v.integer("mipFractionBits", s.mipFractionBits, 0, 16,
              "fraction bits of the trilinear level fraction; 0 = unquantised float");
}

// An image file; maps of data (normals, sparkle) are read without the sampler of their own.
template <typename V>
void visitTextureFile(V& v, TextureFile& t, bool withSampler) {
    v.file("path", t.path, Need::Required, "image file (PNG, EXR, TIFF)");
    v.enumeration("colorSpace", t.colorSpace, kColorSpaces, "how the file's values are encoded");
    if (withSampler) {
        v.object(
            "sampler", [&](auto& c) { visitSampler(c, t.sampler); }, Table{"sampler"});
    }
}

// A normal or sparkle map read from a file instead of being generated: linear unless stated.
template <typename V>
void visitMapFile(V& v, std::string_view key, std::optional<TextureFile>& f, std::string_view doc) {
    TextureFile initial;
    initial.colorSpace = ColorSpace::Linear;
    v.optional(key, f, initial, doc,
               [&](auto& c, TextureFile& t) { visitTextureFile(c, t, false); });
}

template <typename V>
void visitCompose(V& v, ComposeParams& p) {
    v.boolean("enabled", p.enabled, "false: the Copy pass (clamp and sRGB encode) instead");
    v.number("exposure", p.exposure, Range{0.0, 64.0, true, false}, "Ex, exposure scale");
    v.number("contrast", p.contrast, Range{0.0, 4.0}, "K, contrast");
    v.number("hueShift", p.hueShift, Range{-1.0, 1.0},
             "delta h, hue rotation in turns of the colour circle");
    v.number("saturation", p.saturation, Range{0.0, 4.0}, "Sat, saturation scale");
    v.color("filter", p.filter, "F, colour filter");
    v.object("bloom", [&](auto& b) {
        b.boolean("enabled", p.bloom.enabled, "bloom on or off");
        b.number("threshold", p.bloom.threshold, kNonNegative,
                 "linear radiance above which light blooms");
        b.number("strength", p.bloom.strength, Range{0.0, 10.0}, "weight of the bloom");
        b.number("radius", p.bloom.radius, Range{0.0, 256.0, true, false},
                 "Gaussian sigma in pixels of the output");
    });
}

template <typename V>
void visitRender(V& v, RenderSettings& r) {
    v.integer("width", r.width, 1, kMaxImageSide, "image width in pixels");
    v.integer("height", r.height, 1, kMaxImageSide, "image height in pixels");
    v.integer("tileSize", r.tileSize, 8, 256, "side of a render tile in pixels");
    v.object("layers", [&](auto& l) {
        const auto layer = [&](Layer e) -> bool& { return r.layers[static_cast<int>(e)]; };
        l.boolean("diffuse", layer(Layer::Diffuse), "false: the diffuse layer is left out");
        l.boolean("ocean", layer(Layer::Ocean), "false: the ocean layer is left out");
        l.boolean("glint", layer(Layer::Glint), "false: the glint layer is left out");
        l.boolean("sparkle", layer(Layer::Sparkle), "false: the sparkle layer is left out");
        l.boolean("rim", layer(Layer::Rim), "false: the rim layer is left out");
    });
    v.custom(Spec{"outputs", "array of names", outputsText(r), enumList(kOutputs),
                  "EXR channel groups written; each at most once, unlisted ones are off"},
             [&](ObjectReader& o) { readOutputs(o, r); });
    v.custom(Spec{"debugViews", "array of names", "[]", debugViewNameList(),
                  "false-colour PNGs written beside the outputs, each at most once "
                  "(docs/debug-views.md)"},
             [&](ObjectReader& o) { readDebugViews(o, r); });
    v.enumeration("derivatives", r.derivatives, kDerivatives,
                  "screen-space derivatives of the 2x2 quads");
    v.enumeration("interpolation", r.interpolation, kInterpolations,
                  "vertex positions of the attribute barycentrics (coverage always snapped)");
    v.enumeration("fillRule", r.fillRule, kFillRules,
                  "owner of samples on a shared edge, in y-down image space");
    v.enumeration("sampling", r.sampling, kSamplings,
                  "every map's filter, maxAniso and lodBias at once; perMap: each map's sampler");
    v.enumeration("exrCompression", r.exrCompression, kExrCompressions,
                  "lossless EXR compression: run-length (fastest), PIZ wavelet (smallest), ZIP of "
                  "16-row blocks, ZIP per row, none");
    v.color("background", r.background, "linear radiance where nothing is drawn");
    v.powerOfTwo("samplesPerPixel", r.samplesPerPixel, kMaxSamplesPerPixel,
                 "samples per pixel; 1: the pixel centre (docs/sampling.md)");
    v.object("pixelFilter", [&](auto& f) {
        f.enumeration("type", r.pixelFilter.type, kPixelFilters,
                      "weights of a pixel's samples: box over the pixel, or truncated Gaussian");
        f.number("radius", r.pixelFilter.radius, Range{0.5, 4.0},
                 "Gaussian support half-width in pixels; sigma = radius / 2");
    });
    v.enumeration("precision", r.precision, kPrecisions,
                  "arithmetic of resolve, sampler, lighting and post; double: stored texels and "
                  "vertices stay float (docs/accuracy.md)");
    v.object("compose", [&](auto& c) { visitCompose(c, r.compose); });
}

template <typename V>
void visitCamera(V& v, Camera& c) {
    v.vector("eye", c.eye, "camera position");
    v.vector("target", c.target, "point looked at; must differ from eye");
    v.vector("up", c.up, "up direction; non-zero, not parallel to target - eye");
    v.number("fovYDeg", c.fovYDeg, Range{0.0, 180.0, true, true},
             "vertical field of view in degrees");
    v.number("near", c.near, kPositive, "near clip distance");
    v.number("far", c.far, kPositive, "far clip distance; greater than near");
    v.rule([&](ObjectReader& o) {
        if (!(c.far > c.near)) {
            o.fail("far", "must be greater than near (" + formatNumber(c.near) + ")");
        }
        const DVec3 view = c.target - c.eye;
        if (glm::length(view) == 0.0) {
            o.fail("target", "must differ from eye");
        }
        if (glm::length(c.up) == 0.0) {
            o.fail("up", "must not be zero");
        }
        if (glm::length(glm::cross(glm::normalize(c.up), glm::normalize(view))) < kParallelSinTol) {
            o.fail("up", "must not be parallel to the view direction");
        }
    });
}

template <typename V>
void visitDirectionalLight(V& v, Light& l) {
    v.custom(Spec{"type", "string", "required", "directional", "the kind of light"},
             [](ObjectReader& o) { o.out("type") = "directional"; });
    v.direction("direction", l.direction,
                "towards the light (default: 25 degrees up, towards -z); normalised in double");
    v.color("color", l.color, "C_L, linear colour");
    v.number("intensity", l.intensity, Range{0.0, 100.0}, "I_L, irradiance scale");
}

template <typename V>
void visitPointLight(V& v, Light& l) {
    v.custom(Spec{"type", "string", "required", "point", "the kind of light"},
             [](ObjectReader& o) { o.out("type") = "point"; });
    v.vector("position", l.position, "position of the light");
    v.color("color", l.color, "C_L, linear colour");
    // W/sr; 1e6 is far beyond any sane scene.
    v.number("intensity", l.intensity, Range{0.0, 1e6}, "radiant intensity in W/sr");
    v.enumeration("falloff", l.falloff, kFalloffs, "distance attenuation (section 1)");
    v.number("range", l.range, kNonNegative, "metres; no light beyond it; 0 = unlimited");
}

// The Blinn-Phong / Phong lobes share their keys; ranges and defaults are the lobe's own.
template <typename V>
void visitLobe(V& v, std::string_view key, LobeParams& p, double maxExponent, double maxStrength) {
    v.object(key, [&](auto& o) {
        o.boolean("enabled", p.enabled, "false: the lobe contributes 0 and runs no code");
        o.number("exponent", p.exponent, Range{0.0, maxExponent}, "e, the lobe's exponent");
        o.number("strength", p.strength, Range{0.0, maxStrength}, "k, the lobe's weight");
        o.color("color", p.color, "C, the lobe's linear colour");
    });
}

template <typename V>
void visitDetailMap(V& v, std::string_view key, DetailMapParams& p) {
    v.object(key, [&](auto& o) {
        o.powerOfTwo("size", p.size, kMaxMapSize, "texels per side");
        o.seed("seed", p.seed, "seed of the generated map");
        o.number("tile", p.tile, kPositive, "metres per texture repeat");
        o.number("amplitude", p.amplitude, mapRange(kDetailAmplitudeRange),
                 "slope scale of the height function");
    });
}

template <typename V>
void visitMaterial(V& v, Material& m) {
    v.rule([](ObjectReader& o) {
        if (o.has("albedo") && o.has("albedoLinear")) {
            o.fail("albedoLinear", "give either 'albedo' (sRGB) or 'albedoLinear', not both");
        }
    });
    v.srgbColor("albedo", m.albedo, kUnit,
                "base colour, sRGB-encoded (decoded as in section 1); not with albedoLinear");
    v.color("albedoLinear", m.albedo, kUnit, "base colour, linear; used without a texture");
    v.optional("albedoTexture", m.albedoTexture, TextureFile{}, "base colour image",
               [&](auto& c, TextureFile& t) { visitTextureFile(c, t, true); });
    v.number("roughness", m.roughness, kUnit, "scales sigmaMax in the Oren-Nayar models");
    v.number("metalness", m.metalness, kUnit, "stored and written out; unused by the sand layers");
    v.boolean("twoSided", m.twoSided, "shade back faces too");
    ShadingParams& s = m.shading;
    v.boolean("sand", s.sand, "sand mask M; false: plain Lambert");
    v.enumeration("mapping", m.mapping, kMappings,
                  "procedural maps addressed by world XZ or by the mesh's uvs");
    v.number("uvScale", m.uvScale, kPositive, "metres per uv unit for meshUV");
    v.object("diffuse", [&](auto& d) {
        d.boolean("enabled", s.diffuse.enabled, "false: the layer contributes 0 and runs no code");
        d.enumeration("model", s.diffuse.model, kDiffuseModels, "diffuse model");
        d.number("ys", s.diffuse.ys, kUnit, "scale of N.y in the contrast model");
        d.number("gain", s.diffuse.gain, Range{0.0, 16.0}, "g, gain of the contrast model");
        d.number("sigmaMax", s.diffuse.sigmaMax, Range{0.0, std::numbers::pi / 2.0},
                 "Oren-Nayar slope deviation at roughness 1, radians (pi/2 at most)");
    });
    visitLobe(v, "glint", s.glint, kMaxLobeExponent<double>, 100.0);
    v.object("rim", [&](auto& r) {
        r.boolean("enabled", s.rim.enabled, "false: the layer contributes 0 and runs no code");
        r.number("power", s.rim.power, Range{0.0, 64.0}, "p_rim, rim exponent");
        r.number("strength", s.rim.strength, Range{0.0, 10.0}, "k_rim, rim weight");
        r.color("color", s.rim.color, "C_rim, linear colour");
    });
    visitLobe(v, "ocean", s.ocean, 1024.0, 10.0);
    visitLobe(v, "sparkle", s.sparkle, 4096.0, 100.0);
    v.boolean("maskSpecByNdotL", s.maskSpecByNdotL,
              "ocean, glint and sparkle of a light only where N.L > 0");
    v.object("glitter", [&](auto& g) {
        g.boolean("enabled", m.glitter.enabled,
                  "glitter normal perturbation (part of the glint layer: off with it)");
        g.number("strength", m.glitter.strength, kUnit, "k_g, weight of the perturbation");
        g.powerOfTwo("size", m.glitter.map.size, kMaxMapSize, "W_g, texels per side");
        g.seed("seed", m.glitter.map.seed, "seed of the generated map");
        g.number("tile", m.glitter.map.tile, kPositive, "metres per texture repeat");
        g.number("sigma", m.glitter.map.sigma, mapRange(kGlitterSigmaRange), "RMS slope per axis");
        g.boolean("sharpMips", m.glitter.map.sharpMips,
                  "independently generated mips; false: box-filtered");
        visitMapFile(g, "file", m.glitter.file,
                     "a normal-map image instead of the generated map; tile and sampler apply");
        g.object(
            "sampler", [&](auto& c) { visitSampler(c, m.glitter.sampler); }, Table{"sampler"});
    });
    v.object("sparkleMap", [&](auto& p) {
        p.powerOfTwo("size", m.sparkleMap.map.size, kMaxMapSize, "W_s, texels per side");
        p.seed("seed", m.sparkleMap.map.seed, "seed of the generated map");
        p.number("tile", m.sparkleMap.map.tile, kPositive, "metres per texture repeat");
        p.number("density", m.sparkleMap.map.density, mapRange(kSparkleDensityRange),
                 "rho, probability that a texel is a sparkle centre");
        p.number("radius", m.sparkleMap.map.radius, mapRange(kSparkleRadiusRange),
                 "r, sparkle radius in texels");
        visitMapFile(p, "file", m.sparkleMap.file,
                     "an image whose red channel is the sparkle value, not the generated map");
        p.object(
            "sampler", [&](auto& c) { visitSampler(c, m.sparkleMap.sampler); }, Table{"sampler"});
    });
    v.object("detail", [&](auto& d) {
        d.boolean("enabled", m.detail.enabled, "detail normal maps on or off");
        d.number("strength", m.detail.strength, kUnit, "k_d, weight of the detail normals");
        d.number("steepnessPower", m.detail.steepnessPower, Range{0.1, 16.0},
                 "p_s, steepness power of the small / wavy blend");
        visitDetailMap(d, "wavy", m.detail.wavy);
        visitDetailMap(d, "small", m.detail.small);
        visitMapFile(d, "wavyFile", m.detail.wavyFile,
                     "a normal-map image instead of the wavy map; wavy.tile applies");
        visitMapFile(d, "smallFile", m.detail.smallFile,
                     "a normal-map image instead of the small map; small.tile applies");
        d.object(
            "sampler", [&](auto& c) { visitSampler(c, m.detail.sampler); }, Table{"sampler"});
    });
}

template <typename V>
void visitHeightField(V& v, HeightFieldDesc& h) {
    // 1000 km keeps float positions usable.
    v.number("sizeX", h.sizeX, Range{0.0, 1e6, true, false},
             "extent along x, metres, centred on the local origin");
    v.number("sizeZ", h.sizeZ, Range{0.0, 1e6, true, false},
             "extent along z, metres, centred on the local origin");
    v.integer("resX", h.resX, 1, kMaxHeightFieldRes, "cells along x");
    v.integer("resZ", h.resZ, 1, kMaxHeightFieldRes,
              "cells along z; (resX+1)*(resZ+1) <= kMaxHeightFieldVerts");
    v.rule([&](ObjectReader& o) {
        const double verts = (h.resX + 1.0) * (h.resZ + 1.0);
        if (verts > kMaxHeightFieldVerts) {
            o.ctx().fail(o.path(), "too many vertices (" + formatNumber(verts) + " > " +
                                       formatNumber(kMaxHeightFieldVerts / 1e6) + " million)");
        }
    });
    v.seed("seed", h.seed, "seed of the dunes");
    v.number("duneHeight", h.duneHeight, Range{0.0, 1000.0}, "crest height scale, metres");
    // 10 cm .. 100 km keeps the noise lattice coordinates far inside integer range.
    v.number("duneWavelength", h.duneWavelength, Range{0.1, 1e5}, "typical crest spacing, metres");
    v.vector("wind", h.wind,
             "prevailing wind (x, z); non-zero; crests run across it, slip faces downwind");
    v.rule([&](ObjectReader& o) {
        if (glm::length(h.wind) == 0.0) {
            o.fail("wind", "must be a non-zero vector");
        }
    });
    // Metres; larger is no longer a ripple.
    v.number("ripple", h.ripple, Range{0.0, 10.0},
             "amplitude of geometric ripples 1.5 m apart along the wind, metres (needs cells "
             "well under 0.4 m)");
}

template <typename V>
void visitTransform(V& v, Transform& t) {
    v.vector("translate", t.translate, "translation");
    v.vector("rotateDeg", t.rotateDeg, "degrees about fixed X, then Y, then Z");
    v.vector("scale", t.scale, "scale per axis; no component 0 (a mirror is allowed)");
    v.rule([&](ObjectReader& o) {
        for (int i = 0; i < 3; ++i) {
            if (t.scale[i] == 0.0) {
                o.ctx().fail(joinIndex(o.at("scale"), static_cast<std::size_t>(i)),
                             "must not be zero");
            }
        }
    });
}

// `materials` is null where no scene is read (the lister).
template <typename V>
void visitMesh(V& v, MeshDesc& m, const MaterialIndex* materials) {
    v.string("name", m.name, "label only");
    v.rule([](ObjectReader& o) {
        const int given =
            (o.has("obj") ? 1 : 0) + (o.has("gltf") ? 1 : 0) + (o.has("heightField") ? 1 : 0);
        if (given > 1) {
            o.fail(o.has("heightField") ? "heightField" : "gltf",
                   "give exactly one of 'obj', 'gltf' and 'heightField'");
        }
        if (given == 0) {
            o.ctx().fail(o.path(), "missing required key 'obj', 'gltf' or 'heightField'");
        }
    });
    v.file("obj", m.objPath, Need::Optional, "OBJ file; exactly one of obj, gltf and heightField");
    v.file("gltf", m.gltfPath, Need::Optional,
           "glTF 2.0 file (.gltf or .glb, docs/export.md); exactly one of obj, gltf and "
           "heightField");
    v.objectIfGiven(
        "heightField", "procedural dunes; exactly one of obj, gltf and heightField",
        [&](auto& h) { visitHeightField(h, m.heightField); }, Table{"heightField"});
    v.rule([&](ObjectReader& o) {
        m.kind = o.has("obj")    ? MeshKind::Obj
                 : o.has("gltf") ? MeshKind::Gltf
                                 : MeshKind::HeightField;
    });
    v.object("transform", [&](auto& t) { visitTransform(t, m.transform); });
    v.custom(Spec{"material", "string", "required", "a key of materials", "the mesh's material"},
             [&](ObjectReader& o) { readMaterialName(o, *materials, m); });
}

template <typename V>
void visitScene(V& v, Scene& s) {
    v.custom(Spec{"format", "string", "required", "\"sandref-scene\"", "the file format"},
             [](ObjectReader& o) { readFormat(o); });
    v.custom(Spec{"version", "integer", "required", "1", "version of the format"},
             [&](ObjectReader& o) { readVersion(o, s); });
    v.object(
        "render", [&](auto& r) { visitRender(r, s.render); }, Table{"render"});
    v.object(
        "camera", [&](auto& c) { visitCamera(c, s.camera); }, Table{"camera"});
    v.color("ambient", s.ambient, "ambient light, linear");
    v.custom(Spec{"lights", "array of lights", "one directional light", "",
                  "absent: one default directional light (the sun); []: no lights"},
             [&](ObjectReader& o) { readLights(o, s); });
    v.custom(Spec{"materials", "object of materials", "{}",
                  "at most " + std::to_string(kMaxMaterials) + "; names non-empty, without . [ ]",
                  "keyed by name; file order = material index"},
             [&](ObjectReader& o) { readMaterials(o, s); });
    v.custom(Spec{"meshes", "array of meshes", "required", "may be empty", "what is drawn"},
             [&](ObjectReader& o) { readMeshes(o, s); });
}

} // namespace sandref::detail
