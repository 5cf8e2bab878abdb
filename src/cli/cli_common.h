// Pieces shared by the subcommands of the `sandref` command line tool.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "sandref/cliopts/scene_options.h"
#include "sandref/core/types.h"
#include "sandref/scene/scene_loader.h"

namespace sandref::relight {
struct GBufferImportOptions; // sandref/relight/gbuffer_import.h
} // namespace sandref::relight

namespace sandref::cli {

using relight::GBufferImportOptions;

// Exit statuses: 0 success, 1 render/output failure, 2 bad input or usage.
inline constexpr int kExitOk = 0;
inline constexpr int kExitRenderFailure = 1;
inline constexpr int kExitBadInput = 2;

// Options every scene-reading subcommand accepts (shared with sandref-gl).
using sandref::SceneOptions;

// What `sandref render` writes besides the scene: also how a suite task renders a reference.
struct RenderArgs {
    std::string exr; // -o (empty: <scene name>.exr)
    std::string png; // --png (empty: the EXR path with .png)
    bool stats = false, quiet = false;
    std::vector<std::string> debugViews; // --debug-view names (replace render.debugViews)
    Rect region;                         // --region (empty: the whole frame; docs/regions.md)
};
int runRender(const SceneOptions& so, const RenderArgs& args);
// --region's text "X0,Y0,X1,Y1" as a non-empty half-open rectangle; InputError naming --region.
[[nodiscard]] Rect parseRegion(const std::string& text);
// InputError naming --region unless `r` is a non-empty rectangle inside a width x height frame.
void checkRegion(const Rect& r, int width, int height);
// `sandref merge` (cmd_merge.cpp, docs/regions.md): the region EXRs `parts` of one frame into the
// frame's EXR `exr` and, unless `png` is empty, its PNG from each part's PNG beside it (the
// part's path with .png). InputError with the reason (a pixel no part covers, two parts that
// overlap, another renderKey, frame size or channels, a file that is not a sandref region);
// nothing is written then (OutputSet).
void mergeRegionFiles(const std::vector<std::string>& parts, const std::string& exr,
                      const std::string& png);
int runMerge(const std::vector<std::string>& parts, const std::string& exr, const std::string& png,
             bool quiet);
int runTextures(const SceneOptions& so, const std::string& dir);
// `sandref export-mesh` (cmd_export_mesh.cpp): `only` empty = every mesh.
int runExportMesh(const SceneOptions& so, const std::string& out, const std::string& only);
// `sandref probe`'s own options (docs/probe.md).
struct ProbeOptions {
    std::string like;    // --like REF.exr: the scene and settings from its header
    std::string test;    // --test TEST: a GPU frame to show beside sandref's values
    std::string testMap; // --test-map TEST=REF,...: the test's channel names, as diff --map
    std::string gbuffer; // --gbuffer FILE: probe a stored G-buffer
    bool json = false;
    // The G-buffer import options, whose --map also renames the --test channels (as sandref
    // diff --map) when there is no --gbuffer.
    const GBufferImportOptions* import = nullptr;
    // The channel map of the --test file: --test-map, else --map without --gbuffer.
    [[nodiscard]] std::string testChannelMap() const;
    // The positionals [SCENE] X Y: the scene's name into so.scene, the pixel into x, y.
    std::array<std::string, 3> positionals;
    void position(SceneOptions& so, int& x, int& y) const;
};
// Registers them on `probe` (main.cpp), with the G-buffer import options `gi`.
void addProbeOptions(CLI::App& probe, ProbeOptions& po, GBufferImportOptions& gi);
int runProbe(const SceneOptions& so, const ProbeOptions& po, int x, int y);
// `sandref relight` (cmd_relight.cpp) and `sandref probe --gbuffer` (cmd_probe_gbuffer.cpp).
int runRelight(const SceneOptions& so, const std::string& gbuffer, const GBufferImportOptions& gi,
               const std::string& exr, const std::string& png, bool stats, bool quiet);
int runProbeGBuffer(const SceneOptions& so, const ProbeOptions& po, const GBufferImportOptions& gi,
                    int x, int y);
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
