// `sandref relight GBUFFER.exr SCENE`: the CPU lighting pass and post on a stored G-buffer, with
// the scene's camera, lights and materials (docs/relight.md).
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <optional>
#include <vector>

#include "cli_common.h"
#include "gbuffer_options.h"
#include "sandref/core/error.h"
#include "sandref/core/output_files.h"
#include "sandref/core/parallel.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/frame_output.h"
#include "sandref/passes/lighting.h"
#include "sandref/relight/geometry_check.h"

namespace sandref::cli {

namespace {

namespace fs = std::filesystem;

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

} // namespace

int runRelight(const SceneOptions& so, const std::string& gbuffer, const GBufferImportOptions& gi,
               const std::string& exrArg, const std::string& pngArg, bool stats, bool quiet) {
    const auto tStart = Clock::now();
    const std::string exr =
        exrArg.empty() ? fs::path(gbuffer).stem().string() + "-relit.exr" : exrArg;
    const std::string png =
        pngArg.empty() ? fs::path(exr).replace_extension(".png").string() : pngArg;
    checkOutputExtension(exr, ".exr", "the layered output (-o)");
    checkOutputExtension(png, ".png", "the preview image (--png)");
    for (const std::string& out : {exr, png}) {
        checkOutputPath(out);
        if (sameOutputFile(out, gbuffer)) {
            throw InputError(out + ": names the input '" + gbuffer + "'; it would be overwritten");
        }
    }
    const ThreadLimit limit(so.threads);
    OutputSet outs;
    const std::string exrTmp = outs.add(exr);
    const std::string pngTmp = outs.add(png);

    auto t0 = Clock::now();
    relight::GBufferImage image = relight::readGBufferFile(gbuffer, gi);
    const Scene scene = loadReplayScene(so, image);
    const FrameNeeds needs = analyseNeeds(scene);
    const relight::ImportedGBuffer g = relight::importGBuffer(std::move(image), scene, needs, gi);
    const double readMs = msSince(t0);

    // The geometry check before any shading: a G-buffer read in the wrong convention is bad
    // input, refused with its figures and no output written (docs/relight.md).
    std::optional<relight::GeometryCheck> check;
    if (gi.geometryCheck) {
        check = relight::checkGeometry(scene, g, gi);
        if (!check->passed()) {
            throw InputError(gbuffer + ": " + check->failure + "\n" + check->summary());
        }
    }

    Frame frame;
    frame.stats.threads = activeThreadCount();
    frame.stats.ms.load = readMs;
    frame.camera = makeCameraSetup(scene.camera, scene.render.width, scene.render.height);
    shadeFrame(scene, needs, g.view, RenderOptions{}, frame);
    frame.stats.ms.total = msSince(tStart);

    t0 = Clock::now();
    std::vector<ExrAttribute> attrs = exrAttributes(scene, frame);
    attrs.push_back({"sandref:gbufferPosition", g.positionSource()});
    if (check) {
        attrs.push_back({"sandref:geometryCheck", check->summary()});
        attrs.push_back({"sandref:geometryPositionMaxM", static_cast<float>(check->positionMax)});
        attrs.push_back({"sandref:geometryPositionP99M", static_cast<float>(check->positionP99)});
        attrs.push_back({"sandref:geometryCoverageDiffer",
                         static_cast<float>(check->pixels - check->coverageAgree)});
    }
    // The EXR and the PNG are encoded at the same time (OpenEXR compresses on its own threads
    // meanwhile); with one thread, one after the other. An error of the EXR is reported before
    // one of the PNG, whichever came first.
    std::exception_ptr failed[2];
    parallelFor(0, 2, [&](int k) {
        try {
            if (k == 0) {
                writeExrFile(exrTmp, exr, frame.layers.width, frame.layers.height,
                             exrChannels(scene, frame), attrs, frame.stats.threads,
                             scene.render.exrCompression);
            } else {
                writePngFile(pngTmp, png, frame);
            }
        } catch (...) {
            failed[k] = std::current_exception();
        }
    });
    for (const std::exception_ptr& e : failed) {
        if (e) {
            std::rethrow_exception(e);
        }
    }
    outs.commit();
    frame.stats.ms.output = msSince(t0);
    if (stats) {
        const RenderStats& s = frame.stats;
        std::fprintf(stderr,
                     "stages (ms): read %.2f  geometry check %.2f  lighting %.2f  post %.2f  "
                     "output %.2f  total %.2f\n",
                     s.ms.load, check ? check->ms : 0.0, s.ms.lighting, s.ms.post, s.ms.output,
                     msSince(tStart));
        std::fprintf(stderr,
                     "pixels: shaded %llu  tiles shaded %llu  light evaluations %llu  lights "
                     "skipped %llu  bad normals %llu  position %s  threads %d\n",
                     static_cast<unsigned long long>(s.pixelsShaded),
                     static_cast<unsigned long long>(s.tilesShaded),
                     static_cast<unsigned long long>(s.lightEvaluations),
                     static_cast<unsigned long long>(s.lightsSkipped),
                     static_cast<unsigned long long>(s.badNormals), g.positionSource().c_str(),
                     s.threads);
        if (check) {
            std::fprintf(stderr, "%s\n", check->summary().c_str());
        }
    }
    if (!quiet) {
        if (check && !stats) {
            std::cerr << check->summary() << '\n';
        }
        std::cout << "wrote " << exr << " and " << png << " (" << scene.render.width << "x"
                  << scene.render.height << ", position " << g.positionSource() << ", "
                  << msSince(tStart) << " ms)\n";
    }
    return kExitOk;
}

} // namespace sandref::cli
