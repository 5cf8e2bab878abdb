// One SIMD kernel at both precisions behind one name (docs/architecture.md, "Code conventions").
// A kernel the float pipeline and the double pipeline both run is one function template on the
// scalar type T inside HWY_NAMESPACE; these macros export its float and double instantiations
// for Highway's dynamic dispatch and call the one of a given T, so that neither the kernel nor
// its callers are written twice. Highway 1.0 exports plain functions only, so the macros name the
// two instantiations (Name##Float, Name##Double) by references to them, one pair per target.
//
//   namespace HWY_NAMESPACE {
//   template <typename T> void PostRows(const PostJob<T>& job, int y0, int y1) { ... }
//   SANDREF_PRECISION_KERNELS(PostRows);
//   }
//   #if HWY_ONCE
//   SANDREF_EXPORT_BY_PRECISION(PostRows);
//   ... SANDREF_DISPATCH_BY_PRECISION(T, PostRows)(job, y0, y1);
//
// Use these after <hwy/highway.h>; this header includes nothing of Highway's, so that it may come
// before <hwy/foreach_target.h>.
#pragma once

#include <type_traits>

namespace sandref {

// `f` for T = float, `d` for T = double: the one place that chooses a kernel by precision.
template <typename T, typename F, typename D>
[[nodiscard]] constexpr auto byPrecision(F f, D d) noexcept {
    static_assert(std::is_same_v<T, float> || std::is_same_v<T, double>,
                  "the pipelines are float and double");
    if constexpr (std::is_same_v<T, float>) {
        return f;
    } else {
        return d;
    }
}

} // namespace sandref

// Inside HWY_NAMESPACE, after the function template Name<T>: its two instantiations by name.
#define SANDREF_PRECISION_KERNELS(Name)                                                            \
    [[maybe_unused]] static constexpr auto& Name##Float = Name<float>;                             \
    [[maybe_unused]] static constexpr auto& Name##Double = Name<double>

// At namespace scope under HWY_ONCE (where HWY_EXPORT goes): the dispatch tables of both.
#define SANDREF_EXPORT_BY_PRECISION(Name)                                                          \
    HWY_EXPORT(Name##Float);                                                                       \
    HWY_EXPORT(Name##Double)

// The kernel Name<T> on the SIMD target chosen at run time, to be called like HWY_DYNAMIC_DISPATCH.
#define SANDREF_DISPATCH_BY_PRECISION(T, Name)                                                     \
    (*::sandref::byPrecision<T>(&HWY_DYNAMIC_DISPATCH(Name##Float),                                \
                                &HWY_DYNAMIC_DISPATCH(Name##Double)))
