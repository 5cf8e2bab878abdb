// Float against double, term by term (docs/accuracy.md): each row of the table that
// tools/term_accuracy prints, held to its stated bound.
#include <catch2/catch.hpp>

#include "support/term_accuracy.h"

using namespace sandref;
using namespace sandref::test;

TEST_CASE("accuracy: every term's float error against double is within its stated bound",
          "[lighting][accuracy]") {
    const std::vector<TermError> rows = measureTermErrors();
    REQUIRE(rows.size() == 11);
    for (const TermError& r : rows) {
        CAPTURE(r.term, r.grid, r.cases, r.bandCases, r.flips, r.maxAbs, r.maxRel, r.maxScaledRel,
                r.maxConditioned, r.maxCombined, r.worst);
        CHECK(r.cases > 100);
        CHECK(r.nonFinite == 0);
        CHECK(r.withinBounds());
    }
    // Lambert is the float N.L itself, clamped: no error at all.
    CHECK(rows[0].maxAbs == 0.0);
}

TEST_CASE("accuracy: the grids reach the discontinuities, where float may decide differently",
          "[lighting][accuracy]") {
    const std::vector<TermError> rows = measureTermErrors();
    // Oren-Nayar with V behind the surface keeps a finite limit as N.L -> 0+ (ci tan(beta) ->
    // sin(beta)) and is 0 below: a jump at N.L = 0. The whole pixel has the same jump in its
    // N.L mask of the lobes. Inside the band the two precisions do land on different sides.
    for (const std::size_t i : {std::size_t{2}, std::size_t{9}, std::size_t{10}}) {
        CAPTURE(rows[i].term);
        CHECK(rows[i].bandCases > 0);
        CHECK(rows[i].flips > 0);
        CHECK(rows[i].flips < rows[i].bandCases);
    }
    // Outside the band every case is held to the bound, and most cases are outside it for
    // the other rows.
    for (const std::size_t i : {std::size_t{0}, std::size_t{1}, std::size_t{3}, std::size_t{6}}) {
        CHECK(rows[i].bandCases == 0);
    }
}
