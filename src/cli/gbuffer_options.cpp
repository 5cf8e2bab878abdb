// The relight module's options and replay scene on the command line (gbuffer_options.h).
#include "gbuffer_options.h"

#include <string>
#include <vector>

#include "sandref/core/error.h"
#include "sandref/relight/gbuffer_conventions.h"

namespace sandref::cli {

void addImportOptions(CLI::App& app, GBufferImportOptions& gi, CLI::Option* needed) {
    std::vector<CLI::Option*> opts{
        app.add_option("--map", gi.map,
                       "Read channels under other names: OURS=THEIRS,... or a JSON file "
                       "(as sandref diff --map); OURS must be a channel of the schema"),
        app.add_option("--normal-encoding", gi.normalEncoding,
                       "Shading normals stored as signed n, unorm n * 0.5 + 0.5, or octahedral "
                       "(u, v) in X and Y, in [-1, 1] or (octahedral-unorm) [0, 1]")
            ->check(CLI::IsMember(relight::normalEncodingNames())),
        app.add_option("--depth", gi.depth,
                       "Depth convention of the depth channel: window (GL, d = 0.5 z_ndc + "
                       "0.5), window01 (D3D/Vulkan [0, 1]), reversed, reversed-infinite, view "
                       "(metres, reads Z) or ndc")
            ->check(CLI::IsMember(relight::depthConventionNames())),
        app.add_flag("--flip-y", gi.flipY,
                     "The file's first row is the bottom of the picture (GL)"),
        app.add_option("--position", gi.position,
                       "World position: auto (P.* when present, else from the depth), stored "
                       "(P.*) or reconstruct (from the depth)")
            ->check(CLI::IsMember({"auto", "stored", "reconstruct"}))};
    if (needed == nullptr) {
        app.add_flag("!--no-geometry-check", gi.geometryCheck,
                     "Skip the comparison of the G-buffer with the scene's own geometry");
    }
    if (needed != nullptr) {
        for (CLI::Option* o : opts) {
            o->needs(needed);
        }
    }
}

Scene loadReplayScene(const SceneOptions& so, const relight::GBufferImage& image) {
    bool sized = so.width.has_value() || so.height.has_value();
    for (const std::string& s : so.sets) {
        sized = sized || s.starts_with("render.width=") || s.starts_with("render.height=");
    }
    if (sized) {
        Scene scene = so.load();
        requireOneSample(scene, "a stored G-buffer holds");
        if (scene.render.width != image.width || scene.render.height != image.height) {
            throw InputError(image.file + ": the G-buffer is " + std::to_string(image.width) + "x" +
                             std::to_string(image.height) + ", the render size given is " +
                             std::to_string(scene.render.width) + "x" +
                             std::to_string(scene.render.height));
        }
        return scene;
    }
    const std::string from = image.file + " (the G-buffer's size)";
    Scene scene = so.load(true, {{"render.width", std::to_string(image.width), from},
                                 {"render.height", std::to_string(image.height), from}});
    requireOneSample(scene, "a stored G-buffer holds");
    return scene;
}

} // namespace sandref::cli
