// core/simd.h: the targets a build offers, and the ones it leaves out on purpose (the sanitizer
// and fuzzing builds compile AVX2 and SCALAR only, docs/reliability.md, "Sanitizers").
#include <algorithm>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <hwy/targets.h>

#include "sandref/core/error.h"
#include "sandref/core/simd.h"
#include "support/simd.h"

using namespace sandref;

namespace {

bool has(const std::vector<SimdTarget>& targets, const std::string& name) {
    return std::any_of(targets.begin(), targets.end(),
                       [&](const SimdTarget& t) { return t.name == name; });
}

} // namespace

TEST_CASE("simd: omittedSimdTargets are the CPU's targets this build does not compile", "[simd]") {
    const test::SimdTargetReset reset;
    const std::vector<SimdTarget> available = availableSimdTargets();
    const std::vector<SimdTarget> omitted = omittedSimdTargets();
    CHECK(has(available, "SCALAR"));
    for (const SimdTarget& t : omitted) {
        INFO("omitted target " << t.name);
        CHECK(!has(available, t.name));
        CHECK((t.bit & HWY_TARGETS) == 0);
        // Not compiled, so it cannot be forced: the error names what the build offers.
        CHECK_THROWS_AS(forceSimdTarget(t.name), InputError);
    }
#ifdef SANDREF_SIMD_OMITTED
    // Every x86-64 CPU with AVX2 has SSSE3 and SSE4 as well, and this build leaves both out.
    CHECK(omitted.size() <= 4);
    for (const SimdTarget& t : omitted) {
        CHECK((t.bit & (SANDREF_SIMD_OMITTED)) == t.bit);
    }
    if (has(available, "AVX2")) {
        CHECK(has(omitted, "SSSE3"));
        CHECK(has(omitted, "SSE4"));
    }
#else
    CHECK(omitted.empty());
#endif
}

TEST_CASE("simd: forEachSimdTarget runs each available target once, forced, and no other",
          "[simd]") {
    std::vector<std::string> want;
    for (const SimdTarget& t : availableSimdTargets()) {
        want.push_back(t.name);
    }
    std::vector<std::string> seen;
    test::forEachSimdTarget([&](const SimdTarget& t) {
        CHECK(activeSimdTarget() == t.name);
        seen.push_back(t.name);
    });
    CHECK(seen == want);
    CHECK(activeSimdTarget() == availableSimdTargets().front().name); // the automatic choice
}
