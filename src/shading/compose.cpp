// The float Compose terms of shading/compose.h: the vector code of shading/compose-inl.h at one
// lane, compiled for the static (baseline) target only. The image pass (passes/post.cpp)
// compiles the same code for every SIMD target; all of them return the same bits.
#include "sandref/shading/compose.h"

#include <hwy/highway.h>

#include "sandref/shading/compose-inl.h"

namespace sandref {

namespace {

namespace hn = hwy::HWY_NAMESPACE;
using D1 = hn::CappedTag<float, 1>;
using V1 = hn::VFromD<D1>;
using RgbV = HWY_NAMESPACE::Rgb<V1>;

V1 lane(float x) noexcept {
    return hn::Set(D1(), x);
}

float value(V1 v) noexcept {
    return hn::GetLane(v);
}

RgbV lanes(const Vec3& c) noexcept {
    return RgbV{lane(c.x), lane(c.y), lane(c.z)};
}

Vec3 values(const RgbV& c) noexcept {
    return Vec3(value(c.r), value(c.g), value(c.b));
}

// f applied to each channel, in the order r, g, b.
template <class F>
RgbV perChannel(const RgbV& c, const F& f) {
    return RgbV{f(c.r), f(c.g), f(c.b)};
}

} // namespace

Vec3 toneMap(const Vec3& c, float exposure) noexcept {
    const V1 e = lane(exposure);
    return values(perChannel(lanes(c), [&](V1 x) { return HWY_NAMESPACE::ToneMap(D1(), x, e); }));
}

Vec3 applyContrast(const Vec3& c, float k) noexcept {
    const V1 kv = lane(k);
    return values(perChannel(lanes(c), [&](V1 x) { return HWY_NAMESPACE::Contrast(D1(), x, kv); }));
}

Vec3 rgbToHsv(const Vec3& c) noexcept {
    return values(HWY_NAMESPACE::RgbToHsv(D1(), lanes(c)));
}

Vec3 hsvToRgb(const Vec3& hsv) noexcept {
    return values(HWY_NAMESPACE::HsvToRgb(D1(), lanes(hsv)));
}

Vec3 hueShift(const Vec3& c, float dh) noexcept {
    return values(HWY_NAMESPACE::HueShift(D1(), lanes(c), lane(dh)));
}

float luminance709(const Vec3& c) noexcept {
    return value(HWY_NAMESPACE::Luminance709(D1(), lanes(c)));
}

Vec3 applySaturation(const Vec3& c, float saturation) noexcept {
    return values(HWY_NAMESPACE::Saturation(D1(), lanes(c), lane(saturation)));
}

Vec3 composePixel(const Vec3& c, const ComposeParams& p, ComposeTrace<float>* trace) noexcept {
    const D1 d;
    const HWY_NAMESPACE::ComposeConsts<D1> k(d, p);
    HWY_NAMESPACE::ComposeSteps<V1> steps;
    const Vec3 c5 = values(HWY_NAMESPACE::ComposePixel(d, k, lanes(c), &steps));
    if (trace != nullptr) {
        trace->compose = true;
        trace->c = c;
        trace->c1 = values(steps.c1);
        trace->c2 = values(steps.c2);
        trace->hsv = values(steps.hsv);
        trace->c3 = values(steps.c3);
        trace->Y = value(steps.Y);
        trace->c4 = values(steps.c4);
        trace->c5 = c5;
    }
    return c5;
}

Vec3 copyPixel(const Vec3& c) noexcept {
    return values(HWY_NAMESPACE::CopyPixel(D1(), lanes(c)));
}

} // namespace sandref
