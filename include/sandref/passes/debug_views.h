// The debug views of a rendered frame (render.debugViews, `sandref render --debug-view NAME`;
// docs/debug-views.md): one false-colour 8-bit PNG per view, the frame's size, made after the
// frame from its G-buffer, layer planes, textures and lights. A frame without views computes and
// allocates nothing of them (FrameNeeds keeps the planes a view reads only when it is asked for).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sandref/image/image_files.h"
#include "sandref/passes/frame.h"
#include "sandref/scene/debug_views.h"
#include "sandref/texture/level_choice.h"

namespace sandref {

using Rgb8 = std::array<std::uint8_t, 3>;

// Where nothing is drawn, in every view.
inline constexpr Rgb8 kDebugBackground{48, 48, 48};
// A covered pixel without the lookup a texture view shows (its material has no such map, or
// its normal has no direction, so the resolve made no normal-map lookup).
inline constexpr Rgb8 kDebugNoLookup{112, 112, 112};
// A non-finite value (NaN or infinity) in a channel view.
inline constexpr Rgb8 kDebugNonFinite{255, 0, 255};

struct DebugImage {
    DebugView view;
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb; // 3 per pixel, row-major, top row first, 8-bit sRGB
    std::vector<PngText> text;     // what the colours mean (sandref:view, sandref:rule, ...)
};

// The view of a frame that `render(scene, options, prepared)` returned.
[[nodiscard]] DebugImage makeDebugView(const Scene& scene, const PreparedFrame& prepared,
                                       const Frame& frame, const DebugView& view);

// The file of a view beside the PNG output `png`: "<png without .png>.debug-<name>.png", with the
// ':' of a map suffix written as '-' (out.png, mip-level:wavy -> out.debug-mip-level-wavy.png).
[[nodiscard]] std::string debugViewPath(const std::string& png, const DebugView& view);

// Writes the image as an sRGB-tagged RGB PNG with its text chunks (image/image_files.h:
// `file` directly, errors naming `display`).
void writeDebugViewFile(const std::string& file, const std::string& display,
                        const DebugImage& image);

// What a map's lookup at covered pixel (x, y) chose, from the G-buffer's coordinate and
// derivative planes (which must be allocated) and the material's map, as the resolve formed
// the lookup (uv / tile); `present` is false where the pixel made no such lookup.
struct DebugLookup {
    bool present = false;
    LevelChoice choice;
    TexelIndex texel; // at choice.level
    int maxAniso = 1; // of the map's sampler
};
[[nodiscard]] DebugLookup debugLookupAt(const Scene& scene, const PreparedFrame& prepared,
                                        const Frame& frame, DebugMap map, int x, int y);

// The lights the per-tile culling kept for each tile of render.tileSize (row-major), -1 for a
// tile without coverage (not shaded).
[[nodiscard]] std::vector<int> tileLightCounts(const Scene& scene, const PreparedFrame& prepared,
                                               const Frame& frame);

// The colours of the categorical views: a level of detail (the palette entry of the level,
// darkened to 60 % as the blend fraction goes to 1), and a glitter texel (a hash of its index).
[[nodiscard]] Rgb8 levelColor(int level, float fraction) noexcept;
[[nodiscard]] Rgb8 texelColor(const TexelIndex& t) noexcept;

} // namespace sandref
