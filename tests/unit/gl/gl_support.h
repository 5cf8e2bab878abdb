// What the GL port's tests share (test_gl.cpp, test_gl_renders.cpp): the process's GL context
// (and the skip when there is none), the shipped scenes at 160x90, frames as images for the
// comparison, and running sandref or sandref-gl in a folder.
#pragma once

#include <array>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "sandref/compare/agreement.h"
#include "sandref/gl/context.h"
#include "sandref/image/image.h"
#include "sandref/passes/frame_output.h"
#include "sandref/scene/needs.h"
#include "sandref/scene/scene_loader.h"
#include "support/cli.h"

namespace sandref::test::glfiles {

// The process's context, started once; null with the reason when EGL or GL 4.5 is missing.
inline gl::Context* context(std::string& why) {
    static std::unique_ptr<gl::Context> ctx;
    static std::string reason;
    static bool tried = false;
    if (!tried) {
        tried = true;
        try {
            ctx = std::make_unique<gl::Context>();
        } catch (const gl::GlUnavailable& e) {
            reason = e.what();
        }
    }
    why = reason;
    return ctx.get();
}

#define SANDREF_REQUIRE_GL(ctx)                                                                    \
    std::string glWhy;                                                                             \
    gl::Context* ctx = context(glWhy);                                                             \
    if (ctx == nullptr) {                                                                          \
        std::cout << "SANDREF_GL_SKIP: " << glWhy << std::endl;                                    \
        return;                                                                                    \
    }

inline const std::array<const char*, 5> kScenes = {"dunes", "snow", "night", "all-layers",
                                                   "pillar"};

inline std::string scenePath(const std::string& name) {
    return test::kSource + "/scenes/" + name + ".json";
}

// Small frames for CI: 160x90 (an even height, so quads pair the same rows either way).
inline std::vector<Override> smallSize() {
    return {{"render.width", "160", ""}, {"render.height", "90", ""}};
}

// The full-render convention of spec §12.3: llvmpipe builds its attribute planes from the
// unsnapped vertices, so the reference renders with render.interpolation = unsnapped.
inline std::vector<Override> withSampling(const std::string& sampling) {
    std::vector<Override> ov = smallSize();
    ov.push_back({"render.sampling", sampling, ""});
    return ov;
}

inline Image toImage(const std::string& name, int w, int h,
                     const std::vector<ExrChannel>& channels) {
    Image img;
    img.file = name;
    img.width = w;
    img.height = h;
    for (const ExrChannel& c : channels) {
        img.channels.push_back(c.name);
    }
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    img.values.resize(n * channels.size());
    for (std::size_t p = 0; p < n; ++p) {
        for (std::size_t c = 0; c < channels.size(); ++c) {
            img.values[p * channels.size() + c] =
                channels[c].plane[p * static_cast<std::size_t>(channels[c].stride)];
        }
    }
    return img;
}

inline Image frameImage(const std::string& name, const Scene& scene, const Frame& f) {
    return toImage(name, scene.render.width, scene.render.height, exrChannels(scene, f));
}

// Whether a sand material of the scene has an ocean or sparkle lobe exponent above 64 (spec
// §12.3: those layers then take the loose row).
inline bool highOceanSparkle(const Scene& scene) {
    bool high = false;
    for (const ShadingParams& sp : analyseNeeds(scene).shading) {
        high |= sp.sand && ((sp.ocean.enabled && sp.ocean.exponent > 64.0f) ||
                            (sp.sparkle.enabled && sp.sparkle.exponent > 64.0f));
    }
    return high;
}

inline void printAgreement(const std::string& what, const compare::Agreement& a) {
    std::printf("%s: coverage differs in %zu of %zu pixels\n", what.c_str(), a.coverageDiffers,
                a.pixels);
    for (const compare::LayerAgreement& l : a.layers) {
        std::printf("  %-8s %.4f %% beyond tolerance, max |d| %.3g, mean |d| %.3g, over the rest "
                    "%.3g\n",
                    l.name.c_str(), 100.0 * l.outlierFraction(), l.maxAbs, l.meanAbs,
                    l.meanAbsInliers);
    }
}

// Runs `sandref-gl <args>` (or, with `cpu`, `sandref <args>`) through the shell in `dir`;
// returns the exit status.
inline int runTool(bool cpu, const std::string& args, const std::filesystem::path& dir) {
    const std::string cmd = "cd " + dir.string() + " && " +
                            std::string(cpu ? SANDREF_CLI : SANDREF_GL_CLI) + " " + args +
                            " >out.txt 2>err.txt </dev/null";
    const int raw = std::system(cmd.c_str());
    const int status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    if (status != 0) {
        std::cout << args << ": status " << status << "\n" << test::slurp(dir / "err.txt");
    }
    return status;
}

} // namespace sandref::test::glfiles
