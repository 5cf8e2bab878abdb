// `sandref bench --sweep`: run time against error (docs/accuracy.md, "Run time against error").
// Renders a scene at every point of a sweep (precision x samples per pixel x texture sampling, then
// thread counts and tile sizes at the baseline), times each point over several warm runs, measures
// its error against the scene's truth image (cached by the resolved scene's hash) and writes the
// points as CSV and JSON with the Pareto front of time against beauty RMSE marked. tools/plot-sweep
// plots the JSON.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include "cli_common.h"
#include "sandref/compare/compare.h"
#include "sandref/core/error.h"
#include "sandref/core/output_files.h"
#include "sandref/core/parallel.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/frame_output.h"

namespace sandref::cli {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

// One point of the sweep: the settings it overrides and what was measured.
struct Point {
    int spp = 1;
    std::string sampling;            // render.sampling value
    std::string precision = "float"; // render.precision value
    int threads = 0;                 // 0: all cores
    int tile = 0;                    // render.tileSize
    std::string axis;                // "grid", "threads" or "tile"
    double medianMs = 0.0, minMs = 0.0, maxMs = 0.0;
    struct LayerError {
        std::string layer;
        double rmse = 0.0, maxAbs = 0.0, p999 = 0.0, meanAbs = 0.0;
        double flipMean = -1.0; // beauty only; -1: not computed
    };
    std::vector<LayerError> errors;
    double relRmse = 0.0; // beauty RMSE / mean |truth beauty RGB|
    double bias = 0.0;    // mean |beauty RGB| / the truth's - 1: light lost or gained
    bool pareto = false;
    bool identicalToBaseline = true; // threads and tile points: the baseline's bits
};

std::vector<std::string> splitList(const std::string& text, const char* option) {
    std::vector<std::string> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        if (item.empty()) {
            throw InputError(std::string(option) + ": empty item in '" + text + "'");
        }
        out.push_back(item);
    }
    if (out.empty()) {
        throw InputError(std::string(option) + ": expected a comma-separated list");
    }
    return out;
}

std::vector<int> intList(const std::string& text, const char* option) {
    std::vector<int> out;
    for (const std::string& s : splitList(text, option)) {
        char* end = nullptr;
        errno = 0;
        const long v = std::strtol(s.c_str(), &end, 10);
        if (end == s.c_str() || *end != '\0' || errno != 0 || v < 0 || v > 1 << 20) {
            throw InputError(std::string(option) + ": '" + s + "' is not a count");
        }
        out.push_back(static_cast<int>(v));
    }
    return out;
}

// The beauty and layer channels of a frame as a Image (values pixel by pixel).
Image imageOf(const Scene& scene, const Frame& frame, const std::string& name) {
    Image img;
    img.file = name;
    img.width = frame.layers.width;
    img.height = frame.layers.height;
    const std::vector<ExrChannel> ch = exrChannels(scene, frame);
    for (const ExrChannel& c : ch) {
        img.channels.push_back(c.name);
    }
    const std::size_t n = img.pixels(), C = ch.size();
    img.values.resize(n * C);
    for (std::size_t k = 0; k < C; ++k) {
        const float* p = ch[k].plane;
        const auto stride = static_cast<std::size_t>(ch[k].stride);
        for (std::size_t i = 0; i < n; ++i) {
            img.values[i * C + k] = p[i * stride];
        }
    }
    return img;
}

// The layers both images hold, beauty first.
std::vector<std::string> layersOf(const Image& img) {
    std::vector<std::string> out{"beauty"};
    for (const std::string& c : img.channels) {
        const std::string l = compare::layerOf(c);
        if (std::find(out.begin(), out.end(), l) == out.end()) {
            out.push_back(l);
        }
    }
    return out;
}

void measureErrors(const Image& truth, const Image& test, Point& pt) {
    pt.errors.clear();
    for (const std::string& layer : layersOf(truth)) {
        compare::CompareOptions opt;
        opt.layers = {layer};
        opt.keepMaps = true;
        // FLIP for the beauty only: it is the perceptual figure, and the slowest one.
        opt.flip.mode = layer == "beauty" ? compare::FlipMode::Auto : compare::FlipMode::Off;
        compare::Report r;
        try {
            r = compareImages(truth, test, opt);
        } catch (const InputError&) { // no HDR-FLIP exposure range (a black image): no FLIP
            opt.flip.mode = compare::FlipMode::Off;
            r = compareImages(truth, test, opt);
        }
        const compare::LayerStats& s = r.layers.front();
        Point::LayerError e;
        e.layer = layer;
        e.rmse = s.rmse;
        e.maxAbs = s.max.error;
        e.meanAbs = s.meanAbs;
        std::vector<float> ad(r.diff.size());
        std::transform(r.diff.begin(), r.diff.end(), ad.begin(),
                       [](float d) { return std::abs(d); });
        e.p999 = compare::nearestRankQuantile(ad, 0.999);
        if (s.flip) {
            e.flipMean = s.flip->pooled.mean;
        }
        pt.errors.push_back(e);
    }
}

// Mean |value| of the truth's R, G, B: the scale of the relative RMSE.
double meanBeauty(const Image& truth) {
    double sum = 0.0;
    std::size_t n = 0;
    for (const char* c : {"R", "G", "B"}) {
        const int k = truth.channelIndex(c);
        if (k < 0) {
            continue;
        }
        for (std::size_t i = 0; i < truth.pixels(); ++i) {
            sum += static_cast<double>(
                std::abs(truth.values[i * truth.channels.size() + static_cast<std::size_t>(k)]));
            ++n;
        }
    }
    return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

// Progress on a terminal: one line rewritten in place; elsewhere one line per point.
class Progress {
public:
    explicit Progress(int total) : mTotal(total), mTty(::isatty(STDERR_FILENO) != 0) {}
    void show(int done, const std::string& what) {
        const double elapsed = std::chrono::duration<double>(Clock::now() - mStart).count();
        char since[64] = "";
        if (done > 0) {
            std::snprintf(since, sizeof since, ", %.0f s elapsed", elapsed);
        }
        if (mTty) {
            std::fprintf(stderr, "\r\033[2K[%d/%d] %s%s", done, mTotal, what.c_str(), since);
        } else {
            std::fprintf(stderr, "[%d/%d] %s%s\n", done, mTotal, what.c_str(), since);
        }
        std::fflush(stderr);
    }
    void finish() {
        if (mTty) {
            std::fputc('\n', stderr);
        }
    }

private:
    int mTotal;
    bool mTty;
    Clock::time_point mStart = Clock::now();
};

std::string describe(const Point& p) {
    return "spp " + std::to_string(p.spp) + ", " + p.sampling + ", " + p.precision + ", threads " +
           (p.threads == 0 ? std::string("all") : std::to_string(p.threads)) + ", tile " +
           std::to_string(p.tile);
}

// Marks the points no other point beats in both time and beauty RMSE (grid points only).
void markPareto(std::vector<Point>& pts) {
    for (Point& a : pts) {
        if (a.axis != "grid") {
            continue;
        }
        a.pareto = true;
        for (const Point& b : pts) {
            if (&a == &b || b.axis != "grid") {
                continue;
            }
            const double ta = a.medianMs, tb = b.medianMs;
            const double ea = a.errors.front().rmse, eb = b.errors.front().rmse;
            if (tb <= ta && eb <= ea && (tb < ta || eb < ea)) {
                a.pareto = false;
                break;
            }
        }
    }
}

std::string cacheFolder(const std::string& given) {
    if (!given.empty()) {
        return given;
    }
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x != nullptr && *x != '\0') {
        return std::string(x) + "/sandref";
    }
    if (const char* h = std::getenv("HOME"); h != nullptr && *h != '\0') {
        return std::string(h) + "/.cache/sandref";
    }
    return ".sandref-cache";
}

} // namespace

int runBenchSweep(const SceneOptions& so, const SweepOptions& sw) {
    const Scene base = so.load();
    const std::vector<int> spps = intList(sw.spp, "--sweep-spp");
    const std::vector<std::string> samplings = splitList(sw.sampling, "--sweep-sampling");
    const std::vector<std::string> precisions = splitList(sw.precision, "--sweep-precision");
    const std::vector<int> threadList = intList(sw.threads, "--sweep-threads");
    const std::vector<int> tileList = intList(sw.tiles, "--sweep-tiles");
    const std::string outDir =
        sw.out.empty() ? "sweep-" + fs::path(so.scene).stem().string() : sw.out;
    // Every point's overrides are checked before anything is rendered.
    const auto overridesFor = [&](const Point& p) {
        return std::vector<Override>{
            {"render.samplesPerPixel", std::to_string(p.spp), "--sweep-spp"},
            {"render.sampling", p.sampling, "--sweep-sampling"},
            {"render.precision", p.precision, "--sweep-precision"},
            {"render.tileSize", std::to_string(p.tile), "--sweep-tiles"},
            {"render.pixelFilter.type", "box", ""},
            {"render.outputs", R"(["beauty", "layers"])", ""}};
    };
    std::vector<Point> points;
    const auto point = [&](int spp, const std::string& sampling, int threads, int tile,
                           const char* axis, const std::string& precision) {
        Point p;
        p.spp = spp;
        p.sampling = sampling;
        p.precision = precision;
        p.threads = threads;
        p.tile = tile;
        p.axis = axis;
        return p;
    };
    const std::string baseSampling = samplings.front();
    const std::string basePrecision = precisions.front();
    for (const std::string& pr : precisions) {
        for (const int spp : spps) {
            for (const std::string& s : samplings) {
                points.push_back(point(spp, s, so.threads, base.render.tileSize, "grid", pr));
            }
        }
    }
    for (const int t : threadList) {
        points.push_back(point(1, baseSampling, t, base.render.tileSize, "threads", basePrecision));
    }
    for (const int t : tileList) {
        points.push_back(point(1, baseSampling, so.threads, t, "tile", basePrecision));
    }
    // Loaded once here, so a bad value fails before anything is rendered.
    std::vector<Scene> scenes;
    scenes.reserve(points.size());
    for (const Point& p : points) {
        scenes.push_back(so.load(true, overridesFor(p)));
        if (p.threads > kMaxThreads) {
            throw InputError("--sweep-threads: " + std::to_string(p.threads) + " is more than " +
                             std::to_string(kMaxThreads));
        }
    }

    std::error_code ec;
    fs::create_directories(outDir, ec);
    if (ec || !fs::is_directory(outDir)) {
        throw InputError(outDir + ": cannot create the sweep's output folder");
    }

    Progress progress(static_cast<int>(points.size()) + 1);
    // The truth: the scene's own sampling at truthSpp samples, box filter, in double (the truth
    // preset, docs/accuracy.md), cached under the hash of its resolved scene and the version.
    const Scene truthScene =
        so.load(true, {{"render.samplesPerPixel", std::to_string(sw.truthSpp), "--truth-spp"},
                       {"render.pixelFilter.type", "box", ""},
                       {"render.precision", "double", ""},
                       {"render.outputs", R"(["beauty", "layers"])", ""}});
    const std::string key = renderKey(truthScene).substr(0, 24);
    const std::string cache = cacheFolder(sw.cache);
    const std::string truthFile = cache + "/truth-" + key + ".exr";
    Image truth;
    bool cached = false;
    if (fs::is_regular_file(truthFile)) {
        progress.show(0, "truth: cached " + truthFile);
        truth = readImage(truthFile);
        cached = true;
    } else {
        progress.show(0, "truth: rendering " + std::to_string(sw.truthSpp) + " samples per pixel");
        RenderOptions ro;
        ro.threads = so.threads;
        const Frame f = render(truthScene, ro);
        truth = imageOf(truthScene, f, truthFile);
        // The cache is an optimisation: a folder that cannot be made or written is not fatal.
        fs::create_directories(cache, ec);
        try {
            if (ec) {
                throw RenderError(cache + ": " + ec.message());
            }
            writeExr(truthFile, truthScene, f);
        } catch (const RenderError& e) {
            progress.finish();
            std::fprintf(stderr, "sandref: warning: the truth image is not cached: %s\n", e.what());
        }
    }
    const double scale = meanBeauty(truth);

    std::vector<float> baselineBeauty;
    for (std::size_t k = 0; k < points.size(); ++k) {
        Point& p = points[k];
        const Scene& scene = scenes[k];
        progress.show(static_cast<int>(k) + 1, describe(p));
        const ThreadLimit limit(p.threads);
        RenderStats coldStats;
        PreparedFrame pf = prepareFrame(scene, coldStats);
        Frame f = renderPrepared(scene, pf, RenderOptions{}, coldStats);
        std::vector<double> times;
        for (int r = 0; r < sw.runs; ++r) {
            RenderStats st;
            const auto t0 = Clock::now();
            pf = prepareFrame(scene, st, std::move(pf));
            f = renderPrepared(scene, pf, RenderOptions{}, st, std::move(f));
            times.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        }
        std::sort(times.begin(), times.end());
        const std::size_t n = times.size();
        p.medianMs = n % 2 ? times[n / 2] : 0.5 * (times[n / 2 - 1] + times[n / 2]);
        p.minMs = times.front();
        p.maxMs = times.back();
        p.threads = activeThreadCount();
        const Image test = imageOf(scene, f, "point");
        measureErrors(truth, test, p);
        p.relRmse = scale > 0.0 ? p.errors.front().rmse / scale : 0.0;
        p.bias = scale > 0.0 ? meanBeauty(test) / scale - 1.0 : 0.0;
        // The baseline of the thread and tile points: the grid's 1-sample point with the first
        // sampling, else the first of those points.
        const bool baseline =
            p.spp == 1 && p.sampling == baseSampling && p.precision == basePrecision;
        if (baselineBeauty.empty() && baseline) {
            baselineBeauty.assign(f.layers.beauty.begin(), f.layers.beauty.end());
        } else if (p.axis != "grid") {
            p.identicalToBaseline = baselineBeauty.size() == f.layers.beauty.size() &&
                                    std::memcmp(baselineBeauty.data(), f.layers.beauty.data(),
                                                baselineBeauty.size() * sizeof(float)) == 0;
        }
    }
    progress.finish();
    markPareto(points);

    // CSV: one row per point and layer. JSON: the same, nested, with the sweep's settings.
    OutputSet outs;
    const std::string csvPath = outDir + "/sweep.csv", jsonPath = outDir + "/sweep.json";
    const std::string csvTmp = outs.add(csvPath), jsonTmp = outs.add(jsonPath);
    {
        std::ofstream csv(csvTmp);
        csv << "axis,spp,sampling,precision,filter,threads,tile,runs,time_ms_median,time_ms_min,"
               "time_ms_max,layer,rmse,max_abs,p99_9_abs,mean_abs,flip_mean,rel_rmse_beauty,"
               "bias_beauty,pareto,identical_to_baseline\n";
        char buf[512];
        for (const Point& p : points) {
            for (const Point::LayerError& e : p.errors) {
                std::snprintf(buf, sizeof buf,
                              "%s,%d,%s,%s,box,%d,%d,%d,%.3f,%.3f,%.3f,%s,%.6g,%.6g,%.6g,%.6g,"
                              "%s,%.6g,%.6g,%d,%d\n",
                              p.axis.c_str(), p.spp, p.sampling.c_str(), p.precision.c_str(),
                              p.threads, p.tile, sw.runs, p.medianMs, p.minMs, p.maxMs,
                              e.layer.c_str(), e.rmse, e.maxAbs, e.p999, e.meanAbs,
                              e.flipMean >= 0.0 ? std::to_string(e.flipMean).c_str() : "",
                              p.relRmse, p.bias, p.pareto ? 1 : 0, p.identicalToBaseline ? 1 : 0);
                csv << buf;
            }
        }
        if (!csv.flush()) {
            throw RenderError(csvPath + ": write failed");
        }
    }
    {
        nlohmann::json j;
        j["scene"] = base.file;
        j["sceneSha256"] = base.sha256;
        j["width"] = base.render.width;
        j["height"] = base.render.height;
        j["runs"] = sw.runs;
        j["truth"] = {{"samplesPerPixel", sw.truthSpp},
                      {"filter", "box"},
                      {"precision", "double"},
                      {"file", truthFile},
                      {"cached", cached},
                      {"meanBeauty", scale}};
        nlohmann::json pts = nlohmann::json::array();
        for (const Point& p : points) {
            nlohmann::json e = nlohmann::json::object();
            for (const Point::LayerError& l : p.errors) {
                e[l.layer] = {{"rmse", l.rmse},
                              {"maxAbs", l.maxAbs},
                              {"p999Abs", l.p999},
                              {"meanAbs", l.meanAbs}};
                if (l.flipMean >= 0.0) {
                    e[l.layer]["flipMean"] = l.flipMean;
                }
            }
            pts.push_back({{"axis", p.axis},
                           {"samplesPerPixel", p.spp},
                           {"sampling", p.sampling},
                           {"precision", p.precision},
                           {"threads", p.threads},
                           {"tileSize", p.tile},
                           {"timeMs", {{"median", p.medianMs}, {"min", p.minMs}, {"max", p.maxMs}}},
                           {"relRmseBeauty", p.relRmse},
                           {"biasBeauty", p.bias},
                           {"pareto", p.pareto},
                           {"identicalToBaseline", p.identicalToBaseline},
                           {"errors", e}});
        }
        j["points"] = pts;
        std::ofstream js(jsonTmp);
        js << j.dump(2) << '\n';
        if (!js.flush()) {
            throw RenderError(jsonPath + ": write failed");
        }
    }
    outs.commit();

    std::printf("%-8s %5s %-12s %-6s %7s %5s %10s %10s %9s %9s %8s %s\n", "axis", "spp", "sampling",
                "prec", "threads", "tile", "median ms", "RMSE", "rel RMSE", "FLIP", "bias", "");
    for (const Point& p : points) {
        const Point::LayerError& b = p.errors.front();
        std::printf("%-8s %5d %-12s %-6s %7d %5d %10.1f %10.4g %8.2f%% %9.4f %+7.2f%% %s\n",
                    p.axis.c_str(), p.spp, p.sampling.c_str(), p.precision.c_str(), p.threads,
                    p.tile, p.medianMs, b.rmse, 100.0 * p.relRmse, b.flipMean, 100.0 * p.bias,
                    p.pareto ? "pareto" : (!p.identicalToBaseline ? "DIFFERS" : ""));
    }
    std::printf("wrote %s and %s (plot: tools/plot-sweep %s)\n", csvPath.c_str(), jsonPath.c_str(),
                jsonPath.c_str());
    // A thread count or tile size that changes the image breaks the determinism promise.
    for (const Point& p : points) {
        if (!p.identicalToBaseline) {
            std::fprintf(stderr, "sandref: error: %s: the image differs from the baseline's\n",
                         describe(p).c_str());
            return kExitRenderFailure;
        }
    }
    return kExitOk;
}

} // namespace sandref::cli
