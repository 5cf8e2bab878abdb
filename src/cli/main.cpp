// sandref: command line entry point. Subcommands: render, merge, relight, textures, export-mesh,
// probe, bench, diff, suite, params.
#include <cstdio>
#include <iostream>
#include <string>

#include "cli_common.h"
#include "gbuffer_options.h"
#include "sandref/core/buffer.h"
#include "sandref/core/error.h"
#include "suite.h"

int main(int argc, char** argv) {
    using namespace sandref;
    using namespace sandref::cli;
    keepFreedMemory();
    CLI::App app{"sandref: CPU reference renderer for Journey-style glittery sand and snow"};
    app.set_version_flag("--version", std::string("sandref ") + SANDREF_VERSION);
    app.require_subcommand(1);

    SceneOptions so;
    std::string exr, png, outDir;
    bool stats = false, quiet = false;
    int px = 0, py = 0, runs = 5;

    CLI::App* render = app.add_subcommand("render", "Render a scene to EXR (all layers) and PNG");
    so.addTo(*render);
    render->add_option("-o,--output", exr, "EXR output (default: <scene name>.exr)");
    render->add_option("--png", png, "PNG output (default: the EXR path with .png)");
    render->add_flag("--stats", stats, "Print per-stage timings and counters to stderr");
    render->add_flag("-q,--quiet", quiet, "Print errors only");
    std::vector<std::string> debugViews;
    render->add_option("--debug-view", debugViews,
                       "Write a false-colour PNG of this view beside the PNG output, "
                       "<png stem>.debug-<name>.png (repeatable; replaces render.debugViews; "
                       "docs/debug-views.md)");
    std::string region;
    render->add_option("--region", region,
                       "Render only the pixels X0,Y0,X1,Y1 of the frame (half-open, y from the "
                       "top), bit-identical to the whole frame's; `sandref merge` joins regions "
                       "(docs/regions.md)");

    CLI::App* merge = app.add_subcommand(
        "merge", "Join region EXRs (render --region) into the frame's EXR and PNG");
    std::vector<std::string> mergeParts;
    std::string mergeExr, mergePng;
    merge->add_option("parts", mergeParts, "The region EXRs of one frame")->required();
    merge->add_option("-o,--output", mergeExr, "The frame's EXR")->required();
    merge->add_option("--png", mergePng,
                      "Also the frame's PNG, from each part's PNG (the part's path with .png)");
    merge->add_flag("-q,--quiet", quiet, "Print errors only");

    CLI::App* relight = app.add_subcommand(
        "relight", "Run the lighting pass and post on a stored G-buffer (docs/relight.md)");
    std::string gbufferFile, relightExr, relightPng;
    relight->add_option("gbuffer", gbufferFile, "G-buffer (EXR: sandref render's or a GPU dump)")
        ->required();
    SceneOptions soRelight;
    soRelight.addTo(*relight);
    GBufferImportOptions giRelight;
    addImportOptions(*relight, giRelight);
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

    CLI::App* exportMesh = app.add_subcommand(
        "export-mesh", "Write the scene's meshes as sandref rasterizes them (glTF 2.0 or OBJ)");
    SceneOptions soMesh;
    soMesh.addTo(*exportMesh);
    std::string meshOut, meshOnly;
    exportMesh->add_option("-o,--output", meshOut, "Output file: .glb, .gltf or .obj")->required();
    exportMesh->add_option("--mesh", meshOnly,
                           "Only the mesh of this name (\"mesh<i>\" for an unnamed mesh i)");

    CLI::App* probe = app.add_subcommand("probe", "Print every intermediate value of one pixel");
    SceneOptions soProbe;
    soProbe.addTo(*probe, true, /*scenePositional=*/false); // [SCENE] X Y: addProbeOptions
    ProbeOptions poProbe;
    GBufferImportOptions giProbe;
    addProbeOptions(*probe, poProbe, giProbe);

    CLI::App* bench =
        app.add_subcommand("bench", "Render repeatedly in memory and print median stage times");
    SceneOptions soBench;
    soBench.addTo(*bench);
    bench->add_option("--runs", runs, "Number of timed runs (after one warm-up)")
        ->check(CLI::Range(1, 1000));
    bool noLightCulling = false;
    bench->add_flag("--no-light-culling", noLightCulling,
                    "Shade every light in every tile (to compare with the per-tile culling)");
    bool sweep = false;
    SweepOptions sw;
    bench->add_flag("--sweep", sweep,
                    "Time and error against the truth image over a sweep (docs/accuracy.md); "
                    "--runs defaults to 3 there");
    bench->add_option("--sweep-spp", sw.spp, "Samples per pixel of the sweep's grid")
        ->capture_default_str();
    bench
        ->add_option("--sweep-sampling", sw.sampling,
                     "render.sampling values of the grid; the first is the baseline")
        ->capture_default_str();
    bench
        ->add_option("--sweep-precision", sw.precision,
                     "render.precision values of the grid; the first is the baseline's")
        ->capture_default_str();
    bench->add_option("--sweep-threads", sw.threads, "Thread counts timed at the baseline")
        ->capture_default_str();
    bench->add_option("--sweep-tiles", sw.tiles, "Tile sizes timed at the baseline")
        ->capture_default_str();
    bench->add_option("--truth-spp", sw.truthSpp, "Samples per pixel of the truth image")
        ->check(CLI::IsMember({1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024}))
        ->capture_default_str();
    bench->add_option("--out", sw.out,
                      "Folder of sweep.csv and sweep.json (default: sweep-<scene>)");
    bench->add_option("--cache", sw.cache,
                      "Folder of cached truth images (default: $XDG_CACHE_HOME/sandref or "
                      "~/.cache/sandref)");

    std::function<int()> runDiff;
    CLI::App* diff = addDiffCommand(app, runDiff);
    std::function<int()> runSuite;
    CLI::App* suite = addSuiteCommand(app, runSuite);
    bool markdown = false;
    CLI::App* params = app.add_subcommand("params", "List every scene parameter with its range");
    params->add_flag("--markdown", markdown, "Print the tables of docs/scene-format.md");

    // The first word that is not an option names the command. CLI11 answers --help before it
    // looks at the words, so "sandref nosuchcommand --help" would print the main help and exit
    // 0; an unknown command is a usage error whatever follows it.
    for (int k = 1; k < argc; ++k) {
        const std::string word = argv[k];
        if (word.empty() || word[0] == '-') {
            continue;
        }
        std::string names;
        bool known = false;
        for (const CLI::App* sub : app.get_subcommands({})) {
            names += (names.empty() ? "" : ", ") + sub->get_name();
            known = known || sub->get_name() == word;
        }
        if (!known) {
            std::cerr << "sandref: unknown command '" << word << "' (commands: " << names
                      << "; see sandref --help)\n";
            return kExitBadInput;
        }
        break;
    }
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
            return runRender(so, {exr, png, stats, quiet, debugViews,
                                  region.empty() ? Rect{} : parseRegion(region)});
        }
        if (merge->parsed()) {
            return runMerge(mergeParts, mergeExr, mergePng, quiet);
        }
        if (textures->parsed()) {
            return runTextures(soTex, outDir);
        }
        if (exportMesh->parsed()) {
            return runExportMesh(soMesh, meshOut, meshOnly);
        }
        if (relight->parsed()) {
            return runRelight(soRelight, gbufferFile, giRelight, relightExr, relightPng, stats,
                              quiet);
        }
        if (probe->parsed()) {
            poProbe.position(soProbe, px, py);
            if (!poProbe.gbuffer.empty()) {
                return runProbeGBuffer(soProbe, poProbe, giProbe, px, py);
            }
            return runProbe(soProbe, poProbe, px, py);
        }
        if (bench->parsed()) {
            if (sweep) {
                sw.runs = bench->count("--runs") > 0 ? runs : 3;
                return runBenchSweep(soBench, sw);
            }
            return runBench(soBench, runs, noLightCulling);
        }
        if (diff->parsed()) {
            return runDiff();
        }
        if (suite->parsed()) {
            return runSuite();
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
