#include "sandref/core/buffer.h"

#include <sys/mman.h>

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
