// The names of the debug views (scene/debug_views.h).
#include "sandref/scene/debug_views.h"

#include <array>

namespace sandref {

namespace {

// One name per kind, in DebugViewKind order; the channel views are the EXR's channel group
// names (passes/frame_output.h, exrChannels; a test checks each against the EXR).
constexpr std::array<const char*, static_cast<int>(DebugViewKind::Count)> kKindNames{
    "Z",
    "N",
    "albedo",
    "roughness",
    "metalness",
    "uv",
    "diffuse",
    "ocean",
    "glint",
    "sparkle",
    "rim",
    "Nshade",
    "windowDepth",
    "P",
    "materialId",
    "sparkleValue",
    "sandMask",
    "mip-level",
    "aniso-probes",
    "glitter-texel",
    "lights-per-tile"};

constexpr std::array<const char*, static_cast<int>(DebugMap::Count)> kMapNames{
    "glitter", "wavy", "small", "sparkle", "albedo"};

bool takesMap(DebugViewKind k) noexcept {
    return k == DebugViewKind::MipLevel || k == DebugViewKind::AnisoProbes;
}

} // namespace

const char* debugMapName(DebugMap m) noexcept {
    return kMapNames[static_cast<std::size_t>(m)];
}

std::string debugViewName(const DebugView& v) {
    std::string name = kKindNames[static_cast<std::size_t>(v.kind)];
    if (takesMap(v.kind) && v.map != DebugMap::Glitter) {
        name += std::string(":") + debugMapName(v.map);
    }
    return name;
}

std::optional<DebugView> parseDebugView(std::string_view name) {
    const std::size_t colon = name.find(':');
    const std::string_view kind = name.substr(0, colon);
    for (std::size_t k = 0; k < kKindNames.size(); ++k) {
        if (kind != kKindNames[k]) {
            continue;
        }
        DebugView v{static_cast<DebugViewKind>(k), DebugMap::Glitter};
        if (colon == std::string_view::npos) {
            return v;
        }
        if (!takesMap(v.kind)) {
            return std::nullopt;
        }
        const std::string_view map = name.substr(colon + 1);
        for (std::size_t m = 0; m < kMapNames.size(); ++m) {
            if (map == kMapNames[m]) {
                v.map = static_cast<DebugMap>(m);
                return v;
            }
        }
        return std::nullopt;
    }
    return std::nullopt;
}

std::string debugViewNameList() {
    std::string maps;
    for (const char* m : kMapNames) {
        maps += (maps.empty() ? "" : "|") + std::string(m);
    }
    std::string list;
    for (std::size_t k = 0; k < kKindNames.size(); ++k) {
        list += (list.empty() ? "" : ", ") + std::string(kKindNames[k]);
        if (takesMap(static_cast<DebugViewKind>(k))) {
            list += "[:" + maps + "]";
        }
    }
    return list;
}

} // namespace sandref
