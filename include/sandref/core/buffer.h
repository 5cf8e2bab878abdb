// Large per-frame buffers. Frame-sized planes (tens of MiB) are allocated 2 MiB-aligned and
// marked for transparent huge pages: on the virtual machines this project runs on, first-touch
// page faults of 4 KiB pages cost about 3 ms per MiB, which made zero-filling a G-buffer slower
// than rendering it. Planes that are filled right away are sized with resizeForOverwrite, so
// their first touch is the parallel pass that fills them (docs/performance.md, "Cold frame").
// Small allocations go through the ordinary heap.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace sandref {

// Process-wide allocator policy for the command-line tools: freed memory stays in the process
// (no trimming of the heap, and allocations up to 32 MiB from the heap rather than from fresh
// mappings), so the buffers a frame makes again every frame are not faulted in again
// (docs/performance.md, "Page faults"). Peak memory is unchanged; memory is returned to the
// system at exit. Call once, before any thread starts.
void keepFreedMemory() noexcept;

namespace detail {
void* allocateLarge(std::size_t bytes);
void freeLarge(void* p) noexcept;
inline constexpr std::size_t kLargeAllocation = std::size_t{1} << 20; // 1 MiB
// Set only inside resizeForOverwrite: new trivial elements are left unset instead of zeroed.
inline thread_local bool tlsSkipValueInit = false;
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
    // resize(n) and Buffer(n) value-initialise (zero) new elements, as std::vector does, except
    // inside resizeForOverwrite.
    template <typename U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
        if constexpr (std::is_trivially_default_constructible_v<U>) {
            if (detail::tlsSkipValueInit) {
                ::new (static_cast<void*>(p)) U; // default-initialised: no store at all
                return;
            }
        }
        ::new (static_cast<void*>(p)) U();
    }
    template <typename U, typename... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
    template <typename U>
    bool operator==(const LargeAllocator<U>&) const noexcept {
        return true;
    }
};

// A frame-sized plane: a std::vector with the huge-page allocator.
template <typename T>
using Buffer = std::vector<T, LargeAllocator<T>>;

// v.resize(n) for a caller that writes every element before reading it: the new elements of a
// trivial type are not zeroed (a serial pass over memory the caller fills anyway). Elements kept
// from before stay as they were.
template <typename T>
void resizeForOverwrite(Buffer<T>& v, std::size_t n) {
    struct Scope {
        bool before = detail::tlsSkipValueInit;
        Scope() noexcept { detail::tlsSkipValueInit = true; }
        ~Scope() { detail::tlsSkipValueInit = before; }
        Scope(const Scope&) = delete;
        Scope& operator=(const Scope&) = delete;
    } scope;
    v.resize(n);
}

} // namespace sandref
