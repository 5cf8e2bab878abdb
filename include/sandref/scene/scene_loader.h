// Scene file (JSON with comments) -> Scene. See docs/scene-format.md.
#pragma once

#include <string>
#include <vector>

#include "sandref/scene/scene.h"

namespace sandref {

// One "--set path=value" override: path is dotted with [index] for arrays
// ("camera.fovYDeg", "lights[0].intensity", "materials.sand.glint.exponent"); value is JSON
// (a bare word that is not JSON is taken as a string).
struct Override {
    std::string path;
    std::string value;
};

// Throws InputError naming the file, the line and the JSON path of the first problem.
[[nodiscard]] Scene loadScene(const std::string& path, const std::vector<Override>& overrides = {});
[[nodiscard]] Scene parseScene(const std::string& text, const std::string& fileName,
                               const std::vector<Override>& overrides = {});

} // namespace sandref
