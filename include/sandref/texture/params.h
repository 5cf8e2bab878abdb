// Sampler settings and the parameters of the procedural maps (spec §9).
// Defaults are the member initialisers; each field's key, range and description are in the
// scene loader's parameter table (src/scene/schema.h; docs/scene-format.md, section 4).
#pragma once

#include <cstdint>
#include <string>

namespace sandref {

// The ranges of the procedural maps' parameters, defined once: the generators
// (texture/procedural.h) refuse values outside them and the scene loader's parameter table
// reads the same constants. Bounds are closed; a float parameter is compared with the bound
// rounded to float, so every value the loader accepts is accepted by the generator.
struct MapParamRange {
    double lo, hi;
};
inline constexpr MapParamRange kGlitterSigmaRange{0.02, 1.0};    // RMS slope per axis
inline constexpr MapParamRange kSparkleDensityRange{0.0, 0.05};  // centres per texel
inline constexpr MapParamRange kSparkleRadiusRange{0.0, 4.0};    // texels
inline constexpr MapParamRange kDetailAmplitudeRange{0.0, 16.0}; // slope scale

enum class Wrap : std::uint8_t { Repeat, ClampToEdge, MirroredRepeat };

// Nearest and Bilinear sample level 0 only (no mipmaps); Trilinear uses the mip chain with
// LOD from the quad derivatives; NearestLod0 is the texel-exact mode of spec §9.4.
enum class Filter : std::uint8_t { Nearest, Bilinear, Trilinear, NearestLod0 };

enum class ColorSpace : std::uint8_t { Linear, SRGB };

struct SamplerDesc {
    Wrap wrapU = Wrap::Repeat;
    Wrap wrapV = Wrap::Repeat;
    Filter filter = Filter::Trilinear;
    int maxAniso = 16;    // 1 disables anisotropic filtering
    float lodBias = 0.0f; // added to lambda before clamping
    // Optional GPU-like quantisation (raster spec §4.7/§4.8): bilinear weights rounded to
    // subTexelBits fraction bits and the trilinear level fraction to mipFractionBits bits;
    // 0 (default) = unquantised float.
    int subTexelBits = 0;
    int mipFractionBits = 0;
};

// Glitter normal map, spec §9.1 and 9.3 (independently generated "sharp" mips).
struct GlitterMapParams {
    int size = 1024; // W_g
    std::uint32_t seed = 0x6C17;
    float tile = 2.0f;     // metres per texture repeat
    float sigma = 0.25f;   // RMS slope per axis
    bool sharpMips = true; // false: box-filtered mips (for comparison)
    bool operator==(const GlitterMapParams&) const = default;
};

// Sparkle map, spec §9.2 (box-filtered mips).
struct SparkleMapParams {
    int size = 512; // W_s
    std::uint32_t seed = 0x5A17;
    float tile = 4.0f;      // metres
    float density = 0.003f; // rho
    float radius = 0.0f;    // r in texels
    bool operator==(const SparkleMapParams&) const = default;
};

// Detail normal map generated from a height function (spec §8.3): "wavy" (wind ripples) or
// "small" (fine detail). Box-filtered mips.
enum class DetailKind : std::uint8_t { Wavy, Small };

struct DetailMapParams {
    DetailKind kind = DetailKind::Wavy;
    int size = 512; // texels
    std::uint32_t seed = 0xD371;
    float tile = 8.0f;      // metres
    float amplitude = 1.0f; // slope scale of the height function
    bool operator==(const DetailMapParams&) const = default;
};

} // namespace sandref
