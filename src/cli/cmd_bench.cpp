// `sandref bench`: renders in memory several times and prints the median of each stage.
#include <algorithm>
#include <cstdio>
#include <vector>

#include <sys/resource.h>

#include "cli_common.h"
#include "sandref/core/parallel.h"
#include "sandref/core/simd.h"
#include "sandref/passes/frame.h"

namespace sandref::cli {

namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

} // namespace

int runBench(const SceneOptions& so, int runs, bool noLightCulling) {
    const Scene scene = so.load();
    // renderPrepared leaves the thread count to its caller: one limit for every run.
    const ThreadLimit limit(so.threads);
    RenderOptions opts;
    opts.cullLightsPerTile = !noLightCulling;
    // Cold: one frame into fresh memory (what a single `sandref render` pays).
    RenderStats coldStats;
    PreparedFrame pf = prepareFrame(scene, coldStats);
    Frame f = renderPrepared(scene, pf, opts, coldStats);
    const StageTimes cold = f.stats.ms;
    // Warm: later frames reuse the buffers of the previous one, as an interactive or batch
    // user would; these are the figures the performance goals refer to.
    std::vector<double> load, tex, setup, bin, rast, gbuf, light, post, total, gpass;
    RenderStats last;
    for (int i = 0; i < runs; ++i) {
        RenderStats st;
        pf = prepareFrame(scene, st, std::move(pf));
        f = renderPrepared(scene, pf, opts, st, std::move(f));
        const StageTimes& m = f.stats.ms;
        load.push_back(m.load);
        tex.push_back(m.textures);
        setup.push_back(m.setup);
        bin.push_back(m.binning);
        rast.push_back(m.raster);
        gbuf.push_back(m.gbuffer);
        light.push_back(m.lighting);
        post.push_back(m.post);
        total.push_back(m.total);
        gpass.push_back(m.setup + m.binning + m.raster + m.gbuffer);
        last = f.stats;
    }
    const double g = median(gpass);
    std::printf("cold frame ms: setup+binning+raster %.2f  gbuffer-resolve %.2f  lighting %.2f  "
                "post %.2f  total %.2f\n",
                cold.setup + cold.binning + cold.raster, cold.gbuffer, cold.lighting, cold.post,
                cold.total);
    std::printf("scene %s  %dx%d  threads %d  runs %d  triangles %llu (setup %llu, binned %llu)\n",
                scene.file.c_str(), scene.render.width, scene.render.height, last.threads, runs,
                static_cast<unsigned long long>(last.raster.trianglesIn),
                static_cast<unsigned long long>(last.raster.setup),
                static_cast<unsigned long long>(last.raster.binned));
    std::printf("warm median ms: load %.2f  textures %.2f  setup %.2f  binning %.2f  raster %.2f  "
                "gbuffer-resolve %.2f  lighting %.2f  post %.2f  total %.2f\n",
                median(load), median(tex), median(setup), median(bin), median(rast), median(gbuf),
                median(light), median(post), median(total));
    std::printf("geometry pass (setup+binning+raster+resolve) %.2f ms  %.1f Mtriangles/s  "
                "pixels shaded %llu\n",
                g, static_cast<double>(last.raster.trianglesIn) / (g * 1e3),
                static_cast<unsigned long long>(last.pixelsShaded));
    // The process's peak resident memory: the cold frame's buffers, reused by the warm ones.
    rusage ru{};
    ::getrusage(RUSAGE_SELF, &ru);
    std::printf("peak memory %.1f MiB  simd %s\n", static_cast<double>(ru.ru_maxrss) / 1024.0,
                activeSimdTarget().c_str());
    return kExitOk;
}

} // namespace sandref::cli
