// `sandref diff`'s heat maps, HTML report and JUnit XML (diff_outputs.h).
#include "diff_outputs.h"

#include <cctype>
#include <filesystem>
#include <system_error>

#include "sandref/compare/heatmap.h"
#include "sandref/compare/report_html.h"
#include "sandref/core/error.h"

namespace sandref::cli {

namespace fs = std::filesystem;

namespace {

std::string lowerExtension(const std::string& path) {
    const auto dot = path.rfind('.');
    const auto slash = path.rfind('/');
    std::string e = dot == std::string::npos || (slash != std::string::npos && dot < slash)
                        ? ""
                        : path.substr(dot);
    for (char& c : e) {
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    return e;
}

// "maps/h.png" -> "maps/h.colorbar.png": the colour bar beside a map.
std::string colorBarPath(const std::string& map) {
    return map.substr(0, map.size() - lowerExtension(map).size()) + ".colorbar.png";
}

// A layer name as a file name: characters other than letters, digits, '.', '-' and '_' become
// '_' (a layer is named by its channels, which a foreign file may spell with anything).
std::string fileNameOf(const std::string& layer) {
    std::string s = layer.empty() ? std::string("_") : layer;
    for (char& c : s) {
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != '_') {
            c = '_';
        }
    }
    return s == "." || s == ".." ? "_" + s : s;
}

void writeMap(const std::string& tmp, const std::string& display, const char* what,
              const compare::RgbImage& img, const compare::MapScale& s) {
    compare::writeMapPng(tmp, display, what, img, s.top, s.describe());
}

} // namespace

void checkExtension(const std::string& path, const char* ext, const char* what) {
    if (lowerExtension(path) != ext) {
        throw InputError(path + ": " + what + " must be a " + ext + " file");
    }
}

void addDiffOutputOptions(CLI::App& d, DiffOutputArgs& a) {
    d.add_option("--heatmap", a.heatmap,
                 "PNG heat map of the largest |test - ref| per pixel (colour bar beside it)");
    d.add_option("--heatmap-max", a.heatmapMax,
                 "Error at the top of the heat maps (default: the 99th percentile of the failing "
                 "pixels)")
        ->check(CLI::NonNegativeNumber);
    d.add_option("--flip-map", a.flipMap,
                 "PNG heat map of FLIP (beauty, else the first colour layer)");
    d.add_option("--heatmap-dir", a.heatmapDir,
                 "Folder for one heat map and one signed map per layer (created if missing)");
    d.add_option("--html", a.html, "Self-contained HTML report (images inline)");
    d.add_option("--junit", a.junit, "JUnit XML report, one testcase per layer");
}

DiffOutputs::DiffOutputs(const DiffOutputArgs& a, const std::string& ref, const std::string& test,
                         bool flipOff)
    : mArgs(a), mRef(ref), mTest(test) {
    if (!a.flipMap.empty() && flipOff) {
        throw InputError("--flip-map " + a.flipMap + ": FLIP is off (--flip off)");
    }
    struct Out {
        std::string path;
        const char* ext;
        const char* what;
    };
    const Out outs[] = {{a.heatmap, ".png", "the heat map (--heatmap)"},
                        {a.heatmap.empty() ? "" : colorBarPath(a.heatmap), ".png", "colour bar"},
                        {a.flipMap, ".png", "the FLIP map (--flip-map)"},
                        {a.flipMap.empty() ? "" : colorBarPath(a.flipMap), ".png", "colour bar"},
                        {a.html, ".html", "the HTML report (--html)"},
                        {a.junit, ".xml", "the JUnit report (--junit)"}};
    for (const Out& o : outs) {
        if (o.path.empty()) {
            continue;
        }
        checkExtension(o.path, o.ext, o.what);
        checkOutputPath(o.path);
        for (const std::string& in : {ref, test}) {
            if (sameOutputFile(o.path, in)) {
                throw InputError(o.path + ": names the input '" + in +
                                 "'; it would be overwritten");
            }
        }
    }
    if (!a.heatmapDir.empty()) {
        std::error_code ec;
        const fs::path dir(a.heatmapDir);
        if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
            throw InputError(a.heatmapDir + ": --heatmap-dir names a file, not a folder");
        }
        if (!fs::exists(dir, ec)) {
            checkOutputPath(a.heatmapDir); // its parent must exist
        }
    }
}

DiffOutputs::~DiffOutputs() {
    if (!mCommitted && !mCreatedDir.empty()) {
        std::error_code ec;
        fs::remove(mCreatedDir, ec); // only when empty: the set removed its temporaries
    }
}

bool DiffOutputs::needsDiff() const noexcept {
    return !mArgs.heatmapDir.empty(); // its per-layer maps read Report::diff
}

bool DiffOutputs::needsMaps() const noexcept {
    return !mArgs.heatmap.empty() || !mArgs.flipMap.empty() || !mArgs.heatmapDir.empty() ||
           !mArgs.html.empty();
}

void DiffOutputs::reserveChecked(OutputSet& set, const std::string& path, std::string& tmp) {
    for (const std::string& in : {mRef, mTest}) {
        if (sameOutputFile(path, in)) {
            throw InputError(path + ": names the input '" + in + "'; it would be overwritten");
        }
    }
    tmp = set.add(path);
}

void DiffOutputs::write(OutputSet& set, const compare::Report& r, const Image& ref,
                        const Image& test) {
    using namespace compare;
    const DiffOutputArgs& a = mArgs;
    if (!a.flipMap.empty() && r.flipMap.empty()) {
        throw InputError(a.flipMap + ": no FLIP map: no compared layer has R, G and B channels "
                                     "with FLIP computed");
    }
    auto scaleOf = [&](const std::vector<float>& values, const std::vector<std::uint8_t>& mask) {
        MapScale s;
        if (a.heatmapMax > 0.0) {
            s.top = a.heatmapMax;
            s.given = true;
        } else {
            s = robustScale(values, mask);
        }
        return s;
    };
    std::string tmp;
    if (!a.heatmap.empty()) {
        const MapScale s = scaleOf(r.errorMap, anyLayerFails(r));
        reserveChecked(set, a.heatmap, tmp);
        writeMap(tmp, a.heatmap, "heat map", heatmapImage(r.errorMap, r.width, r.height, s.top), s);
        const std::string bar = colorBarPath(a.heatmap);
        reserveChecked(set, bar, tmp);
        writeMap(tmp, bar, "colour bar", colorBarImage(s.top, false), s);
    }
    if (!a.flipMap.empty()) {
        MapScale unit;
        unit.given = true;
        reserveChecked(set, a.flipMap, tmp);
        writeMap(tmp, a.flipMap, "FLIP map", heatmapImage(r.flipMap, r.width, r.height, 1.0), unit);
        const std::string bar = colorBarPath(a.flipMap);
        reserveChecked(set, bar, tmp);
        writeMap(tmp, bar, "colour bar", colorBarImage(1.0, false), unit);
    }
    if (!a.heatmapDir.empty()) {
        std::error_code ec;
        if (!fs::exists(a.heatmapDir, ec)) {
            if (!fs::create_directory(a.heatmapDir, ec)) {
                throw InputError(a.heatmapDir + ": cannot create the folder: " + ec.message());
            }
            mCreatedDir = a.heatmapDir;
        }
        for (const LayerStats& l : r.layers) {
            const std::string base = (fs::path(a.heatmapDir) / fileNameOf(l.name)).string();
            const std::vector<float> m = layerErrorMap(r, l);
            const MapScale s = scaleOf(m, l.failMask);
            const std::string files[4] = {base + ".png", base + ".colorbar.png",
                                          base + ".signed.png", base + ".signed.colorbar.png"};
            const RgbImage images[4] = {
                heatmapImage(m, r.width, r.height, s.top), colorBarImage(s.top, false),
                signedMapImage(layerSignedMap(r, l), r.width, r.height, s.top),
                colorBarImage(s.top, true)};
            static const char* const kWhat[4] = {"heat map", "colour bar", "signed map",
                                                 "colour bar"};
            for (int k = 0; k < 4; ++k) {
                reserveChecked(set, files[k], tmp);
                writeMap(tmp, files[k], kWhat[k], images[k], s);
            }
        }
    }
    if (!a.html.empty()) {
        HtmlOptions ho;
        ho.heatmapMax = a.heatmapMax;
        const std::string page = reportHtml(r, ref, test, ho);
        reserveChecked(set, a.html, tmp);
        writeFileChecked(tmp, page, "HTML report");
    }
    if (!a.junit.empty()) {
        reserveChecked(set, a.junit, tmp);
        writeFileChecked(tmp, reportJunit(r), "JUnit report");
    }
}

void DiffOutputs::commit(OutputSet& set) {
    set.commit();
    mCommitted = true;
}

} // namespace sandref::cli
