// The SIMD instruction sets sandref's vector kernels are compiled for, and the one switch that
// picks which of them runs (docs/performance.md, "SIMD").
//
// Every kernel with a vector version is compiled once per Highway target (SSSE3, SSE4, AVX2,
// AVX-512 on x86-64, and SCALAR, Highway's portable one-lane fallback) and dispatched
// at run time to the best target this CPU supports. Every target computes the same IEEE
// operations in the same order (no fused multiply-add, no approximate reciprocal, reductions in
// one fixed order), so an image is bit-identical whichever target runs; the tests force each
// target in turn to check it. `--simd NAME` (and the environment variable SANDREF_SIMD) force
// one target, for such comparisons and for timing.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace sandref {

struct SimdTarget {
    std::int64_t bit = 0; // Highway's target bit (HWY_AVX2, ...)
    std::string name;     // "AVX2", "SCALAR", ...; lower case is accepted too
};

// The targets compiled into this build that this CPU can run, best first.
[[nodiscard]] std::vector<SimdTarget> availableSimdTargets();

// The targets this CPU can run that this build leaves out on purpose, best first: none in a
// release or debug build; the sanitizer and fuzzing builds compile AVX2 and SCALAR only
// (docs/reliability.md, "Sanitizers"), and the tests that run on every target report the
// others as skipped.
[[nodiscard]] std::vector<SimdTarget> omittedSimdTargets();

// The name of the target the dispatched kernels use now.
[[nodiscard]] std::string activeSimdTarget();

// Forces every dispatched kernel onto target `name` (case-insensitive), or back to the best
// supported one for "" and "auto". Throws InputError naming the available targets when `name`
// is unknown or this CPU cannot run it.
void forceSimdTarget(const std::string& name);

// forceSimdTarget(getenv("SANDREF_SIMD")) when that variable is set and not empty.
void applySimdEnvironment();

} // namespace sandref
