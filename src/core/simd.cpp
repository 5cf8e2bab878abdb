#include "sandref/core/simd.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>

#include <hwy/highway.h>
#include <hwy/targets.h>

#include "sandref/core/error.h"

namespace sandref {

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

// Every target this build compiled (HWY_TARGETS), whether or not the CPU supports it, best first.
std::vector<std::int64_t> compiledTargets() {
    std::vector<std::int64_t> out;
    for (std::int64_t t = HWY_TARGETS; t != 0; t &= t - 1) {
        out.push_back(t & ~(t - 1));
    }
    return out; // lower bits are the better targets in Highway's numbering
}

} // namespace

namespace {
std::int64_t forcedTarget = 0; // 0: not forced
} // namespace

std::vector<SimdTarget> availableSimdTargets() {
    std::vector<SimdTarget> out;
    hwy::SetSupportedTargetsForTest(0); // the real CPU, not an earlier forced choice
    const std::int64_t supported = hwy::SupportedTargets();
    hwy::SetSupportedTargetsForTest(forcedTarget);
    for (const std::int64_t t : compiledTargets()) {
        if ((supported & t) != 0) {
            out.push_back({t, hwy::TargetName(t)});
        }
    }
    return out;
}

std::vector<SimdTarget> omittedSimdTargets() {
    std::vector<SimdTarget> out;
#ifdef SANDREF_SIMD_OMITTED
    hwy::SetSupportedTargetsForTest(0);
    const std::int64_t supported = hwy::SupportedTargets();
    hwy::SetSupportedTargetsForTest(forcedTarget);
    for (std::int64_t t = (SANDREF_SIMD_OMITTED)&supported; t != 0; t &= t - 1) {
        const std::int64_t bit = t & ~(t - 1);
        out.push_back({bit, hwy::TargetName(bit)});
    }
#endif
    return out;
}

std::string activeSimdTarget() {
    if (forcedTarget != 0) {
        return hwy::TargetName(forcedTarget);
    }
    const std::int64_t supported = hwy::SupportedTargets() & HWY_TARGETS;
    return hwy::TargetName(supported & ~(supported - 1));
}

void forceSimdTarget(const std::string& name) {
    const std::string want = lower(name);
    if (want.empty() || want == "auto") {
        forcedTarget = 0;
        hwy::SetSupportedTargetsForTest(0);
        hwy::GetChosenTarget().DeInit();
        return;
    }
    const std::vector<SimdTarget> available = availableSimdTargets();
    std::string names;
    for (const SimdTarget& t : available) {
        if (lower(t.name) == want) {
            forcedTarget = t.bit;
            hwy::SetSupportedTargetsForTest(t.bit);
            hwy::GetChosenTarget().DeInit(); // the next dispatch picks the forced target
            return;
        }
        names += (names.empty() ? "" : ", ") + t.name;
    }
    throw InputError("--simd: unknown or unsupported SIMD target \"" + name +
                     "\" (this CPU and build offer: " + names + ", auto)");
}

void applySimdEnvironment() {
    const char* env = std::getenv("SANDREF_SIMD");
    if (env != nullptr && *env != '\0') {
        forceSimdTarget(env);
    }
}

} // namespace sandref
