// sandref: command line entry point. Subcommands: render, relight, textures, probe, bench, diff,
// params.
#include <cstdio>
#include <iostream>

#include "cli_common.h"
#include "gbuffer_import.h"
#include "sandref/core/error.h"
#include "sandref/core/parallel.h"
#include "sandref/passes/memory.h"

namespace sandref::cli {

void SceneOptions::addTo(CLI::App& app) {
    app.add_option("scene", scene, "Scene file (JSON)")->required();
    app.add_option("--set", sets, "Override a scene field: path=value (repeatable)");
    app.add_option("--width", width, "Image width in pixels (overrides render.width)");
    app.add_option("--height", height, "Image height in pixels (overrides render.height)");
    app.add_option("--tile", tile, "Tile size in pixels, 8..256 (overrides render.tileSize)");
    app.add_option("--sampling", sampling,
                   "Every map's sampler at once: perMap, nearestLod0, trilinear, aniso16 "
                   "(overrides render.sampling)");
    app.add_flag("--no-post", noPost,
                 "Copy pass instead of Compose (render.compose.enabled=false)");
    app.add_option("--max-memory", maxMemory,
                   "Refuse a frame estimated to need more (512M, 8G, bytes; default: 3/4 of RAM)");
    app.add_option("--threads", threads, "Worker threads (0 = all cores)")
        ->check(CLI::Range(0, kMaxThreads));
}

Scene SceneOptions::load(bool checkFrameMemory, const std::vector<Override>& extra) const {
    std::vector<Override> ov;
    for (const std::string& s : sets) {
        const auto eq = s.find('=');
        if (eq == std::string::npos || eq == 0) {
            throw InputError("--set " + s + ": expected path=value");
        }
        ov.push_back({s.substr(0, eq), s.substr(eq + 1), ""});
    }
    if (width) {
        ov.push_back({"render.width", *width, "--width"});
    }
    if (height) {
        ov.push_back({"render.height", *height, "--height"});
    }
    if (tile) {
        ov.push_back({"render.tileSize", *tile, "--tile"});
    }
    if (sampling) {
        ov.push_back({"render.sampling", *sampling, "--sampling"});
    }
    if (noPost) {
        ov.push_back({"render.compose.enabled", "false", "--no-post"});
    }
    ov.insert(ov.end(), extra.begin(), extra.end());
    const std::uint64_t limit =
        maxMemory.empty() ? defaultMemoryLimit() : parseMemorySize(maxMemory, "--max-memory");
    Scene s = loadScene(scene, ov);
    if (checkFrameMemory) {
        checkMemory(s, estimateMemory(s, analyseNeeds(s)), limit,
                    maxMemory.empty() ? "3/4 of physical memory; raise it with --max-memory"
                                      : "--max-memory " + maxMemory);
    }
    return s;
}

} // namespace sandref::cli

int main(int argc, char** argv) {
    using namespace sandref;
    using namespace sandref::cli;
    CLI::App app{"sandref: CPU reference renderer for Journey-style glittery sand and snow"};
    app.set_version_flag("--version", std::string("sandref ") + SANDREF_VERSION);
    app.require_subcommand(1);

    SceneOptions so;
    std::string exr, png, outDir;
    bool stats = false, quiet = false, json = false;
    int px = 0, py = 0, runs = 5;

    CLI::App* render = app.add_subcommand("render", "Render a scene to EXR (all layers) and PNG");
    so.addTo(*render);
    render->add_option("-o,--output", exr, "EXR output (default: <scene name>.exr)");
    render->add_option("--png", png, "PNG output (default: the EXR path with .png)");
    render->add_flag("--stats", stats, "Print per-stage timings and counters to stderr");
    render->add_flag("-q,--quiet", quiet, "Print errors only");

    CLI::App* relight = app.add_subcommand(
        "relight", "Run the lighting pass and post on a stored G-buffer (docs/relight.md)");
    std::string gbufferFile, relightExr, relightPng;
    relight->add_option("gbuffer", gbufferFile, "G-buffer (EXR: sandref render's or a GPU dump)")
        ->required();
    SceneOptions soRelight;
    soRelight.addTo(*relight);
    GBufferImportOptions giRelight;
    giRelight.addTo(*relight);
    relight->add_option("-o,--output", relightExr,
                        "EXR output (default: <G-buffer name>-relit.exr)");
    relight->add_option("--png", relightPng, "PNG output (default: the EXR path with .png)");
    relight->add_flag("--stats", stats, "Print timings and counters to stderr");
    relight->add_flag("-q,--quiet", quiet, "Print errors only");

    CLI::App* textures =
        app.add_subcommand("textures", "Export every texture and mip level a scene uses");
    SceneOptions soTex;
    soTex.addTo(*textures);
    textures->add_option("--out", outDir, "Output folder (created if missing)")->required();

    CLI::App* probe = app.add_subcommand("probe", "Print every intermediate value of one pixel");
    SceneOptions soProbe;
    soProbe.addTo(*probe);
    probe->add_option("x", px, "Pixel column (0 = left)")->required();
    probe->add_option("y", py, "Pixel row (0 = top)")->required();
    probe->add_flag("--json", json, "Print JSON instead of text");
    std::string probeGBuffer;
    CLI::Option* probeGBufferOpt =
        probe->add_option("--gbuffer", probeGBuffer,
                          "Probe a pixel of this stored G-buffer (as sandref relight reads it)");
    GBufferImportOptions giProbe;
    giProbe.addTo(*probe, probeGBufferOpt);

    CLI::App* bench =
        app.add_subcommand("bench", "Render repeatedly in memory and print median stage times");
    SceneOptions soBench;
    soBench.addTo(*bench);
    bench->add_option("--runs", runs, "Number of timed runs (after one warm-up)")
        ->check(CLI::Range(1, 1000));

    std::function<int()> runDiff;
    CLI::App* diff = addDiffCommand(app, runDiff);
    bool markdown = false;
    CLI::App* params = app.add_subcommand("params", "List every scene parameter with its range");
    params->add_flag("--markdown", markdown, "Print the tables of docs/scene-format.md");

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "sandref: " << e.what() << " (see sandref --help)\n";
        return kExitBadInput;
    }
    try {
        if (render->parsed()) {
            return runRender(so, exr, png, stats, quiet);
        }
        if (textures->parsed()) {
            return runTextures(soTex, outDir);
        }
        if (relight->parsed()) {
            return runRelight(soRelight, gbufferFile, giRelight, relightExr, relightPng, stats,
                              quiet);
        }
        if (probe->parsed()) {
            if (!probeGBuffer.empty()) {
                return runProbeGBuffer(soProbe, probeGBuffer, giProbe, px, py, json);
            }
            return runProbe(soProbe, px, py, json);
        }
        if (bench->parsed()) {
            return runBench(soBench, runs);
        }
        if (diff->parsed()) {
            return runDiff();
        }
        if (params->parsed()) {
            return runParams(markdown);
        }
    } catch (const InputError& e) {
        std::cerr << "sandref: error: " << e.what() << '\n';
        return kExitBadInput;
    } catch (const RenderError& e) {
        std::cerr << "sandref: error: " << e.what() << '\n';
        return kExitRenderFailure;
    } catch (const std::bad_alloc&) {
        std::cerr << "sandref: error: out of memory\n";
        return kExitRenderFailure;
    } catch (const std::exception& e) {
        std::cerr << "sandref: error: " << e.what() << '\n';
        return kExitRenderFailure;
    }
    return kExitBadInput;
}
