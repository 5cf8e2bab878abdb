// A stored G-buffer (an EXR that `sandref render` or a GPU port wrote) read into the view the
// lighting pass takes: channel names through a map, depth or position, signed or unorm
// normals, rows either way up, half or float channels (docs/relight.md). Shared by
// `sandref relight` and `sandref probe --gbuffer`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_common.h"
#include "sandref/compare/image_io.h"
#include "sandref/passes/lighting.h"
#include "sandref/scene/needs.h"
#include "sandref/scene/scene.h"

namespace sandref::cli {

enum class PositionSource : std::uint8_t { Auto, Stored, Reconstruct };

struct GBufferImportOptions {
    std::string map;                       // --map OURS=THEIRS,... or a JSON file (as sandref diff)
    std::string normalEncoding = "signed"; // signed (n) or unorm (n * 0.5 + 0.5)
    bool flipY = false;                    // the file's row 0 is the bottom of the picture
    std::string position = "auto";         // auto, stored or reconstruct
    // Adds the options to `app`; when `needed` is given (probe's --gbuffer), each of them is
    // refused without it instead of being ignored.
    void addTo(CLI::App& app, CLI::Option* needed = nullptr);
};

struct ImportedGBuffer {
    compare::Image image;                // the file's channels, rows top-down, normals signed
    std::vector<std::uint16_t> material; // per pixel; GBuffer::kNoMaterial = nothing drawn
    GBufferView view;                    // points into image and material
    bool storedPosition = false;         // P from P.*, not reconstructed from windowDepth
    std::vector<std::string> read;       // the file's channels the view uses
};

// The file read on its own (its size decides the render size, docs/relight.md).
[[nodiscard]] compare::Image readGBufferFile(const std::string& path,
                                             const GBufferImportOptions& opt);

// Builds the view of `image` for `scene` (whose render size must be the image's). Throws
// InputError "<file>: ..." naming the missing or bad channel when something the lighting pass
// needs is not there or not valid.
[[nodiscard]] ImportedGBuffer importGBuffer(compare::Image image, const Scene& scene,
                                            const FrameNeeds& needs,
                                            const GBufferImportOptions& opt);

// Loads the scene of a replay: the render size follows the file unless --width/--height or
// --set render.width/height name one, which must then equal the file's.
[[nodiscard]] Scene loadReplayScene(const SceneOptions& so, const compare::Image& image);

} // namespace sandref::cli
