// The stage timer of the passes (RenderStats::ms).
#pragma once

#include <chrono>

namespace sandref::detail {

using Clock = std::chrono::steady_clock;

// Milliseconds from t0 to now.
[[nodiscard]] inline double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

} // namespace sandref::detail
