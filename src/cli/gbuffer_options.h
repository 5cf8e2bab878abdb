// The command-line side of the relight module (sandref/relight/gbuffer_import.h): its options
// on `sandref relight` and `sandref probe --gbuffer`, and the scene a replay renders with.
#pragma once

#include <CLI/CLI.hpp>

#include "cli_common.h"
#include "sandref/relight/gbuffer_import.h"

namespace sandref::cli {

// Adds the import options of `gi` to `app`; when `needed` is given (probe's --gbuffer), each of
// them is refused without it instead of being ignored, and --no-geometry-check (relight's) is
// not offered.
void addImportOptions(CLI::App& app, GBufferImportOptions& gi, CLI::Option* needed = nullptr);

// Loads the scene of a replay: the render size follows the file unless --width/--height or
// --set render.width/height name one, which must then equal the file's.
[[nodiscard]] Scene loadReplayScene(const SceneOptions& so, const relight::GBufferImage& image);

} // namespace sandref::cli
