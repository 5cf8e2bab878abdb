// Scene -> FrameNeeds (scene/needs.h).
#include "sandref/scene/needs.h"

#include <algorithm>

namespace sandref {

static_assert(debugViewLayer(DebugViewKind::Diffuse) == static_cast<int>(Layer::Diffuse) &&
                  debugViewLayer(DebugViewKind::Ocean) == static_cast<int>(Layer::Ocean) &&
                  debugViewLayer(DebugViewKind::Glint) == static_cast<int>(Layer::Glint) &&
                  debugViewLayer(DebugViewKind::Sparkle) == static_cast<int>(Layer::Sparkle) &&
                  debugViewLayer(DebugViewKind::Rim) == static_cast<int>(Layer::Rim),
              "the colour-layer views are in Layer order");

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
    // What the debug views read (docs/debug-views.md); none requested, nothing changes.
    for (const DebugView& v : scene.render.debugViews) {
        switch (v.kind) {
        case DebugViewKind::Z: l.viewDepth = true; break;
        case DebugViewKind::N: l.geoNormal = true; break;
        case DebugViewKind::Roughness: l.roughness = true; break;
        case DebugViewKind::Metalness: l.metalness = true; break;
        case DebugViewKind::UV: l.uv = true; break;
        case DebugViewKind::SparkleValue: l.sparkle = true; break;
        case DebugViewKind::SandMask: l.sandMask = true; break;
        case DebugViewKind::Diffuse:
        case DebugViewKind::Ocean:
        case DebugViewKind::Glint:
        case DebugViewKind::Sparkle:
        case DebugViewKind::Rim: {
            const auto layer = static_cast<std::size_t>(debugViewLayer(v.kind));
            needs.layerPlane[layer] = needs.layer[layer];
            break;
        }
        case DebugViewKind::P: needs.positionPlane = true; break;
        case DebugViewKind::MipLevel:
        case DebugViewKind::AnisoProbes:
        case DebugViewKind::GlitterTexel:
            l.uv = true; // the lookup's coordinate and footprint, as the resolve formed them
            l.uvDerivatives = true;
            break;
        // Always present (N shade, albedo, window depth, material ids), or read from the
        // G-buffer the frame has (lights per tile).
        case DebugViewKind::Albedo:
        case DebugViewKind::Nshade:
        case DebugViewKind::WindowDepth:
        case DebugViewKind::MaterialId:
        case DebugViewKind::LightsPerTile:
        case DebugViewKind::Count: break;
        }
    }
    return needs;
}

} // namespace sandref
