#include "sandref/core/parallel.h"

#include <cstddef>
#include <string>

#include "sandref/core/error.h"

namespace sandref {

ThreadLimit::ThreadLimit(int threads) {
    if (threads < 0 || threads > kMaxThreads) {
        throw InputError("thread count " + std::to_string(threads) + " outside [0, " +
                         std::to_string(kMaxThreads) + "] (0 = all cores)");
    }
    if (threads > 0) {
        mControl.emplace(tbb::global_control::max_allowed_parallelism,
                         static_cast<std::size_t>(threads));
    }
}

int ThreadLimit::count() const {
    return activeThreadCount();
}

int activeThreadCount() {
    return static_cast<int>(
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

} // namespace sandref
