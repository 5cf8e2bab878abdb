// The debug views a frame can write beside its outputs (render.debugViews, `sandref render
// --debug-view NAME`; docs/debug-views.md): false-colour PNGs of one G-buffer channel or layer,
// of the level of detail and probe count a map's lookups chose, of the glitter texel each pixel
// reads, and of the lights each tile kept. Only the names and what each view reads are defined
// here (the scene loader validates them, FrameNeeds keeps the planes they read); the images are
// made by the passes (passes/debug_views.h).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sandref {

enum class DebugViewKind : std::uint8_t {
    // A channel group of the EXR, by its name there (scalars, vectors, colour layers).
    Z,
    N,
    Albedo,
    Roughness,
    Metalness,
    UV,
    Diffuse,
    Ocean,
    Glint,
    Sparkle,
    Rim,
    Nshade,
    WindowDepth,
    P,
    MaterialId,
    SparkleValue,
    SandMask,
    // What the texture lookups and the lighting pass chose.
    MipLevel,      // the first level + blend fraction of one map's lookups, palette per level
    AnisoProbes,   // the anisotropic probe count of one map's lookups, 1..maxAniso
    GlitterTexel,  // a colour per glitter texel (level, ix, iy) under the lookup's centre
    LightsPerTile, // the lights the per-tile culling kept, per tile
    Count
};

// The map whose lookups mip-level and aniso-probes show ("mip-level" alone: the glitter map).
enum class DebugMap : std::uint8_t { Glitter, Wavy, Small, Sparkle, Albedo, Count };

struct DebugView {
    DebugViewKind kind = DebugViewKind::Z;
    DebugMap map = DebugMap::Glitter; // mip-level and aniso-probes only
    friend bool operator==(const DebugView&, const DebugView&) = default;
};

// The name of a view as written: "glint", "mip-level", "mip-level:wavy", ...
[[nodiscard]] std::string debugViewName(const DebugView& v);
// The view `name` names, or nothing.
[[nodiscard]] std::optional<DebugView> parseDebugView(std::string_view name);
// Every valid name, for error messages and the docs: "Z, N, albedo, ..., mip-level[:MAP], ...".
[[nodiscard]] std::string debugViewNameList();
// The names of the maps (glitter, wavy, small, sparkle, albedo).
[[nodiscard]] const char* debugMapName(DebugMap m) noexcept;

// The layer (shading/params.h, Layer order) a colour-layer view shows, or -1.
[[nodiscard]] constexpr int debugViewLayer(DebugViewKind k) noexcept {
    return k >= DebugViewKind::Diffuse && k <= DebugViewKind::Rim
               ? static_cast<int>(k) - static_cast<int>(DebugViewKind::Diffuse)
               : -1;
}

[[nodiscard]] inline bool isTextureLookupView(DebugViewKind k) noexcept {
    return k == DebugViewKind::MipLevel || k == DebugViewKind::AnisoProbes ||
           k == DebugViewKind::GlitterTexel;
}

} // namespace sandref
