// gl_measure REF.exr TEST.exr: the full-render figures of spec §12.3 for two renders of one
// scene (docs/gl-port.md, "Measuring"): per layer, the fraction of the values of pixels both
// images cover that lie beyond the strict (1e-5 + 1e-4 |ref|) and the loose (1e-4 + 2e-3 |ref|)
// per-pixel tolerance, and the mean absolute error over those values.
#include <cstdio>
#include <exception>
#include <string>

#include "sandref/compare/compare.h"
#include "sandref/compare/image_io.h"

int main(int argc, char** argv) {
    using namespace sandref::compare;
    if (argc != 3) {
        std::fprintf(stderr, "usage: gl_measure REF.exr TEST.exr\n");
        return 2;
    }
    try {
        const Image ref = readImage(argv[1]);
        const Image test = readImage(argv[2]);
        CompareOptions opt;
        opt.flip.mode = FlipMode::Off;
        for (const char* l : {"beauty", "diffuse", "ocean", "glint", "sparkle", "rim"}) {
            if (std::string(l) == "beauty" || ref.channelIndex(std::string(l) + ".R") >= 0) {
                opt.layers.emplace_back(l);
            }
        }
        const auto run = [&](double abs, double rel) {
            CompareOptions o = opt;
            o.thresholds.fail = o.thresholds.warn = abs;
            o.thresholds.failrelative = o.thresholds.warnrelative = rel;
            o.thresholds.failpercent = o.thresholds.warnpercent = 100.0;
            return compareCovered(ref, test, o);
        };
        const CoveredReport strict = run(1e-5, 1e-4);
        const CoveredReport loose = run(1e-4, 2e-3);
        std::printf("covered pixels (both): %zu of %zu\n", strict.covered, ref.pixels());
        std::printf("%-8s %10s %10s %12s\n", "layer", "strict %", "loose %", "mean|d|");
        for (std::size_t i = 0; i < strict.report.layers.size(); ++i) {
            const LayerStats& s = strict.report.layers[i];
            const LayerStats& l = loose.report.layers[i];
            const double values = static_cast<double>(strict.covered * s.channels.size());
            std::printf("%-8s %10.4f %10.4f %12.4g\n", s.name.c_str(),
                        100.0 * static_cast<double>(s.failed) / values,
                        100.0 * static_cast<double>(l.failed) / values,
                        s.meanAbs * static_cast<double>(s.values) / values);
        }
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "gl_measure: error: %s\n", e.what());
        return 2;
    }
}
