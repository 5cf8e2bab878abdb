// Small pieces shared by sandref's Highway kernels: Horner's rule over a coefficient table, the
// C library's function lane by lane (the double pipeline's exp2, log2, sin, atan2), and the
// loop that runs a lane function over arrays (the batch entry points the tests use).
//
// A per-target header: include it after <hwy/highway.h> (or foreach_target.h) inside the
// translation unit that instantiates it; its guard toggles with HWY_TARGET_TOGGLE.
#if defined(SANDREF_CORE_LANES_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SANDREF_CORE_LANES_INL_H_
#undef SANDREF_CORE_LANES_INL_H_
#else
#define SANDREF_CORE_LANES_INL_H_
#endif

#include <cstddef>

#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace sandref {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Horner's rule, highest coefficient first: ((c[0] x + c[1]) x + ...) + c[N - 1], each step a
// Mul then an Add (never fused).
template <class D, std::size_t N>
HWY_INLINE hn::VFromD<D> Horner(D d, hn::VFromD<D> x, const float (&c)[N]) {
    hn::VFromD<D> p = hn::Set(d, c[0]);
    for (std::size_t k = 1; k < N; ++k) {
        p = hn::Add(hn::Mul(p, x), hn::Set(d, c[k]));
    }
    return p;
}

// f applied to every lane through memory: the C library's functions, which have no vector
// form, for the double pipeline.
template <class D, class F>
HWY_INLINE hn::VFromD<D> MapLanes(D d, F f, hn::VFromD<D> x) {
    hn::TFromD<D> buf[HWY_MAX_BYTES / sizeof(hn::TFromD<D>)];
    hn::StoreU(x, d, buf);
    for (std::size_t i = 0; i < hn::Lanes(d); ++i) {
        buf[i] = f(buf[i]);
    }
    return hn::LoadU(d, buf);
}

template <class D, class F>
HWY_INLINE hn::VFromD<D> MapLanes(D d, F f, hn::VFromD<D> a, hn::VFromD<D> b) {
    hn::TFromD<D> ba[HWY_MAX_BYTES / sizeof(hn::TFromD<D>)],
        bb[HWY_MAX_BYTES / sizeof(hn::TFromD<D>)];
    hn::StoreU(a, d, ba);
    hn::StoreU(b, d, bb);
    for (std::size_t i = 0; i < hn::Lanes(d); ++i) {
        ba[i] = f(ba[i], bb[i]);
    }
    return hn::LoadU(d, ba);
}

// out[i] = f(in0[i], in1[i], ...) for i < n: full vectors, then the tail one lane at a time.
template <class F, class... In>
HWY_INLINE void ApplyBatch(F f, float* out, std::size_t n, const In*... in) {
    const hn::ScalableTag<float> d;
    const std::size_t N = hn::Lanes(d);
    std::size_t i = 0;
    for (; i + N <= n; i += N) {
        hn::StoreU(f(d, hn::LoadU(d, in + i)...), d, out + i);
    }
    const hn::CappedTag<float, 1> d1;
    for (; i < n; ++i) {
        hn::StoreU(f(d1, hn::LoadU(d1, in + i)...), d1, out + i);
    }
}

} // namespace HWY_NAMESPACE
} // namespace sandref
HWY_AFTER_NAMESPACE();

#endif // include guard
