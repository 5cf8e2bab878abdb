// The builders of what the lighting pass reads: the G-buffer views of a frame's own G-buffer,
// and the lighting frame (camera, ambient, the lights' C I, the materials' terms).
#include <array>
#include <vector>

#include "sandref/passes/lighting.h"

namespace sandref {

namespace {

template <typename T>
GBufferViewT<T> viewOf(const GBufferT<T>& gb) noexcept {
    GBufferViewT<T> v;
    v.width = gb.width;
    v.height = gb.height;
    v.originX = gb.originX;
    v.originY = gb.originY;
    v.material = gb.material.data();
    const auto one = [](const Buffer<T>& b) {
        return GBufferChannelT<T>{b.empty() ? nullptr : b.data(), 1};
    };
    const auto three = [](const Buffer<T>& b) {
        std::array<GBufferChannelT<T>, 3> c{};
        if (!b.empty()) {
            for (std::size_t k = 0; k < 3; ++k) {
                c[k] = GBufferChannelT<T>{b.data() + k, 3};
            }
        }
        return c;
    };
    v.windowDepth = one(gb.depth);
    v.normal = three(gb.normal);
    v.albedo = three(gb.albedo);
    v.roughness = one(gb.roughness);
    v.sparkle = one(gb.sparkle);
    return v;
}

} // namespace

GBufferView gbufferView(const GBuffer& gb) noexcept {
    return viewOf(gb);
}

GBufferViewT<double> gbufferView(const GBufferT<double>& gb) noexcept {
    return viewOf(gb);
}

template <typename T>
std::vector<FrameLightT<T>> frameLights(const Scene& scene) {
    std::vector<FrameLightT<T>> out;
    out.reserve(scene.lights.size());
    for (const Light& light : scene.lights) {
        out.push_back(FrameLightT<T>{light, lightCI<T>(light)});
    }
    return out;
}

template <typename T>
MaterialConstantsT<T> materialConstants(const ShadingParams& p) {
    MaterialConstantsT<T> mc;
    mc.sand = p.sand;
    ShadingParams asMask = p;
    for (int m = 0; m < 2; ++m) {
        asMask.sand = m == 1;
        mc.terms[static_cast<std::size_t>(m)] = materialTerms<T>(asMask);
    }
    return mc;
}

template <typename T>
LightingFrameT<T> makeLightingFrame(const Scene& scene, const FrameNeeds& needs,
                                    const CameraSetup& cam) {
    LightingFrameT<T> lf;
    lf.camera = cam;
    lf.invViewProj = inverseViewProj<T>(cam);
    lf.ambient = scene.ambient;
    lf.lights = frameLights<T>(scene);
    for (const ShadingParams& p : needs.shading) {
        lf.materials.push_back(materialConstants<T>(p));
    }
    return lf;
}

template std::vector<FrameLight> frameLights(const Scene&);
template std::vector<FrameLightD> frameLights(const Scene&);
template MaterialConstants materialConstants(const ShadingParams&);
template MaterialConstantsT<double> materialConstants(const ShadingParams&);
template LightingFrame makeLightingFrame(const Scene&, const FrameNeeds&, const CameraSetup&);
template LightingFrameD makeLightingFrame(const Scene&, const FrameNeeds&, const CameraSetup&);

} // namespace sandref
