// Scene -> FrameNeeds (scene/needs.h).
#include "sandref/scene/needs.h"

#include <algorithm>

namespace sandref {

FrameNeeds analyseNeeds(const Scene& scene) {
    FrameNeeds needs;
    const auto on = [&](ELayer l) { return scene.layerEnabled(l); };
    bool anySparkle = false;
    for (const Material& m : scene.materials) {
        ShadingParams p = m.shading;
        p.glint.enabled = p.glint.enabled && on(ELayer::Glint);
        p.ocean.enabled = p.ocean.enabled && on(ELayer::Ocean);
        p.sparkle.enabled = p.sparkle.enabled && on(ELayer::Sparkle);
        p.rim.enabled = p.rim.enabled && on(ELayer::Rim);
        p.diffuse.enabled = p.diffuse.enabled && on(ELayer::Diffuse);
        needs.shading.push_back(p);
        needs.layer[static_cast<int>(ELayer::Diffuse)] |= p.diffuse.enabled;
        if (p.sand) {
            needs.layer[static_cast<int>(ELayer::Glint)] |= p.glint.enabled;
            needs.layer[static_cast<int>(ELayer::Ocean)] |= p.ocean.enabled;
            needs.layer[static_cast<int>(ELayer::Sparkle)] |= p.sparkle.enabled;
            needs.layer[static_cast<int>(ELayer::Rim)] |= p.rim.enabled;
            anySparkle |= p.sparkle.enabled;
        }
    }
    GBufferLayout& l = needs.gbuffer;
    l.normal = true;
    l.albedo = true;
    l.viewDepth = scene.outputWanted(EOutput::Depth);
    l.geoNormal = scene.outputWanted(EOutput::Normal);
    // Roughness feeds only the Oren-Nayar sigma of sand pixels whose diffuse layer runs, so the
    // plane follows the shading parameters with the switches applied, not the material's own.
    const auto usesRoughness = [](const ShadingParams& p) {
        return p.sand && p.diffuse.enabled &&
               (p.diffuse.model == DiffuseModel::OrenNayar ||
                p.diffuse.model == DiffuseModel::OrenNayarContrast);
    };
    l.roughness = scene.outputWanted(EOutput::Roughness) ||
                  std::any_of(needs.shading.begin(), needs.shading.end(), usesRoughness);
    l.metalness = scene.outputWanted(EOutput::Metalness);
    l.uv = scene.outputWanted(EOutput::UV);
    l.sparkle = anySparkle;
    return needs;
}

} // namespace sandref
