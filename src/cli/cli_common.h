// Pieces shared by the subcommands of the `sandref` command line tool.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "sandref/cliopts/scene_options.h"
#include "sandref/scene/scene_loader.h"

namespace sandref::cli {

// Exit statuses: 0 success, 1 render/output failure, 2 bad input or usage.
inline constexpr int kExitOk = 0;
inline constexpr int kExitRenderFailure = 1;
inline constexpr int kExitBadInput = 2;

// Options every scene-reading subcommand accepts (shared with sandref-gl).
using sandref::SceneOptions;

// debugViews: the --debug-view names (replacing render.debugViews when given).
int runRender(const SceneOptions& so, const std::string& exr, const std::string& png, bool stats,
              bool quiet, const std::vector<std::string>& debugViews = {});
int runTextures(const SceneOptions& so, const std::string& dir);
// `sandref export-mesh` (cmd_export_mesh.cpp): `only` empty = every mesh.
int runExportMesh(const SceneOptions& so, const std::string& out, const std::string& only);
int runProbe(const SceneOptions& so, int x, int y, bool json);
struct GBufferImportOptions;
// `sandref relight` (cmd_relight.cpp) and `sandref probe --gbuffer` (cmd_probe_gbuffer.cpp).
int runRelight(const SceneOptions& so, const std::string& gbuffer, const GBufferImportOptions& gi,
               const std::string& exr, const std::string& png, bool stats, bool quiet);
int runProbeGBuffer(const SceneOptions& so, const std::string& gbuffer,
                    const GBufferImportOptions& gi, int x, int y, bool json);
// noLightCulling: every light shaded in every tile (RenderOptions::cullLightsPerTile), to compare.
int runBench(const SceneOptions& so, int runs, bool noLightCulling = false);
// `sandref bench --sweep` (cmd_bench_sweep.cpp): comma-separated lists of the swept values.
struct SweepOptions {
    std::string spp = "1,4,16,64";
    std::string sampling = "perMap,nearestLod0,trilinear,aniso4,aniso16";
    std::string precision = "float,double"; // render.precision values of the grid
    std::string threads = "1,2";
    std::string tiles = "16,32,64,128";
    int truthSpp = 256;
    int runs = 3;
    std::string out;   // empty: sweep-<scene stem>
    std::string cache; // empty: $XDG_CACHE_HOME/sandref or ~/.cache/sandref
};
int runBenchSweep(const SceneOptions& so, const SweepOptions& sw);
// Registers `sandref diff`; after parsing, `run` compares the images and returns the exit status.
CLI::App* addDiffCommand(CLI::App& app, std::function<int()>& run);
int runParams(bool markdown);

} // namespace sandref::cli
