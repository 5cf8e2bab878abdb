// Tile reuse in a supersampled frame (docs/sampling.md, "Tiles that do not change"): a tile
// whose first view gave every pixel the same lighting inputs, and whose shading reads neither
// the position nor the view vector, has the same values in every later view with those inputs.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "sandref/passes/lighting.h"

namespace sandref::detail {

// A tile of a supersampled frame whose first view gave every pixel the same lighting inputs
// (material, M, N, albedo, roughness, sparkle, bit for bit) and whose shading reads neither the
// position nor the view vector there (directional lights only, and a material whose terms say
// MaterialTerms::readsViewOrPosition() is false). Every pixel then has the same values, kept
// here: a later view whose tile has the same inputs gets them without being shaded.
struct ConstantTile {
    static constexpr std::size_t kValues = 4 + 3 * static_cast<std::size_t>(Layer::Count);
    bool valid = false;
    std::uint16_t material = GBuffer::kNoMaterial;
    std::array<std::uint64_t, 9> inputs{}; // M, then the inputs' bits widened to double
    std::array<double, kValues> values{};  // beauty, then each layer's RGB
};

// Whether shading `key`'s material and mask under lf's lights reads P or V somewhere: the
// material's terms (MaterialTerms::readsViewOrPosition, the same at either precision), or a
// light that is not directional.
template <typename T>
[[nodiscard]] bool readsViewOrPosition(const LightingFrameT<T>& lf, const ConstantTile& key);

// Shades tile r of view `v` into `layers`, or reuses a constant tile's values (ConstantTile):
// `constant` (null: no reuse) is the tile's record of the first view, made when `firstView`.
// Returns whether the shading was reused.
template <typename T>
bool shadeOrReuse(const LightingFrameT<T>& lf, const GBufferViewT<T>& v, const Rect& r,
                  LayerBuffersT<T>& layers, LightingCounts& counts, const Vec3& background,
                  ConstantTile* constant, bool firstView);

} // namespace sandref::detail
