#include "sandref/cliopts/scene_options.h"

#include <cstdint>
#include <filesystem>

#include "sandref/core/error.h"
#include "sandref/core/parallel.h"
#include "sandref/core/simd.h"
#include "sandref/passes/memory.h"
#include "sandref/scene/needs.h"

namespace sandref {

void SceneOptions::addTo(CLI::App& app, bool cpuOptions, bool scenePositional) {
    if (scenePositional) {
        app.add_option("scene", scene, "Scene file (JSON)")->required();
    }
    app.add_option("--set", sets, "Override a scene field: path=value (repeatable)");
    app.add_option("--width", width, "Image width in pixels (overrides render.width)");
    app.add_option("--height", height, "Image height in pixels (overrides render.height)");
    if (cpuOptions) {
        app.add_option("--tile", tile, "Tile size in pixels, 8..256 (overrides render.tileSize)");
        app.add_option("--spp", spp,
                       "Samples per pixel, a power of two up to 1024 (overrides "
                       "render.samplesPerPixel; docs/sampling.md)");
        app.add_option("--precision", precision,
                       "Arithmetic of resolve, sampler, lighting and post: float or double "
                       "(overrides render.precision; docs/accuracy.md)");
        app.add_flag("--truth", truth,
                     "The converged reference: double precision, 256 samples per pixel, box "
                     "filter (--spp and --precision given as well take precedence)");
    }
    app.add_option("--sampling", sampling,
                   "Every map's sampler at once: perMap, nearestLod0, trilinear, aniso2, aniso4, "
                   "aniso8, aniso16 "
                   "(overrides render.sampling)");
    app.add_flag("--no-post", noPost,
                 "Copy pass instead of Compose (render.compose.enabled=false)");
    if (cpuOptions) {
        app.add_option("--max-memory", maxMemory,
                       "Refuse a frame estimated to need more (512M, 8G, bytes; default: 3/4 of "
                       "RAM)");
        app.add_option("--threads", threads, "Worker threads (0 = all cores)")
            ->check(CLI::Range(0, kMaxThreads));
        app.add_option("--simd", simd,
                       "Force one SIMD target for the vector kernels (auto, AVX3, AVX2, SSE4, "
                       "SSSE3, SCALAR; default: $SANDREF_SIMD, else the best this CPU runs). "
                       "Images are bit-identical on every target");
    }
}

std::vector<Override> SceneOptions::overrides(const std::vector<Override>& extra) const {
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
    if (truth) {
        ov.push_back({"render.precision", "\"double\"", "--truth"});
        ov.push_back({"render.samplesPerPixel", "256", "--truth"});
        ov.push_back({"render.pixelFilter.type", "\"box\"", "--truth"});
    }
    if (precision) {
        ov.push_back({"render.precision", *precision, "--precision"});
    }
    if (spp) {
        ov.push_back({"render.samplesPerPixel", *spp, "--spp"});
    }
    if (sampling) {
        ov.push_back({"render.sampling", *sampling, "--sampling"});
    }
    if (noPost) {
        ov.push_back({"render.compose.enabled", "false", "--no-post"});
    }
    ov.insert(ov.end(), extra.begin(), extra.end());
    return ov;
}

namespace {

// The SIMD target, the scene (from `read`) and the frame-memory check of load and loadText.
template <typename Read>
Scene loadWith(const SceneOptions& so, bool checkFrameMemory, Read&& read) {
    const std::string& maxMemory = so.maxMemory;
    const std::uint64_t limit =
        maxMemory.empty() ? defaultMemoryLimit() : parseMemorySize(maxMemory, "--max-memory");
    if (so.simd.empty()) {
        applySimdEnvironment();
    } else {
        forceSimdTarget(so.simd);
    }
    Scene s = read();
    if (checkFrameMemory) {
        checkMemory(s, estimateMemory(s, analyseNeeds(s)), limit,
                    maxMemory.empty() ? "3/4 of physical memory; raise it with --max-memory"
                                      : "--max-memory " + maxMemory);
    }
    return s;
}

} // namespace

Scene SceneOptions::load(bool checkFrameMemory, const std::vector<Override>& extra) const {
    return loadWith(*this, checkFrameMemory, [&] { return loadScene(scene, overrides(extra)); });
}

Scene SceneOptions::loadText(const std::string& text, const std::string& fileName,
                             bool checkFrameMemory) const {
    return loadWith(*this, checkFrameMemory,
                    [&] { return parseScene(text, fileName, overrides()); });
}

void requireOneSample(const Scene& scene, const std::string& what) {
    if (scene.render.samplesPerPixel != 1) {
        throw InputError(scene.file + ": render.samplesPerPixel: " + what +
                         " one sample per pixel; set it to 1 (it is " +
                         std::to_string(scene.render.samplesPerPixel) + ")");
    }
}

void requireFloat(const Scene& scene, const std::string& what) {
    if (scene.render.precision != Precision::Float) {
        throw InputError(scene.file + ": render.precision: " + what +
                         " float only; set it to \"float\" (it is \"double\")");
    }
}

void checkOutputExtension(const std::string& path, const char* ext, const char* what) {
    std::string e = std::filesystem::path(path).extension().string();
    for (char& c : e) {
        c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    }
    if (e != ext) {
        throw InputError(path + ": " + what + " must be a " + ext + " file");
    }
}

} // namespace sandref
