// The project's one way to run a parallel loop: tbb::parallel_for, made visible to
// ThreadSanitizer. Debian's libtbb is not instrumented, so TSan cannot see that a task starts
// after the code that spawned it and that parallel_for returns after its tasks finish; every
// write before a loop and every read after it would be reported as a race. Under TSan the
// wrapper states those two orderings with __tsan_release/__tsan_acquire; otherwise it is
// exactly tbb::parallel_for.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#if defined(__SANITIZE_THREAD__)
#include <sanitizer/tsan_interface.h>
#define SANDREF_TSAN_ANNOTATIONS 1
#else
#define SANDREF_TSAN_ANNOTATIONS 0
#endif

namespace sandref {

// parallelFor(range, body): body(const Range&) for sub-ranges of a tbb::blocked_range.
template <typename Value, typename Body>
void parallelFor(const tbb::blocked_range<Value>& range, const Body& body) {
#if SANDREF_TSAN_ANNOTATIONS
    char token = 0;
    __tsan_release(&token); // everything before the loop happens before every task
    tbb::parallel_for(range, [&](const tbb::blocked_range<Value>& r) {
        __tsan_acquire(&token);
        body(r);
        __tsan_release(&token); // every task happens before the code after the loop
    });
    __tsan_acquire(&token);
#else
    tbb::parallel_for(range, body);
#endif
}

// parallelFor(first, last, body): body(i) for every index in [first, last).
template <typename Index, typename Body>
void parallelFor(Index first, Index last, const Body& body) {
#if SANDREF_TSAN_ANNOTATIONS
    char token = 0;
    __tsan_release(&token);
    tbb::parallel_for(first, last, [&](Index i) {
        __tsan_acquire(&token);
        body(i);
        __tsan_release(&token);
    });
    __tsan_acquire(&token);
#else
    tbb::parallel_for(first, last, body);
#endif
}

} // namespace sandref
