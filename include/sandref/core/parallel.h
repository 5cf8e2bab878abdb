// The project's one way to run a parallel loop: tbb::parallel_for, made visible to
// ThreadSanitizer. Debian's libtbb is not instrumented, so TSan cannot see that a task starts
// after the code that spawned it and that parallel_for returns after its tasks finish; every
// write before a loop and every read after it would be reported as a race. Under TSan the
// wrapper states those two orderings with __tsan_release/__tsan_acquire; otherwise it is
// exactly tbb::parallel_for.
//
// ThreadLimit is the one place a thread count (`--threads`, RenderOptions::threads) is checked
// and handed to TBB.
#pragma once

#include <optional>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#if defined(__SANITIZE_THREAD__)
#include <sanitizer/tsan_interface.h>
#define SANDREF_TSAN_ANNOTATIONS 1
#else
#define SANDREF_TSAN_ANNOTATIONS 0
#endif

namespace sandref {

#if SANDREF_TSAN_ANNOTATIONS
// The synchronisation object of the annotations. A global, so that a task can acquire it
// before reading anything else (its closure included).
inline char tsanToken = 0;
#endif

// parallelFor(range, body): body(const Range&) for sub-ranges of a tbb::blocked_range.
template <typename Value, typename Body>
void parallelFor(const tbb::blocked_range<Value>& range, const Body& body) {
#if SANDREF_TSAN_ANNOTATIONS
    __tsan_release(&tsanToken); // everything before the loop happens before every task
    tbb::parallel_for(range, [&](const tbb::blocked_range<Value>& r) {
        __tsan_acquire(&tsanToken);
        body(r);
        __tsan_release(&tsanToken); // every task happens before the code after the loop
    });
    __tsan_acquire(&tsanToken);
#else
    tbb::parallel_for(range, body);
#endif
}

// parallelFor(first, last, body): body(i) for every index in [first, last).
template <typename Index, typename Body>
void parallelFor(Index first, Index last, const Body& body) {
#if SANDREF_TSAN_ANNOTATIONS
    // Through the range form, so that the acquire precedes every read of the closure.
    parallelFor(tbb::blocked_range<Index>(first, last), [&](const tbb::blocked_range<Index>& r) {
        for (Index i = r.begin(); i != r.end(); ++i) {
            body(i);
        }
    });
#else
    tbb::parallel_for(first, last, body);
#endif
}

// The largest thread count ThreadLimit accepts (and `--threads` offers).
inline constexpr int kMaxThreads = 1024;

// Limits TBB's worker threads for the lifetime of the object: `threads` in [1, kMaxThreads]
// caps parallelism at that count, 0 leaves TBB's default (all cores). Anything else throws
// InputError before the limit changes. Limits nest: TBB applies the smallest one alive.
class ThreadLimit {
public:
    explicit ThreadLimit(int threads);
    ThreadLimit(const ThreadLimit&) = delete;
    ThreadLimit& operator=(const ThreadLimit&) = delete;

    // The number of threads parallel loops may use now (activeThreadCount()).
    [[nodiscard]] int count() const;

private:
    std::optional<tbb::global_control> mControl;
};

// The number of threads TBB's parallel loops may use at this moment, under every limit alive.
[[nodiscard]] int activeThreadCount();

} // namespace sandref
