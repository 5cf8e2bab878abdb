#include "sandref/compare/agreement.h"

#include <cmath>

#include "sandref/compare/compare.h"
#include "sandref/core/error.h"

namespace sandref::compare {

bool Tolerance::passes(double ref, double test) const noexcept {
    return std::fabs(test - ref) <= abs + rel * std::fabs(ref);
}

namespace {

int channel(const Image& img, const std::string& name) {
    const int c = img.channelIndex(name);
    if (c < 0) {
        throw InputError(img.file + ": no channel '" + name + "'");
    }
    return c;
}

} // namespace

Agreement measureAgreement(const Image& ref, const Image& test,
                           const std::vector<LayerRule>& rules) {
    checkSameWindow(ref, test);
    if (ref.width != test.width || ref.height != test.height) {
        throw InputError(test.file + ": the image is " + std::to_string(test.width) + "x" +
                         std::to_string(test.height) + ", the reference " +
                         std::to_string(ref.width) + "x" + std::to_string(ref.height));
    }
    Agreement a;
    a.pixels = ref.pixels();
    const std::size_t rc = ref.channels.size(), tc = test.channels.size();
    const auto at = [](const Image& img, std::size_t nc, std::size_t p, int c) {
        return static_cast<double>(img.values[p * nc + static_cast<std::size_t>(c)]);
    };
    const int ra = channel(ref, "A"), ta = channel(test, "A");
    std::vector<std::size_t> both;
    for (std::size_t p = 0; p < a.pixels; ++p) {
        const double ar = at(ref, rc, p, ra), at2 = at(test, tc, p, ta);
        a.coverageDiffers += ar != at2 ? 1u : 0u;
        if (ar == 1.0 && at2 == 1.0) {
            both.push_back(p);
        }
    }
    a.coveredBoth = both.size();
    for (const LayerRule& rule : rules) {
        LayerAgreement la;
        la.name = rule.name;
        const int mask = rule.looseWhereSand ? channel(ref, "sandMask") : -1;
        double sum = 0.0, sumIn = 0.0;
        for (const char* suffix : {"R", "G", "B"}) {
            const std::string name =
                rule.name == "beauty" ? std::string(suffix) : rule.name + "." + suffix;
            const int cr = channel(ref, name), ct = channel(test, name);
            for (const std::size_t p : both) {
                const double r = at(ref, rc, p, cr), t = at(test, tc, p, ct);
                const Tolerance& tol =
                    mask >= 0 && at(ref, rc, p, mask) >= 0.5 ? kLooseTolerance : rule.tolerance;
                const double d = std::fabs(t - r);
                ++la.values;
                sum += d;
                la.maxAbs = d > la.maxAbs ? d : la.maxAbs;
                if (tol.passes(r, t)) {
                    sumIn += d;
                } else {
                    ++la.outliers;
                }
            }
        }
        if (la.values > 0) {
            la.meanAbs = sum / static_cast<double>(la.values);
        }
        if (la.values > la.outliers) {
            la.meanAbsInliers = sumIn / static_cast<double>(la.values - la.outliers);
        }
        a.layers.push_back(la);
    }
    return a;
}

std::vector<LayerRule> layerRules(const Image& ref, bool highExponentOceanSparkle) {
    std::vector<LayerRule> rules;
    const bool glint = ref.channelIndex("glint.R") >= 0;
    rules.push_back({"beauty", kStrictTolerance, glint});
    for (const char* l : {"diffuse", "ocean", "glint", "sparkle", "rim"}) {
        const std::string name(l);
        if (ref.channelIndex(name + ".R") < 0) {
            continue;
        }
        const bool loose =
            name == "glint" || (highExponentOceanSparkle && (name == "ocean" || name == "sparkle"));
        rules.push_back({name, loose ? kLooseTolerance : kStrictTolerance, false});
    }
    return rules;
}

} // namespace sandref::compare
