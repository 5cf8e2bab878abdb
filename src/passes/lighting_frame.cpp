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

std::vector<FrameLight> frameLights(const Scene& scene) {
    std::vector<FrameLight> out;
    out.reserve(scene.lights.size());
    for (const Light& light : scene.lights) {
        // spec §2: C I, in float and in double
        out.push_back(FrameLight{light, light.color * light.intensity,
                                 DVec3(light.color) * static_cast<double>(light.intensity)});
    }
    return out;
}

MaterialConstants materialConstants(const ShadingParams& p) {
    MaterialConstants mc;
    mc.sand = p.sand;
    ShadingParams asMask = p;
    for (int m = 0; m < 2; ++m) {
        asMask.sand = m == 1;
        mc.terms[static_cast<std::size_t>(m)] = materialTerms<float>(asMask);
        mc.termsDouble[static_cast<std::size_t>(m)] = materialTerms<double>(asMask);
    }
    return mc;
}

LightingFrame makeLightingFrame(const Scene& scene, const FrameNeeds& needs,
                                const CameraSetup& cam) {
    LightingFrame lf;
    lf.camera = cam;
    lf.ambient = scene.ambient;
    lf.lights = frameLights(scene);
    for (const ShadingParams& p : needs.shading) {
        lf.materials.push_back(materialConstants(p));
    }
    return lf;
}

} // namespace sandref
