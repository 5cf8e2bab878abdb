// Runs a test body once per SIMD target this machine has (core/simd.h), each time with that
// target forced, and puts the automatic choice back afterwards even when a REQUIRE inside the
// body throws (a target left forced would change every later test of the binary).
#pragma once

#include <string>

#include <catch2/catch.hpp>

#include "sandref/core/simd.h"

namespace sandref::test {

struct SimdTargetReset {
    SimdTargetReset() = default;
    SimdTargetReset(const SimdTargetReset&) = delete;
    SimdTargetReset& operator=(const SimdTargetReset&) = delete;
    ~SimdTargetReset() { forceSimdTarget("auto"); }
};

// body(const SimdTarget&) runs with the target forced; INFO names it in any failure. The
// targets this CPU has but this build leaves out (the sanitizer builds: omittedSimdTargets)
// are reported as skipped with a warning, so that such a run does not read as a pass on them.
template <class F>
void forEachSimdTarget(F&& body) {
    const SimdTargetReset reset;
    const auto targets = availableSimdTargets();
    REQUIRE(!targets.empty());
    for (const SimdTarget& t : omittedSimdTargets()) {
        WARN("SKIPPED: SIMD target " << t.name
                                     << " is not compiled into this build (the release "
                                        "build runs it)");
    }
    for (const SimdTarget& t : targets) {
        INFO("SIMD target " << t.name);
        forceSimdTarget(t.name);
        REQUIRE(activeSimdTarget() == t.name);
        body(t);
    }
}

} // namespace sandref::test
