#include "sandref/core/buffer.h"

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
