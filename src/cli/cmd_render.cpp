// `sandref render` and `sandref textures`.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "sandref/core/error.h"
#include "sandref/core/output_files.h"
#include "sandref/core/parallel.h"
#include "sandref/mesh/geometry.h"
#include "sandref/passes/debug_views.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/frame_output.h"
#include "sandref/texture/texture_io.h"

namespace sandref::cli {

namespace {

namespace fs = std::filesystem;

// A progress bar on stderr, redrawn at most every 100 ms from any worker thread.
class ProgressBar {
public:
    void update(double fraction) {
        const auto now = std::chrono::steady_clock::now();
        std::unique_lock lock(mMutex, std::try_to_lock);
        if (!lock.owns_lock() || (now - mLast < std::chrono::milliseconds(100) && fraction < 1.0)) {
            return;
        }
        mLast = now;
        const int width = 40;
        const int filled = static_cast<int>(fraction * width + 0.5);
        std::fprintf(stderr, "\r[%s%s] %3d%%",
                     std::string(static_cast<std::size_t>(filled), '#').c_str(),
                     std::string(static_cast<std::size_t>(width - filled), ' ').c_str(),
                     static_cast<int>(fraction * 100.0 + 0.5));
        if (fraction >= 1.0) {
            std::fputc('\n', stderr);
        }
    }

private:
    std::mutex mMutex;
    std::chrono::steady_clock::time_point mLast{};
};

void printStats(const Frame& f, const Scene& scene) {
    const RenderStats& s = f.stats;
    const raster::RasterStats& r = s.raster;
    std::fprintf(stderr,
                 "stages (ms): load %.2f  textures %.2f  setup %.2f  binning %.2f  raster %.2f  "
                 "gbuffer %.2f  lighting %.2f  post %.2f  output %.2f  total %.2f\n",
                 s.ms.load, s.ms.textures, s.ms.setup, s.ms.binning, s.ms.raster, s.ms.gbuffer,
                 s.ms.lighting, s.ms.post, s.ms.output, s.ms.total);
    std::fprintf(
        stderr,
        "triangles: in %llu  culled %llu  clipped %llu  outside %llu  degenerate %llu  "
        "dropped %llu  setup %llu  binned %llu\n",
        static_cast<unsigned long long>(r.trianglesIn), static_cast<unsigned long long>(r.culled),
        static_cast<unsigned long long>(r.clipped), static_cast<unsigned long long>(r.outside),
        static_cast<unsigned long long>(r.degenerate), static_cast<unsigned long long>(r.dropped),
        static_cast<unsigned long long>(r.setup), static_cast<unsigned long long>(r.binned));
    std::fprintf(stderr,
                 "pixels: covered %llu  shaded %llu  tiles shaded %llu  light evaluations %llu  "
                 "lights skipped %llu (culled per tile %llu)  bad normals %llu  sand %llu\n",
                 static_cast<unsigned long long>(r.pixelsCovered),
                 static_cast<unsigned long long>(s.pixelsShaded),
                 static_cast<unsigned long long>(s.tilesShaded),
                 static_cast<unsigned long long>(s.lightEvaluations),
                 static_cast<unsigned long long>(s.lightsSkipped),
                 static_cast<unsigned long long>(s.tileLightsCulled),
                 static_cast<unsigned long long>(s.badNormals),
                 static_cast<unsigned long long>(s.sandPixelsShaded));
    std::fprintf(stderr,
                 "memory (MiB): gbuffer %.1f  layers %.1f  textures %.1f (%d generated/loaded)  "
                 "threads %d\n",
                 static_cast<double>(s.gbufferBytes) / 1048576.0,
                 static_cast<double>(s.layerBufferBytes) / 1048576.0,
                 static_cast<double>(s.textureBytes) / 1048576.0, s.texturesGenerated, s.threads);
    if (!s.skippedObjStatements.empty()) {
        std::fprintf(stderr, "obj statements skipped: %s\n",
                     describeSkipped(s.skippedObjStatements).c_str());
    }
    if (s.precision == Precision::Double) {
        std::fprintf(stderr,
                     "precision: double (resolve, sampler, lighting, post; docs/accuracy.md)\n");
    }
    if (s.samplesPerPixel > 1) {
        const PixelFilter& pf = scene.render.pixelFilter;
        std::fprintf(stderr,
                     "samples: %d per pixel, %s filter; views %d (shading counts sum over them, "
                     "triangles and covered are the pixel-centre view's); sample sums %.1f MiB; "
                     "tile shadings reused %llu\n",
                     s.samplesPerPixel, pf.type == PixelFilterType::Box ? "box" : "gaussian",
                     s.viewsRendered, static_cast<double>(s.sampleSumBytes) / 1048576.0,
                     static_cast<unsigned long long>(s.tileViewsReused));
    }
}

} // namespace

Rect parseRegion(const std::string& text) {
    const std::string usage = "--region: '" + text +
                              "' is not X0,Y0,X1,Y1 (four whole numbers: the half-open pixel "
                              "rectangle, y from the top)";
    Rect r;
    int* const v[4] = {&r.x0, &r.y0, &r.x1, &r.y1};
    std::size_t at = 0;
    for (int k = 0; k < 4; ++k) {
        const std::size_t end = k < 3 ? text.find(',', at) : text.size();
        if (end == std::string::npos || end == at) {
            throw InputError(usage);
        }
        const std::string part = text.substr(at, end - at);
        if (part.find_first_not_of("0123456789") != std::string::npos || part.size() > 9) {
            throw InputError(usage);
        }
        *v[k] = std::stoi(part);
        at = end + 1;
    }
    if (r.x1 <= r.x0 || r.y1 <= r.y0) {
        throw InputError("--region: " + text + " is empty (it needs x0 < x1 and y0 < y1)");
    }
    return r;
}

void checkRegion(const Rect& r, int width, int height) {
    if (r.x0 < 0 || r.y0 < 0 || r.x1 <= r.x0 || r.y1 <= r.y0 || r.x1 > width || r.y1 > height) {
        throw InputError("--region: " + regionText(r) + " is not inside the " +
                         std::to_string(width) + "x" + std::to_string(height) +
                         " frame (it needs 0 <= x0 < x1 <= " + std::to_string(width) +
                         " and 0 <= y0 < y1 <= " + std::to_string(height) + ")");
    }
}

int runRender(const SceneOptions& so, const RenderArgs& args) {
    const std::string& exrArg = args.exr;
    const std::string& pngArg = args.png;
    const std::vector<std::string>& debugViews = args.debugViews;
    const bool stats = args.stats, quiet = args.quiet;
    // --debug-view replaces render.debugViews, validated by the loader like the key itself.
    std::vector<Override> extra;
    if (!debugViews.empty()) {
        extra.push_back({"render.debugViews", nlohmann::json(debugViews).dump(), "--debug-view"});
    }
    const Scene scene = so.load(true, extra);
    const Rect& region = args.region;
    if (!region.empty()) {
        checkRegion(region, scene.render.width, scene.render.height);
        if (!scene.render.debugViews.empty()) {
            throw InputError("--region: the debug views (--debug-view, render.debugViews) show "
                             "the whole frame; render them without --region");
        }
    }
    const std::string exr = exrArg.empty() ? fs::path(so.scene).stem().string() + ".exr" : exrArg;
    const std::string png =
        pngArg.empty() ? fs::path(exr).replace_extension(".png").string() : pngArg;
    checkOutputExtension(exr, ".exr", "the layered output (-o)");
    checkOutputExtension(png, ".png", "the preview image (--png)");
    // Both temporaries exist before the render starts: a folder that cannot take them, or two
    // names for one file, fail now. Nothing replaces an old file until both are written.
    OutputSet outs;
    const std::string exrTmp = outs.add(exr);
    const std::string pngTmp = outs.add(png);
    // The debug views beside the PNG, in the same set (docs/debug-views.md).
    std::vector<std::pair<std::string, std::string>> viewFiles; // path, temporary
    for (const DebugView& v : scene.render.debugViews) {
        const std::string path = debugViewPath(png, v);
        viewFiles.emplace_back(path, outs.add(path));
    }

    RenderOptions opts;
    opts.threads = so.threads;
    if (!region.empty()) {
        // The region's pixels, bit-identical to the full frame's: the window holds the tiles
        // the region and bloom's halo meet (docs/regions.md).
        opts.window = regionWindow(scene, region);
        opts.region = region;
    }
    ProgressBar bar;
    if (!quiet && ::isatty(STDERR_FILENO)) {
        opts.progress = [&bar](double f) { bar.update(f); };
    }
    // The debug views read the textures and visibility of the frame: kept only for them.
    PreparedFrame prepared;
    Frame frame = viewFiles.empty() ? render(scene, opts) : render(scene, opts, prepared);
    if (!quiet && !frame.stats.skippedObjStatements.empty()) {
        // One line however many there are (-q: none); --stats prints the counts again.
        std::cerr << "sandref: warning: skipped OBJ statements sandref does not read: "
                  << describeSkipped(frame.stats.skippedObjStatements) << '\n';
    }
    const auto t0 = std::chrono::steady_clock::now();
    writeExrFile(exrTmp, exr, scene, frame, region);
    writePngFile(pngTmp, png, frame, region);
    for (std::size_t k = 0; k < viewFiles.size(); ++k) {
        writeDebugViewFile(viewFiles[k].second, viewFiles[k].first,
                           makeDebugView(scene, prepared, frame, scene.render.debugViews[k]));
    }
    outs.commit();
    frame.stats.ms.output =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (stats) {
        printStats(frame, scene);
    }
    if (!quiet) {
        std::cout << "wrote " << exr << " and " << png;
        if (!viewFiles.empty()) {
            std::cout << " and " << viewFiles.size() << " debug view"
                      << (viewFiles.size() == 1 ? "" : "s") << " (" << viewFiles.front().first
                      << (viewFiles.size() == 1 ? "" : ", ...") << ")";
        }
        std::cout << " (";
        if (!region.empty()) {
            std::cout << "region " << regionText(region) << " of ";
        }
        std::cout << scene.render.width << "x" << scene.render.height << ", "
                  << frame.stats.ms.total << " ms)\n";
    }
    return kExitOk;
}

int runTextures(const SceneOptions& so, const std::string& dir) {
    const Scene scene = so.load(/*checkFrameMemory=*/false);
    const ThreadLimit limit(so.threads); // texture generation and mip filtering run in parallel
    const FrameNeeds needs = analyseNeeds(scene);
    const TextureSet set = prepareTextures(scene, needs);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) {
        throw RenderError(dir + ": cannot create folder: " + ec.message());
    }
    std::vector<ExportedTexture> list;
    for (const auto& t : set.owned) {
        list.push_back({t.get(), {}});
    }
    // Every material slot bound to each texture, with the sampler state it samples it with (the
    // samplers the resolve passes for these slots, surface.cpp).
    const auto use = [&](const Texture* tex, const Material& m, const char* slot,
                         const SamplerDesc& sd) {
        for (ExportedTexture& e : list) {
            if (tex != nullptr && e.texture == tex) {
                e.uses.push_back({m.name, slot, sd});
            }
        }
    };
    for (std::size_t i = 0; i < scene.materials.size(); ++i) {
        const Material& m = scene.materials[i];
        const MaterialTextures& mt = set.perMaterial[i];
        if (m.albedoTexture) {
            use(mt.albedo, m, "albedoTexture", m.albedoTexture->sampler);
        }
        use(mt.glitter, m, "glitter", m.glitter.sampler);
        use(mt.sparkle, m, "sparkleMap", m.sparkleMap.sampler);
        use(mt.wavy, m, "detail.wavy", m.detail.sampler);
        use(mt.small, m, "detail.small", m.detail.sampler);
    }
    exportTextures(list, dir);
    std::cout << "wrote " << list.size() << " textures to " << dir << " (manifest.json)\n";
    return kExitOk;
}

} // namespace sandref::cli
