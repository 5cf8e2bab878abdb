#include "sandref/core/buffer.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <limits>

#include <malloc.h>
#include <sys/mman.h>

namespace sandref {

void keepFreedMemory() noexcept {
    // glibc's defaults give memory back on free (heap tops above 128 KiB are trimmed, blocks
    // from 128 KiB up are separate mappings), and every 4 KiB page of it then costs a fault
    // and a zero fill when the next frame touches it again. 32 MiB is the largest mmap
    // threshold glibc accepts; larger blocks (a 4K frame's planes) stay separate mappings.
    (void)::mallopt(M_MMAP_THRESHOLD, 32 << 20);
    (void)::mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
    // The heap's first 60 MiB are marked for transparent huge pages (what glibc's tunable
    // glibc.malloc.hugetlb=1 does for every heap it grows): the meshes, the rasterizer's arrays
    // and the other mid-sized blocks of the main thread then fault in 2 MiB at a time instead of
    // 4 KiB, about 4 400 faults fewer per `sandref render` (docs/performance.md, "Cold frame").
    // Two blocks below the mmap threshold come from the top of the heap; marking their range
    // and freeing them leaves it mapped (never trimmed, above) and marked, and later
    // allocations carve from it. Nothing is touched here, so nothing is committed. (Limiting
    // glibc to one arena, so that the worker threads allocate there too, saved few more faults
    // and made the lighting pass slower.)
    constexpr std::size_t kBlock = std::size_t{30} << 20, kHuge = std::size_t{2} << 20;
    void* a = std::malloc(kBlock);
    void* b = std::malloc(kBlock);
    if (a != nullptr && b != nullptr) {
        const auto lo =
            std::min(reinterpret_cast<std::uintptr_t>(a), reinterpret_cast<std::uintptr_t>(b));
        const auto hi =
            std::max(reinterpret_cast<std::uintptr_t>(a), reinterpret_cast<std::uintptr_t>(b)) +
            kBlock;
        const std::uintptr_t first = (lo + kHuge - 1) / kHuge * kHuge, last = hi / kHuge * kHuge;
        if (last > first) {
            (void)::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE); // a hint
        }
    }
    std::free(b);
    std::free(a);
}

} // namespace sandref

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
    return p;
}

void freeLarge(void* p) noexcept {
    std::free(p);
}

} // namespace sandref::detail
