// Scene file (JSON with comments) -> Scene. See docs/scene-format.md.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "sandref/scene/scene.h"

namespace sandref {

// One "--set path=value" override: path is dotted with [index] for arrays
// ("camera.fovYDeg", "lights[0].intensity", "materials.sand.glint.exponent"); value is JSON
// (a bare word that is not JSON is taken as a string).
struct Override {
    std::string path;
    std::string value;
    // The command-line option that supplied it when that was not --set ("--width"): errors
    // about the value then name that option.
    std::string option = {};
};

// The largest scene file: 16 MiB. loadScene reads at most one byte more, so endless input
// (/dev/zero, a pipe that never closes its end) stops there.
inline constexpr std::size_t kMaxSceneFileBytes = std::size_t{16} << 20;

// Throws InputError naming the file, the line and the JSON path of the first problem.
[[nodiscard]] Scene loadScene(const std::string& path, const std::vector<Override>& overrides = {});
[[nodiscard]] Scene parseScene(const std::string& text, const std::string& fileName,
                               const std::vector<Override>& overrides = {});

// Lower-case hex SHA-256 of `bytes` (what Scene::sha256 holds for the scene file); used to key
// caches by the resolved scene.
[[nodiscard]] std::string sha256Of(std::string_view bytes);

// The key of a frame's pixels: the hex SHA-256 of the sandref version and the resolved scene
// (Scene::resolvedJson: every default and override applied). Renders with one key are
// bit-identical for any thread count, tile size and SIMD target, so caches of references and the
// parts of a split frame are keyed by it. Files the scene reads (meshes, textures) enter only by
// name; a cache that must notice their contents adds their digests.
[[nodiscard]] std::string renderKey(const Scene& scene);

namespace detail {

// loadScene's read of the file, with the size limit as a parameter (tests use small ones):
// the file's bytes, or InputError "<path>: cannot read scene file: <reason>" / "<path>: scene
// file too large (more than <maxBytes> bytes)".
[[nodiscard]] std::string readSceneFile(const std::string& path, std::size_t maxBytes);

// parseScene with the size limit as a parameter.
[[nodiscard]] Scene parseScene(const std::string& text, const std::string& fileName,
                               const std::vector<Override>& overrides, std::size_t maxBytes);

} // namespace detail

} // namespace sandref
