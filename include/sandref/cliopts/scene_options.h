// The scene options of the command-line tools, one definition for `sandref` (src/cli) and
// `sandref-gl` (src/gl_cli): the scene file, --set overrides and the shorthands (--width,
// --height, --sampling, --no-post, and for the CPU renderer --tile, --spp, --threads,
// --max-memory, --simd), turned into scene-loader overrides so the loader validates them like the
// values they override.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "sandref/scene/scene_loader.h"

namespace sandref {

struct SceneOptions {
    std::string scene;
    std::vector<std::string> sets; // "path=value"
    // Shorthands for --set render.width=... etc., passed on as the text given, so the scene
    // loader validates them exactly like the values they override (--width 0, --width abc
    // and --width 1e30 are errors naming --width, never ignored or clipped).
    std::optional<std::string> width, height, tile, sampling, spp, precision;
    // --truth: the converged reference preset, render.precision = double, 256 samples per pixel
    // and a box filter (docs/accuracy.md); each may still be overridden after it (--spp, --set).
    bool truth = false;
    int threads = 0;
    std::string simd;      // --simd (core/simd.h); empty: $SANDREF_SIMD or the best target
    std::string maxMemory; // --max-memory: empty = defaultMemoryLimit()
    bool noPost = false;
    // Registers the options on `app`. `cpuOptions` adds the CPU renderer's --tile, --threads and
    // --max-memory (sandref-gl leaves them out: the driver tiles, and the frame is on the GPU).
    // `scenePositional` false: the caller reads the scene's name itself (`sandref probe`, whose
    // scene is optional with --like and comes before the pixel's coordinates).
    void addTo(CLI::App& app, bool cpuOptions = true, bool scenePositional = true);
    // --set and the shorthand options as overrides, in the order given above; `extra` follows.
    [[nodiscard]] std::vector<Override> overrides(const std::vector<Override>& extra = {}) const;
    // Loads the scene with overrides(extra) applied. With `checkFrameMemory`, also refuses
    // (InputError) a frame whose estimated memory exceeds the limit, before anything is
    // allocated (docs/reliability.md).
    [[nodiscard]] Scene load(bool checkFrameMemory = true,
                             const std::vector<Override>& extra = {}) const;
    // The same from scene text (a render's resolved scene) instead of the file `scene`:
    // `fileName` names it in errors, and its folder is where relative file paths resolve.
    [[nodiscard]] Scene loadText(const std::string& text, const std::string& fileName,
                                 bool checkFrameMemory = true) const;
};

// Refuses (InputError "<scene>: render.samplesPerPixel: ...") a scene with more than one sample
// per pixel, for a tool that computes one sample: `what` names it ("sandref probe traces").
void requireOneSample(const Scene& scene, const std::string& what);
// Refuses (InputError "<scene>: render.precision: ...") a double-precision scene, for a tool
// that computes in float only.
void requireFloat(const Scene& scene, const std::string& what);

// Output files are named by their kind: refuses (InputError "<path>: <what> must be a <ext>
// file") a path whose extension, compared case-insensitively, is not `ext` (".exr", ".png").
// Checked before rendering, so that a wrong name fails at once rather than after the frame.
void checkOutputExtension(const std::string& path, const char* ext, const char* what);

} // namespace sandref
