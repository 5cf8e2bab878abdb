// The comparison's outputs: the signed-difference EXR, the JSON report and the table (heat maps
// are heatmap.cpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sandref/compare/compare.h"
#include "sandref/image/image_files.h"

namespace sandref::compare {

namespace {

using nlohmann::ordered_json;

ordered_json num(double v) {
    return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr);
}

ordered_json thresholdsJson(const Thresholds& t) {
    ordered_json j;
    j["fail"] = num(t.fail);
    j["failrelative"] = num(t.failrelative);
    j["failpercent"] = num(t.failpercent);
    j["hardfail"] = num(t.hardfail);
    j["warn"] = num(t.warn);
    j["warnrelative"] = num(t.warnrelative);
    j["warnpercent"] = num(t.warnpercent);
    j["hardwarn"] = num(t.hardwarn);
    j["hardscale"] = t.hardScalesWithReference;
    j["shift"] = t.shift;
    j["flip-mean"] = t.flipMean ? num(*t.flipMean) : ordered_json(nullptr);
    j["flip-max"] = t.flipMax ? num(*t.flipMax) : ordered_json(nullptr);
    return j;
}

ordered_json statsJson(const LayerStats& s, bool withThresholds) {
    ordered_json j;
    j["name"] = s.name;
    j["channels"] = s.channels;
    if (withThresholds) {
        j["testChannels"] = s.testChannels;
    }
    j["status"] = statusName(s.status);
    j["values"] = s.values;
    j["meanAbsError"] = s.meanAbs;
    j["rmse"] = s.rmse;
    j["psnr"] = s.psnr ? num(*s.psnr) : ordered_json(nullptr);
    j["max"] = {{"error", s.max.error},
                {"x", s.max.x},
                {"y", s.max.y},
                {"channel", s.max.channel},
                {"ref", num(static_cast<double>(s.max.ref))},
                {"test", num(static_cast<double>(s.max.test))}};
    j["nan"] = {{"ref", s.nanRef}, {"test", s.nanTest}};
    j["inf"] = {{"ref", s.infRef}, {"test", s.infTest}};
    j["failed"] = s.failed;
    j["failedFraction"] =
        s.values ? static_cast<double>(s.failed) / static_cast<double>(s.values) : 0.0;
    j["warned"] = s.warned;
    j["hardFailed"] = s.hardFailed;
    if (s.flip) {
        const FlipStats& f = *s.flip;
        ordered_json fj;
        fj["mode"] = f.hdr ? "hdr" : "ldr";
        fj["mean"] = f.pooled.mean;
        fj["weightedMedian"] = f.pooled.weightedMedian;
        fj["weightedQ1"] = f.pooled.weightedQ1;
        fj["weightedQ3"] = f.pooled.weightedQ3;
        fj["min"] = f.pooled.min;
        fj["max"] = f.pooled.max;
        if (f.hdr) {
            fj["exposure"] = {
                {"start", f.range.start}, {"stop", f.range.stop}, {"count", f.range.count}};
        }
        j["flip"] = fj;
    } else {
        j["flip"] = nullptr;
    }
    if (withThresholds) {
        j["thresholds"] = thresholdsJson(s.thresholds);
    }
    j["reasons"] = s.reasons;
    j["notes"] = s.notes;
    return j;
}

std::string g(double v) {
    if (std::isinf(v)) {
        return "inf";
    }
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return b;
}

} // namespace

void writeDiffExr(const std::string& file, const std::string& display, const Report& r) {
    const int n = static_cast<int>(r.diffChannels.size());
    std::vector<ExrChannel> ch;
    for (int c = 0; c < n; ++c) {
        ch.push_back({r.diffChannels[static_cast<std::size_t>(c)], r.diff.data() + c, n});
    }
    const ExrAttribute attrs[1] = {{"sandref:diff", std::string("test - reference")}};
    writeExrFile(file, display, r.width, r.height, ch, attrs, 1);
}

std::string reportJson(const Report& r) {
    ordered_json j;
    j["format"] = "sandref-diff";
    j["version"] = 1;
    j["reference"] = r.ref;
    j["test"] = r.test;
    j["width"] = r.width;
    j["height"] = r.height;
    j["status"] = statusName(r.status);
    j["overall"] = statsJson(r.overall, false);
    ordered_json layers = ordered_json::array();
    for (const LayerStats& l : r.layers) {
        layers.push_back(statsJson(l, true));
    }
    j["layers"] = layers;
    return j.dump(2) + "\n";
}

std::string reportTable(const Report& r) {
    std::ostringstream o;
    char line[256];
    std::snprintf(line, sizeof line, "%-12s %10s %10s %10s %10s %-22s %8s %8s  %s\n", "layer",
                  "values", "mean|d|", "rmse", "max|d|", "at (x,y) channel", "fail %", "FLIP",
                  "status");
    o << line;
    auto row = [&](const LayerStats& s) {
        const std::string at = s.max.x < 0 ? "-"
                                           : "(" + std::to_string(s.max.x) + "," +
                                                 std::to_string(s.max.y) + ") " + s.max.channel;
        const double pct =
            s.values ? 100.0 * static_cast<double>(s.failed) / static_cast<double>(s.values) : 0.0;
        const std::string flip = s.flip ? g(s.flip->pooled.mean) : "-";
        std::snprintf(line, sizeof line, "%-12s %10zu %10s %10s %10s %-22s %8s %8s  %s\n",
                      s.name.c_str(), s.values, g(s.meanAbs).c_str(), g(s.rmse).c_str(),
                      g(s.max.error).c_str(), at.c_str(), g(pct).c_str(), flip.c_str(),
                      statusName(s.status));
        o << line;
    };
    for (const LayerStats& l : r.layers) {
        row(l);
    }
    row(r.overall);
    for (const LayerStats& l : r.layers) {
        for (const std::string& n : l.notes) {
            o << "note: " << l.name << ": " << n << '\n';
        }
    }
    for (const LayerStats& l : r.layers) {
        for (const std::string& why : l.reasons) {
            o << (l.status == Status::Fail ? "fail: " : "warning: ") << l.name << ": " << why
              << '\n';
        }
    }
    o << statusName(r.status) << '\n';
    return o.str();
}

} // namespace sandref::compare
