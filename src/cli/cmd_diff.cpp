// `sandref diff REF TEST`: compares two images with the compare library (docs/compare.md) and
// exits 0 (pass or warning), 1 (fail) or 2 (unreadable input, size or channel mismatch, usage).
#include <cctype>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.h"
#include "diff_outputs.h"
#include "sandref/compare/compare.h"
#include "sandref/core/error.h"
#include "sandref/core/output_files.h"
#include "sandref/core/parallel.h"

namespace sandref::cli {

namespace {

struct DiffArgs {
    std::string ref, test;
    std::vector<std::string> layers;
    std::string map, tolerances;
    bool flipY = false, quiet = false;
    compare::ThresholdPatch cli; // the thresholds given as options
    std::string flipMode = "auto", toneMapper = "aces", exposure;
    float ppd = compare::kDefaultPpd;
    int exposures = 0, threads = 0;
    std::string diffExr, json;
    DiffOutputArgs outputs; // heat maps and reports (diff_outputs.h)
};

compare::FlipSettings flipSettings(const DiffArgs& a) {
    compare::FlipSettings f;
    if (a.flipMode == "auto") {
        f.mode = compare::FlipMode::Auto;
    } else if (a.flipMode == "ldr") {
        f.mode = compare::FlipMode::Ldr;
    } else if (a.flipMode == "hdr") {
        f.mode = compare::FlipMode::Hdr;
    } else {
        f.mode = compare::FlipMode::Off;
    }
    f.ppd = a.ppd;
    f.toneMapper =
        a.toneMapper == "reinhard" ? compare::ToneMapper::Reinhard : compare::ToneMapper::Aces;
    if (!a.exposure.empty()) {
        const auto colon = a.exposure.find(':');
        float start = 0.0f, stop = 0.0f;
        std::size_t n1 = 0, n2 = 0;
        try {
            if (colon == std::string::npos) {
                throw std::invalid_argument("no colon");
            }
            start = std::stof(a.exposure.substr(0, colon), &n1);
            stop = std::stof(a.exposure.substr(colon + 1), &n2);
        } catch (const std::exception&) {
            n1 = 0;
        }
        if (n1 == 0 || n1 != colon || n2 != a.exposure.size() - colon - 1 ||
            !std::isfinite(start) || !std::isfinite(stop) || !(start < stop)) {
            throw InputError("--flip-exposure " + a.exposure +
                             ": expected START:STOP in stops, START < STOP (e.g. -12:2)");
        }
        f.exposureStart = start;
        f.exposureStop = stop;
    }
    f.exposures = a.exposures;
    return f;
}

int runDiff(const DiffArgs& a) {
    const ThreadLimit limit(a.threads);
    compare::CompareOptions opt;
    opt.layers = a.layers;
    if (!a.map.empty()) {
        opt.channelMap = compare::parseChannelMap(a.map);
    }
    opt.flip = flipSettings(a);
    // Precedence: idiff's defaults, the tolerance file's "default", the options given, then the
    // file's per-layer entries.
    if (!a.tolerances.empty()) {
        const compare::ToleranceFile tf = compare::readToleranceFile(a.tolerances);
        tf.defaults.applyTo(opt.thresholds);
        opt.layerThresholds = tf.layers;
    }
    a.cli.applyTo(opt.thresholds);
    DiffOutputs extra(a.outputs, a.ref, a.test, opt.flip.mode == compare::FlipMode::Off);
    opt.keepMaps = extra.needsMaps() || !a.diffExr.empty();

    // Outputs: checked and reserved before any work, written together at the end.
    struct Out {
        const std::string& path;
        const char* ext;
        const char* what;
    };
    const Out outs[] = {{a.diffExr, ".exr", "the difference image (--diff-exr)"},
                        {a.json, "", "the report (--json)"}};
    for (const Out& o : outs) {
        if (o.path.empty()) {
            continue;
        }
        if (*o.ext) {
            checkExtension(o.path, o.ext, o.what);
        }
        checkOutputPath(o.path);
        for (const std::string& in : {a.ref, a.test}) {
            if (sameOutputFile(o.path, in)) {
                throw InputError(o.path + ": names the input '" + in +
                                 "'; it would be overwritten");
            }
        }
    }
    OutputSet set;
    std::string tmp[2];
    for (std::size_t i = 0; i < 2; ++i) {
        if (!outs[i].path.empty()) {
            tmp[i] = set.add(outs[i].path);
        }
    }

    const compare::Image ref = compare::readImage(a.ref);
    compare::Image test = compare::readImage(a.test);
    if (a.flipY) {
        compare::flipVertically(test);
    }
    const compare::Report rep = compare::compareImages(ref, test, opt);
    if (!a.diffExr.empty()) {
        compare::writeDiffExr(tmp[0], a.diffExr, rep);
    }
    if (!a.json.empty()) {
        writeFileChecked(tmp[1], compare::reportJson(rep), "report");
    }
    extra.write(set, rep, ref, test);
    extra.commit(set);
    if (!a.quiet) {
        std::cout << compare::reportTable(rep);
    }
    return rep.status == compare::Status::Fail ? kExitRenderFailure : kExitOk;
}

template <typename T>
void optionalNumber(CLI::App& app, const char* name, std::optional<T>& dst, const char* help) {
    app.add_option_function<double>(
           name, [&dst](const double& v) { dst = static_cast<T>(v); }, help)
        ->check(CLI::NonNegativeNumber);
}

} // namespace

CLI::App* addDiffCommand(CLI::App& app, std::function<int()>& run) {
    auto a = std::make_shared<DiffArgs>();
    CLI::App* d = app.add_subcommand("diff", "Compare two images layer by layer (docs/compare.md)");
    d->add_option("ref", a->ref, "Reference image (EXR, PNG, anything OpenImageIO reads)")
        ->required();
    d->add_option("test", a->test, "Test image")->required();
    d->add_option("--layers", a->layers, "Layers to compare, e.g. beauty,diffuse,Z (default: all)")
        ->delimiter(',');
    d->add_option("--map", a->map, "Rename test channels: TEST=REF,... or a JSON file");
    d->add_flag("--flip-y", a->flipY, "Flip the test image vertically (OpenGL readback)");
    optionalNumber(*d, "--fail", a->cli.fail, "A value fails above this absolute error (1e-6)");
    optionalNumber(*d, "--failrelative", a->cli.failrelative, "... and above this times |ref| (0)");
    optionalNumber(*d, "--failpercent", a->cli.failpercent,
                   "A layer fails when more than this % of its values fail (0)");
    optionalNumber(*d, "--hardfail", a->cli.hardfail,
                   "A layer fails when one value exceeds this (inf)");
    optionalNumber(*d, "--warn", a->cli.warn, "Warning threshold (1e-6)");
    optionalNumber(*d, "--warnrelative", a->cli.warnrelative, "Relative warning threshold (0)");
    optionalNumber(*d, "--warnpercent", a->cli.warnpercent, "Warning percentage (0)");
    optionalNumber(*d, "--hardwarn", a->cli.hardwarn, "Hard warning threshold (inf)");
    d->add_option_function<int>(
         "--shift", [a](const int& v) { a->cli.shift = v; },
         "A value passes when a test pixel within N pixels matches it (0)")
        ->check(CLI::Range(0, 64));
    optionalNumber(*d, "--flip-mean", a->cli.flipMean,
                   "Fail when a layer's mean FLIP exceeds this");
    optionalNumber(*d, "--flip-max", a->cli.flipMax,
                   "Fail when a layer's largest FLIP exceeds this");
    d->add_option("--tolerances", a->tolerances, "JSON file of default and per-layer thresholds");
    d->add_option("--flip", a->flipMode, "FLIP on colour layers: auto, ldr, hdr or off")
        ->check(CLI::IsMember({"auto", "ldr", "hdr", "off"}));
    d->add_option("--ppd", a->ppd, "FLIP viewing condition in pixels per degree (67.02)")
        ->check(CLI::Range(1.0, 1000.0));
    d->add_option("--flip-exposure", a->exposure,
                  "HDR-FLIP exposure range START:STOP in stops (default: from the reference)");
    d->add_option("--flip-exposures", a->exposures,
                  "HDR-FLIP exposure count (default: from the range)")
        ->check(CLI::Range(2, 64));
    d->add_option("--tone-mapper", a->toneMapper, "HDR-FLIP tone mapper: aces or reinhard")
        ->check(CLI::IsMember({"aces", "reinhard"}));
    addDiffOutputOptions(*d, a->outputs);
    d->add_option("--diff-exr", a->diffExr, "EXR of the signed differences test - ref");
    d->add_option("--json", a->json, "JSON report");
    d->add_flag("-q,--quiet", a->quiet, "Print no table (errors only)");
    d->add_option("--threads", a->threads, "Worker threads (0 = all cores)")
        ->check(CLI::Range(0, kMaxThreads));
    run = [a] { return runDiff(*a); };
    return d;
}

} // namespace sandref::cli
