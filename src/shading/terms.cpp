// The scalar shading terms of shading/common.h, diffuse.h, lobes.h and rim.h: one lane of
// shading/shade-inl.h on the static (baseline) Highway target, for float and double, so the
// analytic tests of those functions test the code the lighting pass runs.
#include <hwy/highway.h>

#include "sandref/shading/diffuse.h"
#include "sandref/shading/lobes.h"
#include "sandref/shading/rim.h"
#include "sandref/shading/shade-inl.h"

namespace sandref {

namespace {

namespace hn = hwy::HWY_NAMESPACE;
namespace L = HWY_NAMESPACE::lanes;

template <typename T>
L::OrenNayarL<L::Lane1<T>> inCoeffs(const OrenNayarCoeffs<T>& c) {
    return L::OrenNayarL<L::Lane1<T>>{L::In1(c.A), L::In1(c.B)};
}

template <typename T>
L::PowBaseL<L::Lane1<T>> inBase(const PowBase<T>& b) {
    return L::PowBaseL<L::Lane1<T>>{L::In1(b.log2x), hn::FirstN(L::Lane1<T>(), b.positive ? 1 : 0)};
}

template <typename T>
PowBase<T> outBase(const L::PowBaseL<L::Lane1<T>>& b) {
    const bool positive = !hn::AllFalse(L::Lane1<T>(), b.positive);
    return PowBase<T>{positive ? hn::GetLane(b.log2x) : T(0), positive};
}

} // namespace

template <typename T>
PowBase<T> makePowBase(T x) noexcept {
    return outBase<T>(L::MakePowBase(L::Lane1<T>(), L::In1(x)));
}

template <typename T>
T powSafe(const PowBase<T>& x, T e) noexcept {
    return hn::GetLane(L::PowSafe(L::Lane1<T>(), inBase(x), e));
}

template <typename T>
T powSafe(T x, T e) noexcept {
    return hn::GetLane(L::PowSafe(L::Lane1<T>(), L::MakePowBase(L::Lane1<T>(), L::In1(x)), e));
}

template <typename T>
HalfVector<T> halfVector(const Vec3T<T>& Lv, const Vec3T<T>& V) noexcept {
    L::MT<L::Lane1<T>> valid;
    const L::V3T<L::Lane1<T>> h = L::HalfVector(L::Lane1<T>(), L::In1(Lv), L::In1(V), valid);
    return HalfVector<T>{L::Lane0<L::Lane1<T>>(h), !hn::AllFalse(L::Lane1<T>(), valid)};
}

template <typename T>
T lambert(T NoL) noexcept {
    return hn::GetLane(L::Lambert(L::Lane1<T>(), L::In1(NoL)));
}

template <typename T>
T contrastDot(const Vec3T<T>& N, const Vec3T<T>& Lv, T ys) noexcept {
    return hn::GetLane(L::ContrastDot(L::Lane1<T>(), L::In1(N), L::In1(Lv), ys));
}

template <typename T>
T diffuseContrast(const Vec3T<T>& N, const Vec3T<T>& Lv, T ys, T g) noexcept {
    return hn::GetLane(L::DiffuseContrast(L::Lane1<T>(), L::In1(N), L::In1(Lv), ys, g));
}

template <typename T>
OrenNayarCoeffs<T> orenNayarCoeffs(T sigma) noexcept {
    const L::OrenNayarL<L::Lane1<T>> c = L::OrenNayarCoeffs(L::Lane1<T>(), L::In1(sigma));
    return OrenNayarCoeffs<T>{hn::GetLane(c.A), hn::GetLane(c.B)};
}

template <typename T>
T orenNayarCosPhi(const Vec3T<T>& N, const Vec3T<T>& Lv, const Vec3T<T>& V, T NoL, T NoV) noexcept {
    return hn::GetLane(L::OrenNayarCosPhi(L::Lane1<T>(), L::In1(N), L::In1(Lv), L::In1(V),
                                          L::In1(NoL), L::In1(NoV)));
}

template <typename T>
T orenNayarCore(T ci, T crRaw, T cosPhi, const OrenNayarCoeffs<T>& c) noexcept {
    return hn::GetLane(
        L::OrenNayarCore(L::Lane1<T>(), L::In1(ci), L::In1(crRaw), L::In1(cosPhi), inCoeffs(c)));
}

template <typename T>
T orenNayar(const Vec3T<T>& N, const Vec3T<T>& Lv, const Vec3T<T>& V,
            const OrenNayarCoeffs<T>& c) noexcept {
    return hn::GetLane(L::OrenNayar(L::Lane1<T>(), L::In1(N), L::In1(Lv), L::In1(V), inCoeffs(c)));
}

template <typename T>
T orenNayarContrast(const Vec3T<T>& N, const Vec3T<T>& Lv, const Vec3T<T>& V, T ys, T g,
                    const OrenNayarCoeffs<T>& c) noexcept {
    return hn::GetLane(
        L::OrenNayarContrast(L::Lane1<T>(), L::In1(N), L::In1(Lv), L::In1(V), ys, g, inCoeffs(c)));
}

template <typename T>
T evalDiffuse(DiffuseModel model, const Vec3T<T>& N, const Vec3T<T>& Lv, const Vec3T<T>& V, T NoL,
              T ys, T g, const OrenNayarCoeffs<T>& c) noexcept {
    return hn::GetLane(L::EvalDiffuse(L::Lane1<T>(), model, L::In1(N), L::In1(Lv), L::In1(V),
                                      L::In1(NoL), ys, g, inCoeffs(c)));
}

template <typename T>
PowBase<T> lobeBase(T c) noexcept {
    return outBase<T>(L::LobeBase(L::Lane1<T>(), L::In1(c)));
}

template <typename T>
T specularLobe(const PowBase<T>& base, T e) noexcept {
    return hn::GetLane(L::SpecularLobe(L::Lane1<T>(), inBase(base), e));
}

template <typename T>
T blinnPhongLobe(const PowBase<T>& NoH, bool hValid, T e) noexcept {
    return hn::GetLane(L::BlinnPhongLobe(L::Lane1<T>(), inBase(NoH),
                                         hn::FirstN(L::Lane1<T>(), hValid ? 1 : 0), e));
}

template <typename T>
Vec3T<T> reflectLight(const Vec3T<T>& Lv, const Vec3T<T>& N, T NoL) noexcept {
    return L::Lane0<L::Lane1<T>>(
        L::ReflectLight(L::Lane1<T>(), L::In1(Lv), L::In1(N), L::In1(NoL)));
}

template <typename T>
T rimFresnel(T NoV, T power) noexcept {
    return hn::GetLane(L::RimFresnel(L::Lane1<T>(), L::In1(NoV), power));
}

#define SANDREF_TERMS_INSTANTIATE(T)                                                               \
    template PowBase<T> makePowBase<T>(T) noexcept;                                                \
    template T powSafe<T>(const PowBase<T>&, T) noexcept;                                          \
    template T powSafe<T>(T, T) noexcept;                                                          \
    template HalfVector<T> halfVector<T>(const Vec3T<T>&, const Vec3T<T>&) noexcept;               \
    template T lambert<T>(T) noexcept;                                                             \
    template T contrastDot<T>(const Vec3T<T>&, const Vec3T<T>&, T) noexcept;                       \
    template T diffuseContrast<T>(const Vec3T<T>&, const Vec3T<T>&, T, T) noexcept;                \
    template OrenNayarCoeffs<T> orenNayarCoeffs<T>(T) noexcept;                                    \
    template T orenNayarCosPhi<T>(const Vec3T<T>&, const Vec3T<T>&, const Vec3T<T>&, T,            \
                                  T) noexcept;                                                     \
    template T orenNayarCore<T>(T, T, T, const OrenNayarCoeffs<T>&) noexcept;                      \
    template T orenNayar<T>(const Vec3T<T>&, const Vec3T<T>&, const Vec3T<T>&,                     \
                            const OrenNayarCoeffs<T>&) noexcept;                                   \
    template T orenNayarContrast<T>(const Vec3T<T>&, const Vec3T<T>&, const Vec3T<T>&, T, T,       \
                                    const OrenNayarCoeffs<T>&) noexcept;                           \
    template T evalDiffuse<T>(DiffuseModel, const Vec3T<T>&, const Vec3T<T>&, const Vec3T<T>&, T,  \
                              T, T, const OrenNayarCoeffs<T>&) noexcept;                           \
    template PowBase<T> lobeBase<T>(T) noexcept;                                                   \
    template T specularLobe<T>(const PowBase<T>&, T) noexcept;                                     \
    template T blinnPhongLobe<T>(const PowBase<T>&, bool, T) noexcept;                             \
    template Vec3T<T> reflectLight<T>(const Vec3T<T>&, const Vec3T<T>&, T) noexcept;               \
    template T rimFresnel<T>(T, T) noexcept;

SANDREF_TERMS_INSTANTIATE(float)
SANDREF_TERMS_INSTANTIATE(double)
#undef SANDREF_TERMS_INSTANTIATE

} // namespace sandref
