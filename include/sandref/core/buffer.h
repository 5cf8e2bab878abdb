// Large per-frame buffers. Frame-sized planes (tens of MiB) are allocated 2 MiB-aligned and
// marked for transparent huge pages: on the virtual machines this project runs on, first-touch
// page faults of 4 KiB pages cost about 3 ms per MiB, which made zero-filling a G-buffer slower
// than rendering it. Small allocations go through the ordinary heap.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

namespace sandref {

namespace detail {
void* allocateLarge(std::size_t bytes);
void freeLarge(void* p) noexcept;
inline constexpr std::size_t kLargeAllocation = std::size_t{1} << 20; // 1 MiB
} // namespace detail

template <typename T>
struct LargeAllocator {
    using value_type = T;
    LargeAllocator() noexcept = default;
    template <typename U>
    LargeAllocator(const LargeAllocator<U>&) noexcept {} // NOLINT: allocator conversion
    [[nodiscard]] T* allocate(std::size_t n) {
        if (n > static_cast<std::size_t>(-1) / sizeof(T)) {
            throw std::bad_alloc();
        }
        const std::size_t bytes = n * sizeof(T);
        if (bytes >= detail::kLargeAllocation) {
            return static_cast<T*>(detail::allocateLarge(bytes));
        }
        return static_cast<T*>(::operator new(bytes));
    }
    void deallocate(T* p, std::size_t n) noexcept {
        if (n * sizeof(T) >= detail::kLargeAllocation) {
            detail::freeLarge(p);
        } else {
            ::operator delete(p);
        }
    }
    template <typename U>
    bool operator==(const LargeAllocator<U>&) const noexcept {
        return true;
    }
};

// A frame-sized plane: a std::vector with the huge-page allocator.
template <typename T>
using Buffer = std::vector<T, LargeAllocator<T>>;

} // namespace sandref
