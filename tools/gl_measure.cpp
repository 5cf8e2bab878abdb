// gl_measure REF.exr TEST.exr: the full-render figures of spec §12.3 for two renders of one
// scene (docs/gpu-agreement.md), by the code the GL tests use (compare/agreement.h): coverage
// differences, and per layer over the pixels both images cover the fraction of values beyond
// the per-pixel tolerance (strict 1e-5 + 1e-4 |ref|; glint, and the beauty of sand pixels, loose
// 1e-4 + 2e-3 |ref|), the largest error, and the mean absolute error over every value and over
// the values within the tolerance.
#include <cstdio>
#include <exception>
#include <string>

#include "sandref/compare/agreement.h"
#include "sandref/image/image.h"

int main(int argc, char** argv) {
    using namespace sandref;
    using namespace sandref::compare;
    if (argc != 3) {
        std::fprintf(stderr, "usage: gl_measure REF.exr TEST.exr\n");
        return 2;
    }
    try {
        const Image ref = readImage(argv[1]);
        const Image test = readImage(argv[2]);
        const Agreement a = measureAgreement(ref, test, layerRules(ref));
        std::printf("coverage differs: %zu of %zu pixels; covered by both: %zu\n",
                    a.coverageDiffers, a.pixels, a.coveredBoth);
        std::printf("%-8s %10s %12s %12s %12s\n", "layer", "beyond %", "max|d|", "mean|d|",
                    "mean|d| in");
        for (const LayerAgreement& l : a.layers) {
            std::printf("%-8s %10.4f %12.4g %12.4g %12.4g\n", l.name.c_str(),
                        100.0 * l.outlierFraction(), l.maxAbs, l.meanAbs, l.meanAbsInliers);
        }
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "gl_measure: error: %s\n", e.what());
        return 2;
    }
}
