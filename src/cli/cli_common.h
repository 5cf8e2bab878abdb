// Pieces shared by the subcommands of the `sandref` command line tool.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "sandref/scene/scene_loader.h"

namespace sandref::cli {

// Exit statuses: 0 success, 1 render/output failure, 2 bad input or usage.
inline constexpr int kExitOk = 0;
inline constexpr int kExitRenderFailure = 1;
inline constexpr int kExitBadInput = 2;

// Options every scene-reading subcommand accepts.
struct SceneOptions {
    std::string scene;
    std::vector<std::string> sets; // "path=value"
    // Shorthands for --set render.width=... etc., passed on as the text given, so the scene
    // loader validates them exactly like the values they override (--width 0, --width abc
    // and --width 1e30 are errors naming --width, never ignored or clipped).
    std::optional<std::string> width, height, tile, sampling;
    int threads = 0;
    std::string maxMemory; // --max-memory: empty = defaultMemoryLimit()
    bool noPost = false;
    void addTo(CLI::App& app);
    // Loads the scene with --set and the shorthand options applied as overrides. With
    // `checkFrameMemory`, also refuses (InputError) a frame whose estimated memory exceeds the
    // limit, before anything is allocated (docs/reliability.md).
    // `extra` overrides are applied after the options' own.
    [[nodiscard]] Scene load(bool checkFrameMemory = true,
                             const std::vector<Override>& extra = {}) const;
};

int runRender(const SceneOptions& so, const std::string& exr, const std::string& png, bool stats,
              bool quiet);
int runTextures(const SceneOptions& so, const std::string& dir);
int runProbe(const SceneOptions& so, int x, int y, bool json);
struct GBufferImportOptions;
// `sandref relight` (cmd_relight.cpp) and `sandref probe --gbuffer` (cmd_probe_gbuffer.cpp).
int runRelight(const SceneOptions& so, const std::string& gbuffer, const GBufferImportOptions& gi,
               const std::string& exr, const std::string& png, bool stats, bool quiet);
int runProbeGBuffer(const SceneOptions& so, const std::string& gbuffer,
                    const GBufferImportOptions& gi, int x, int y, bool json);
int runBench(const SceneOptions& so, int runs);
// Registers `sandref diff`; after parsing, `run` compares the images and returns the exit status.
CLI::App* addDiffCommand(CLI::App& app, std::function<int()>& run);
int runParams(bool markdown);

} // namespace sandref::cli
