// sandref-gl: the OpenGL 4.5 port of sandref's pipeline (docs/gl-port.md).
//
//   sandref-gl render SCENE [-o out.exr] [--png out.png] [--width W --height H]
//                     [--set path=value]... [--sampling MODE] [--no-post] [--dump-gbuffer FILE]
//                     [--textures DIR] [--snapped-attributes] [--runs N] [--stats] [-q]
//
// Exit status: 0 success, 1 render or output failure, 2 bad input or usage, 3 EGL or an
// OpenGL 4.5 core context could not be started.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "sandref/cliopts/scene_options.h"
#include "sandref/core/error.h"
#include "sandref/core/output_files.h"
#include "sandref/gl/context.h"
#include "sandref/gl/renderer.h"
#include "sandref/image/image_files.h"
#include "sandref/passes/frame_output.h"

namespace {

namespace fs = std::filesystem;
using namespace sandref;

constexpr int kExitOk = 0;
constexpr int kExitRenderFailure = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitNoGl = 3;

// The scene options are `sandref render`'s (sandref/cliopts/scene_options.h, one definition for
// both tools), without the CPU renderer's --tile, --threads and --max-memory.
struct Options {
    SceneOptions scene;
    std::string exr, png, gbuffer;
    bool stats = false, quiet = false;
    bool snapped = false;
    int runs = 1;
    std::string textures;
};

int runRender(const Options& o) {
    const Scene scene = o.scene.load(false);
    requireOneSample(scene, "sandref-gl renders");
    requireFloat(scene, "sandref-gl computes in");
    const std::string exr =
        o.exr.empty() ? fs::path(o.scene.scene).stem().string() + ".exr" : o.exr;
    const std::string png =
        o.png.empty() ? fs::path(exr).replace_extension(".png").string() : o.png;
    checkOutputExtension(exr, ".exr", "the layered output (-o)");
    checkOutputExtension(png, ".png", "the preview image (--png)");
    if (!o.gbuffer.empty()) {
        checkOutputExtension(o.gbuffer, ".exr", "the G-buffer dump (--dump-gbuffer)");
    }
    OutputSet outs;
    const std::string exrTmp = outs.add(exr);
    const std::string pngTmp = outs.add(png);
    const std::string gbTmp = o.gbuffer.empty() ? std::string() : outs.add(o.gbuffer);

    const gl::Context ctx; // GlUnavailable: exit status 3
    gl::GlOptions glOpt;
    glOpt.snappedAttributes = o.snapped;
    glOpt.textureDir = o.textures;
    gl::GlFrame g;
    for (int run = 0; run < o.runs; ++run) {
        g = gl::renderGl(ctx, scene, glOpt);
        if (o.stats && o.runs > 1) {
            const gl::GlTimes& t = g.ms;
            std::fprintf(stderr,
                         "run %d (ms): prepare %.2f  upload %.2f  geometry %.2f  lighting %.2f  "
                         "post %.2f  readback %.2f  total %.2f\n",
                         run + 1, t.prepare, t.upload, t.geometry, t.lighting, t.post, t.readback,
                         t.total);
        }
    }
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<ExrAttribute> attrs = exrAttributes(scene, g.frame);
    const int W = scene.render.width, H = scene.render.height;
    writeExrFile(exrTmp, exr, W, H, exrChannels(scene, g.frame), attrs, g.frame.stats.threads,
                 scene.render.exrCompression);
    writePngFile(pngTmp, png, g.frame);
    if (!gbTmp.empty()) {
        writeExrFile(gbTmp, o.gbuffer, W, H, gl::gbufferChannels(g), attrs, g.frame.stats.threads,
                     scene.render.exrCompression);
    }
    outs.commit();
    const double outputMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (o.stats) {
        const gl::GlTimes& t = g.ms;
        std::fprintf(stderr,
                     "stages (ms): prepare %.2f  upload %.2f  geometry %.2f  lighting %.2f  "
                     "post %.2f  readback %.2f  output %.2f  total %.2f\n",
                     t.prepare, t.upload, t.geometry, t.lighting, t.post, t.readback, outputMs,
                     t.total);
        std::fprintf(stderr, "device: %s (%s), max anisotropy %d\n", ctx.info().renderer.c_str(),
                     ctx.info().version.c_str(), ctx.info().maxAnisotropy);
    }
    if (!o.quiet) {
        std::cout << "wrote " << exr << " and " << png
                  << (o.gbuffer.empty() ? std::string() : " and " + o.gbuffer) << " (" << W << "x"
                  << H << ", " << g.ms.total << " ms)\n";
    }
    return kExitOk;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"sandref-gl: the OpenGL 4.5 port of sandref's sand pipeline"};
    app.set_version_flag("--version", std::string("sandref-gl ") + SANDREF_VERSION);
    app.require_subcommand(1);
    Options o;
    CLI::App* render = app.add_subcommand("render", "Render a scene to EXR (all layers) and PNG");
    o.scene.addTo(*render, false);
    render->add_option("-o,--output", o.exr, "EXR output (default: <scene name>.exr)");
    render->add_option("--png", o.png, "PNG output (default: the EXR path with .png)");
    render->add_option("--dump-gbuffer", o.gbuffer, "Also write the G-buffer as EXR");
    render->add_option("--textures", o.textures,
                       "Upload the texels of a `sandref textures` export (manifest checked) "
                       "instead of generating them");
    render->add_flag("--snapped-attributes", o.snapped,
                     "Move vertices onto the 24.8 grid before upload, so attributes are "
                     "interpolated from the snapped positions, as sandref's default "
                     "render.interpolation = snapped does (spec 12.3)");
    render->add_flag("--stats", o.stats, "Print per-stage timings to stderr");
    render
        ->add_option("--runs", o.runs,
                     "Render the frame this many times on one context (the first pays for "
                     "shader compilation); the files hold the last")
        ->check(CLI::Range(1, 100));
    render->add_flag("-q,--quiet", o.quiet, "Print errors only");
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "sandref-gl: error: " << e.what() << "\n";
        return kExitBadInput;
    }
    try {
        return runRender(o);
    } catch (const gl::GlUnavailable& e) {
        std::cerr << "sandref-gl: no OpenGL: " << e.what() << "\n";
        return kExitNoGl;
    } catch (const InputError& e) {
        std::cerr << "sandref-gl: error: " << e.what() << "\n";
        return kExitBadInput;
    } catch (const std::exception& e) {
        std::cerr << "sandref-gl: error: " << e.what() << "\n";
        return kExitRenderFailure;
    }
}
