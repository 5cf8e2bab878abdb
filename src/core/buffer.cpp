#include "sandref/core/buffer.h"

#include <sys/mman.h>

#include <tbb/blocked_range.h>
#include <tbb/task_arena.h>

#include "sandref/core/parallel.h"

// Linux 5.14: fault the range in for writing, without writing it.
#ifndef MADV_POPULATE_WRITE
#define MADV_POPULATE_WRITE 23
#endif

namespace sandref::detail {

namespace {
constexpr std::size_t kHugePage = std::size_t{2} << 20;
}

void* allocateLarge(std::size_t bytes) {
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (p == nullptr) {
        throw std::bad_alloc();
    }
    // A hint only: where transparent huge pages are off, this fails harmlessly.
    (void)::madvise(p, rounded, MADV_HUGEPAGE);
    // First-touch faults of fresh memory cost far more than the writes that follow
    // (docs/performance.md, "Cold frame"): fault every huge page in now, on all threads, so that
    // no later single-threaded pass pays them. Isolated, so that a waiting thread runs only these
    // chunks (never an unrelated task in the middle of the caller's resize). A hint as well:
    // kernels without MADV_POPULATE_WRITE refuse it and the pages fault in on first use.
    auto* base = static_cast<char*>(p);
    const std::size_t chunks = rounded / kHugePage;
    tbb::this_task_arena::isolate([&] {
        parallelFor(tbb::blocked_range<std::size_t>(0, chunks, 1),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                        (void)::madvise(base + r.begin() * kHugePage, r.size() * kHugePage,
                                        MADV_POPULATE_WRITE);
                    });
    });
    return p;
}

void freeLarge(void* p) noexcept {
    std::free(p);
}

} // namespace sandref::detail
