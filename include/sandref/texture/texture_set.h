// The textures of a frame: owned once, shared between materials with equal parameters.
#pragma once

#include <memory>
#include <vector>

#include "sandref/texture/texture.h"

namespace sandref {

// Textures a material uses; null where the material (or the scene's layer switches) does not
// need the map.
struct MaterialTextures {
    const Texture* albedo = nullptr;
    const Texture* glitter = nullptr;
    const Texture* sparkle = nullptr;
    const Texture* wavy = nullptr;
    const Texture* small = nullptr;
};

struct TextureSet {
    std::vector<std::unique_ptr<Texture>> owned;
    std::vector<MaterialTextures> perMaterial; // one per scene material
};

} // namespace sandref
