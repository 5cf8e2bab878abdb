// Scene -> FrameNeeds (scene/needs.h).
#include "sandref/scene/needs.h"

#include <algorithm>

namespace sandref {

FrameNeeds analyseNeeds(const Scene& scene) {
    FrameNeeds needs;
    const auto on = [&](Layer l) { return scene.layerEnabled(l); };
    bool anySparkle = false;
    for (const Material& m : scene.materials) {
        ShadingParams p = m.shading;
        p.glint.enabled = p.glint.enabled && on(Layer::Glint);
        p.ocean.enabled = p.ocean.enabled && on(Layer::Ocean);
        p.sparkle.enabled = p.sparkle.enabled && on(Layer::Sparkle);
        p.rim.enabled = p.rim.enabled && on(Layer::Rim);
        p.diffuse.enabled = p.diffuse.enabled && on(Layer::Diffuse);
        needs.shading.push_back(p);
        needs.layer[static_cast<int>(Layer::Diffuse)] |= p.diffuse.enabled;
        if (p.sand) {
            needs.layer[static_cast<int>(Layer::Glint)] |= p.glint.enabled;
            needs.layer[static_cast<int>(Layer::Ocean)] |= p.ocean.enabled;
            needs.layer[static_cast<int>(Layer::Sparkle)] |= p.sparkle.enabled;
            needs.layer[static_cast<int>(Layer::Rim)] |= p.rim.enabled;
            anySparkle |= p.sparkle.enabled;
        }
    }
    GBufferLayout& l = needs.gbuffer;
    l.normal = true;
    l.albedo = true;
    l.viewDepth = scene.outputWanted(Output::Depth);
    l.geoNormal = scene.outputWanted(Output::Normal);
    // Roughness feeds only the Oren-Nayar sigma of sand pixels whose diffuse layer runs, so the
    // plane follows the shading parameters with the switches applied, not the material's own.
    const auto usesRoughness = [](const ShadingParams& p) {
        return p.sand && p.diffuse.enabled &&
               (p.diffuse.model == DiffuseModel::OrenNayar ||
                p.diffuse.model == DiffuseModel::OrenNayarContrast);
    };
    needs.shadingReadsRoughness =
        std::any_of(needs.shading.begin(), needs.shading.end(), usesRoughness);
    needs.shadingReadsSparkle = anySparkle;
    l.roughness = scene.outputWanted(Output::Roughness) || needs.shadingReadsRoughness;
    l.metalness = scene.outputWanted(Output::Metalness);
    l.uv = scene.outputWanted(Output::UV);
    // The sparkle value is sampled only where a sand material's sparkle layer runs (0
    // elsewhere); the plane is also kept for the sparkleValue output.
    l.sparkle = anySparkle || scene.outputWanted(Output::SparkleValue);
    l.materialId = scene.outputWanted(Output::Material);
    l.sandMask = scene.outputWanted(Output::SandMask);
    return needs;
}

} // namespace sandref
