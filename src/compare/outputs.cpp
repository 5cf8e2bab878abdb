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
    j["rule"] = t.rule == ValueRule::Row ? "row" : "idiff";
    j["inrow-mean"] = t.inrowMean ? num(*t.inrowMean) : ordered_json(nullptr);
    if (t.where) {
        j["where"] = {{"channel", t.where->channel},
                      {"atLeast", t.where->atLeast},
                      {"fail", t.where->fail},
                      {"failrelative", t.where->failrelative}};
    } else {
        j["where"] = nullptr;
    }
    return j;
}

ordered_json valueJson(const ValueAt& v) {
    return {{"error", num(v.error)},
            {"x", v.x},
            {"y", v.y},
            {"channel", v.channel},
            {"ref", num(static_cast<double>(v.ref))},
            {"test", num(static_cast<double>(v.test))}};
}

ordered_json regionsJson(const RegionSummary& r) {
    ordered_json j;
    j["failingPixels"] = r.failingPixels;
    j["regions"] = r.regions;
    j["isolated"] = r.isolated;
    j["inAreas"] = r.inAreas;
    j["largest"] = r.largest;
    ordered_json top = ordered_json::array();
    for (const Region& g : r.top) {
        top.push_back({{"pixels", g.pixels},
                       {"box", {g.x0, g.y0, g.x1, g.y1}},
                       {"worst", valueJson(g.worst)},
                       {"typical", valueJson(g.typical)},
                       {"probe", g.probe}});
    }
    j["top"] = top;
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
    j["max"] = valueJson(s.max);
    j["nan"] = {{"ref", s.nanRef}, {"test", s.nanTest}};
    j["inf"] = {{"ref", s.infRef}, {"test", s.infTest}};
    j["failed"] = s.failed;
    j["failedFraction"] =
        s.values ? static_cast<double>(s.failed) / static_cast<double>(s.values) : 0.0;
    j["meanAbsWithin"] = s.meanAbsWithin;
    j["within"] = s.within;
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
    j["regions"] = s.regions ? regionsJson(*s.regions) : ordered_json(nullptr);
    j["reasons"] = s.reasons;
    j["notes"] = s.notes;
    return j;
}

std::string gfmt(double v) {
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
    j["version"] = 2;
    j["reference"] = r.ref;
    j["test"] = r.test;
    j["width"] = r.width;
    j["height"] = r.height;
    j["status"] = statusName(r.status);
    j["profile"] = r.profile.empty() ? ordered_json(nullptr) : ordered_json(r.profile);
    j["rule"] = r.rule;
    j["covered"] = r.covered;
    j["coverageDiffers"] =
        r.coverageDiffers ? ordered_json(*r.coverageDiffers) : ordered_json(nullptr);
    j["overall"] = statsJson(r.overall, false);
    ordered_json layers = ordered_json::array();
    for (const LayerStats& l : r.layers) {
        layers.push_back(statsJson(l, true));
    }
    j["layers"] = layers;
    ordered_json worst = ordered_json::array();
    for (const WorstPixel& w : r.worst) {
        ordered_json wj;
        wj["x"] = w.x;
        wj["y"] = w.y;
        wj["error"] = num(w.error);
        wj["layer"] = w.layer;
        wj["channel"] = w.channel;
        wj["fails"] = w.fails;
        ordered_json values = ordered_json::object();
        for (const WorstValue& v : w.values) {
            values[v.channel] = {{"layer", v.layer},
                                 {"ref", num(static_cast<double>(v.ref))},
                                 {"test", num(static_cast<double>(v.test))}};
        }
        wj["values"] = values;
        wj["probe"] = w.probe;
        worst.push_back(wj);
    }
    j["worst"] = worst;
    return j.dump(2) + "\n";
}

std::string reportTable(const Report& r) {
    std::ostringstream o;
    char line[512];
    // Where it fails first: the largest region of each failing layer.
    if (!r.profile.empty()) {
        o << "profile " << r.rule << '\n';
    }
    for (const LayerStats& l : r.layers) {
        if (!l.regions || l.regions->top.empty()) {
            continue;
        }
        const RegionSummary& rs = *l.regions;
        const Region& g = rs.top.front();
        std::snprintf(line, sizeof line,
                      "%s: largest region %zu px, box (%d,%d)-(%d,%d), worst (%d,%d) %s |d| %s; "
                      "%zu failing px in %zu regions, %zu isolated, %zu in areas\n",
                      l.name.c_str(), g.pixels, g.x0, g.y0, g.x1, g.y1, g.worst.x, g.worst.y,
                      g.worst.channel.c_str(), gfmt(g.worst.error).c_str(), rs.failingPixels,
                      rs.regions, rs.isolated, rs.inAreas);
        o << line;
        // An area of a failing layer (a term bug's signature, not a texel flip): where to look.
        if (g.pixels >= 2 && l.status == Status::Fail) {
            o << "  typical (" << g.typical.x << "," << g.typical.y << ") " << g.typical.channel
              << " |d| " << gfmt(g.typical.error) << ": " << g.probe << "\n";
        }
    }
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
        const std::string flip = s.flip ? gfmt(s.flip->pooled.mean) : "-";
        std::snprintf(line, sizeof line, "%-12s %10zu %10s %10s %10s %-22s %8s %8s  %s\n",
                      s.name.c_str(), s.values, gfmt(s.meanAbs).c_str(), gfmt(s.rmse).c_str(),
                      gfmt(s.max.error).c_str(), at.c_str(), gfmt(pct).c_str(), flip.c_str(),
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
    if (r.coverageDiffers && r.status == Status::Fail) {
        for (const std::string& why : r.overall.reasons) {
            if (why.rfind("coverage:", 0) == 0) {
                o << "fail: " << why << '\n';
            }
        }
    }
    o << statusName(r.status) << '\n';
    return o.str();
}

} // namespace sandref::compare
