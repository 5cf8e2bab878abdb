// The Compose terms of shading/compose.h in float and double: the vector code of
// shading/compose-inl.h at one lane, compiled for the static (baseline) target only. The image
// pass (passes/post.cpp) compiles the same code for every SIMD target; all of them return the
// same bits.
#include "sandref/shading/compose.h"

#include <hwy/highway.h>

#include "sandref/shading/compose-inl.h"

namespace sandref {

namespace {

namespace hn = hwy::HWY_NAMESPACE;
template <typename T>
using D1 = hn::CappedTag<T, 1>;
template <typename T>
using V1 = hn::VFromD<D1<T>>;
template <typename T>
using RgbV = HWY_NAMESPACE::Rgb<V1<T>>;

template <typename T>
V1<T> lane(T x) noexcept {
    return hn::Set(D1<T>(), x);
}

template <typename T>
T value(V1<T> v) noexcept {
    return hn::GetLane(v);
}

template <typename T>
RgbV<T> lanes(const Vec3T<T>& c) noexcept {
    return RgbV<T>{lane(c.x), lane(c.y), lane(c.z)};
}

template <typename T>
Vec3T<T> values(const RgbV<T>& c) noexcept {
    return Vec3T<T>(value<T>(c.r), value<T>(c.g), value<T>(c.b));
}

// f applied to each channel, in the order r, g, b.
template <typename T, class F>
RgbV<T> perChannel(const RgbV<T>& c, const F& f) {
    return RgbV<T>{f(c.r), f(c.g), f(c.b)};
}

} // namespace

template <typename T>
Vec3T<T> toneMap(const Vec3T<T>& c, T exposure) noexcept {
    const V1<T> e = lane(exposure);
    return values<T>(
        perChannel<T>(lanes(c), [&](V1<T> x) { return HWY_NAMESPACE::ToneMap(D1<T>(), x, e); }));
}

template <typename T>
Vec3T<T> applyContrast(const Vec3T<T>& c, T k) noexcept {
    const V1<T> kv = lane(k);
    return values<T>(
        perChannel<T>(lanes(c), [&](V1<T> x) { return HWY_NAMESPACE::Contrast(D1<T>(), x, kv); }));
}

template <typename T>
Vec3T<T> rgbToHsv(const Vec3T<T>& c) noexcept {
    return values<T>(HWY_NAMESPACE::RgbToHsv(D1<T>(), lanes(c)));
}

template <typename T>
Vec3T<T> hsvToRgb(const Vec3T<T>& hsv) noexcept {
    return values<T>(HWY_NAMESPACE::HsvToRgb(D1<T>(), lanes(hsv)));
}

template <typename T>
Vec3T<T> hueShift(const Vec3T<T>& c, T dh) noexcept {
    return values<T>(HWY_NAMESPACE::HueShift(D1<T>(), lanes(c), lane(dh)));
}

template <typename T>
T luminance709(const Vec3T<T>& c) noexcept {
    return value<T>(HWY_NAMESPACE::Luminance709(D1<T>(), lanes(c)));
}

template <typename T>
Vec3T<T> applySaturation(const Vec3T<T>& c, T saturation) noexcept {
    return values<T>(HWY_NAMESPACE::Saturation(D1<T>(), lanes(c), lane(saturation)));
}

template <typename T>
Vec3T<T> composePixel(const Vec3T<T>& c, const ComposeParams& p, ComposeTrace<T>* trace) noexcept {
    const D1<T> d;
    const HWY_NAMESPACE::ComposeConsts<D1<T>> k(d, p);
    HWY_NAMESPACE::ComposeSteps<V1<T>> steps;
    const Vec3T<T> c5 = values<T>(HWY_NAMESPACE::ComposePixel(d, k, lanes(c), &steps));
    if (trace != nullptr) {
        trace->compose = true;
        trace->c = c;
        trace->c1 = values<T>(steps.c1);
        trace->c2 = values<T>(steps.c2);
        trace->hsv = values<T>(steps.hsv);
        trace->c3 = values<T>(steps.c3);
        trace->Y = value<T>(steps.Y);
        trace->c4 = values<T>(steps.c4);
        trace->c5 = c5;
    }
    return c5;
}

template <typename T>
Vec3T<T> copyPixel(const Vec3T<T>& c) noexcept {
    return values<T>(HWY_NAMESPACE::CopyPixel(D1<T>(), lanes(c)));
}

#define SANDREF_COMPOSE_INSTANTIATE(T)                                                             \
    template Vec3T<T> toneMap(const Vec3T<T>&, T) noexcept;                                        \
    template Vec3T<T> applyContrast(const Vec3T<T>&, T) noexcept;                                  \
    template Vec3T<T> rgbToHsv(const Vec3T<T>&) noexcept;                                          \
    template Vec3T<T> hsvToRgb(const Vec3T<T>&) noexcept;                                          \
    template Vec3T<T> hueShift(const Vec3T<T>&, T) noexcept;                                       \
    template T luminance709(const Vec3T<T>&) noexcept;                                             \
    template Vec3T<T> applySaturation(const Vec3T<T>&, T) noexcept;                                \
    template Vec3T<T> composePixel(const Vec3T<T>&, const ComposeParams&,                          \
                                   ComposeTrace<T>*) noexcept;                                     \
    template Vec3T<T> copyPixel(const Vec3T<T>&) noexcept;
SANDREF_COMPOSE_INSTANTIATE(float)
SANDREF_COMPOSE_INSTANTIATE(double)
#undef SANDREF_COMPOSE_INSTANTIATE

} // namespace sandref
