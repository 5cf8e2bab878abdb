// Prints the float-against-double table of docs/accuracy.md: every shading term on its hazard
// grid (tests/support/term_accuracy.h), the measured errors and the bound the accuracy test
// holds them to. Usage: build/release/term_accuracy
#include <cmath>
#include <cstdio>

#include "support/term_accuracy.h"

int main() {
    using sandref::test::kUnitRoundoff;
    const auto rows = sandref::test::measureTermErrors();
    std::printf("| term | grid | cases (in band, flips) | max abs error | max rel error | bound | "
                "within |\n");
    std::printf("|---|---|---|---|---|---|---|\n");
    bool ok = true;
    for (const auto& r : rows) {
        char bound[160];
        if (r.conditioned) {
            std::snprintf(bound, sizeof bound, "abs %.0f u / max(min(N.L, N.V), 1e-4) (max %.2f u)",
                          r.absBound / kUnitRoundoff, r.maxConditioned / kUnitRoundoff);
        } else if (r.combined) {
            std::snprintf(bound, sizeof bound, "%.0e + %.2g |d| (max ratio %.3f)", r.absBound,
                          r.relBound, r.maxCombined);
        } else if (r.lobe) {
            std::snprintf(bound, sizeof bound, "rel %.0f u (1 + |ln S|) (max %.2f u)",
                          r.relBound / kUnitRoundoff, r.maxScaledRel / kUnitRoundoff);
        } else if (std::isinf(r.relBound)) {
            std::snprintf(bound, sizeof bound, "abs %.0f u", r.absBound / kUnitRoundoff);
        } else {
            std::snprintf(bound, sizeof bound, "abs %.0f u, rel %.0f u", r.absBound / kUnitRoundoff,
                          r.relBound / kUnitRoundoff);
        }
        char rel[64] = "-";
        if (!std::isinf(r.relBound) || r.lobe) {
            std::snprintf(rel, sizeof rel, "%.3g (%.2f u)", r.maxRel, r.maxRel / kUnitRoundoff);
        }
        std::printf("| %s | %s | %d (%d, %d) | %.3g (%.2f u) | %s | %s | %s |\n", r.term.c_str(),
                    r.grid.c_str(), r.cases, r.bandCases, r.flips, r.maxAbs,
                    r.maxAbs / kUnitRoundoff, rel, bound, r.withinBounds() ? "yes" : "NO");
        ok = ok && r.withinBounds();
        if (!r.worst.empty()) {
            std::fprintf(stderr, "%s: worst at %s\n", r.term.c_str(), r.worst.c_str());
        }
    }
    return ok ? 0 : 1;
}
