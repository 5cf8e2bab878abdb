// The scalar normal operations of surface/normals.h: one lane of surface/normals-inl.h on the
// static (baseline) Highway target, for float and double.
#include "sandref/surface/normals.h"

#include <hwy/highway.h>

#include "sandref/surface/normals-inl.h"

namespace sandref {

namespace L = HWY_NAMESPACE::lanes;

template <typename T>
TangentFrame<T> worldPlanarFrame(const Vec3T<T>& n) noexcept {
    const L::FrameL<L::Lane1<T>> f = L::WorldPlanarFrame(L::Lane1<T>(), L::In1(n));
    TangentFrame<T> r;
    r.normal = n;
    r.tangent = L::Lane0<L::Lane1<T>>(f.tangent);
    r.bitangent = L::Lane0<L::Lane1<T>>(f.bitangent);
    return r;
}

template <typename T>
Vec3T<T> applyTangentFrame(const Vec3T<T>& nt, const Vec3T<T>& t, const Vec3T<T>& b,
                           const Vec3T<T>& n) noexcept {
    return L::Lane0<L::Lane1<T>>(
        L::ApplyTangentFrame(L::Lane1<T>(), L::In1(nt), L::In1(t), L::In1(b), L::In1(n)));
}

template <typename T>
Vec3T<T> slerp(const Vec3T<T>& a, const Vec3T<T>& b, T t) noexcept {
    const L::Lane1<T> d;
    return L::Lane0<L::Lane1<T>>(L::Slerp(d, L::In1(a), L::In1(b), L::In1(t)));
}

template <typename T>
Vec3T<T> rnm(const Vec3T<T>& base, const Vec3T<T>& detail) noexcept {
    return L::Lane0<L::Lane1<T>>(L::Rnm(L::Lane1<T>(), L::In1(base), L::In1(detail)));
}

template <typename T>
Vec3T<T> composeShadingNormal(const Vec3T<T>& nSmall, const Vec3T<T>& nWavy,
                              const Vec3T<T>& nGlitter, T s, T ps, T kd, T kg) noexcept {
    const L::Lane1<T> d;
    return L::Lane0<L::Lane1<T>>(L::ComposeShadingNormal(d, L::In1(nSmall), L::In1(nWavy),
                                                         L::In1(nGlitter), L::In1(s), ps, kd, kg));
}

template <typename T>
Vec3T<T> decodeNormal(const Vec3T<T>& c) noexcept {
    return L::Lane0<L::Lane1<T>>(L::DecodeNormal(L::Lane1<T>(), L::In1(c)));
}

#define SANDREF_NORMALS_INSTANTIATE(T)                                                             \
    template TangentFrame<T> worldPlanarFrame<T>(const Vec3T<T>&) noexcept;                        \
    template Vec3T<T> applyTangentFrame<T>(const Vec3T<T>&, const Vec3T<T>&, const Vec3T<T>&,      \
                                           const Vec3T<T>&) noexcept;                              \
    template Vec3T<T> slerp<T>(const Vec3T<T>&, const Vec3T<T>&, T) noexcept;                      \
    template Vec3T<T> rnm<T>(const Vec3T<T>&, const Vec3T<T>&) noexcept;                           \
    template Vec3T<T> composeShadingNormal<T>(const Vec3T<T>&, const Vec3T<T>&, const Vec3T<T>&,   \
                                              T, T, T, T) noexcept;                                \
    template Vec3T<T> decodeNormal<T>(const Vec3T<T>&) noexcept;

SANDREF_NORMALS_INSTANTIATE(float)
SANDREF_NORMALS_INSTANTIATE(double)
#undef SANDREF_NORMALS_INSTANTIATE

} // namespace sandref
