// gatherLights: the lighting pass's light gathering (shading/lights-inl.h) at one lane of the
// static Highway target, for the tests (passes/detail/lighting_internal.h).
#include <vector>

#include "sandref/passes/detail/lighting_internal.h"

#include <hwy/highway.h>

#include "sandref/shading/lights-inl.h"

namespace sandref {

namespace {
namespace hn = hwy::HWY_NAMESPACE;
namespace ln = HWY_NAMESPACE::lanes; // the static target's code, used at one lane
using D1 = hn::CappedTag<float, 1>;
} // namespace

std::size_t gatherLights(std::span<const FrameLight> lights, const Vec3& P, LightSample<float>* out,
                         std::uint64_t& skipped) noexcept {
    const D1 d;
    std::uint64_t reaching = 0;
    std::size_t n = 0;
    ln::ForEachLight(d, lights, ln::Set3(d, P), hn::FirstN(d, 1), reaching, skipped,
                     [&](const ln::V3T<D1>& L, const ln::V3T<D1>& E, ln::MT<D1>) {
                         out[n++] = LightSample<float>{ln::Lane0<D1>(L), ln::Lane0<D1>(E)};
                     });
    return n;
}

std::size_t gatherLights(const Scene& scene, const Vec3& P, LightSample<float>* out,
                         std::uint64_t& skipped) {
    const std::vector<FrameLight> lights = frameLights(scene);
    return gatherLights(lights, P, out, skipped);
}

} // namespace sandref
