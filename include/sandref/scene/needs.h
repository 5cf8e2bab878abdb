// What a frame needs: the one place where the scene's layer switches (render.layers) and
// requested outputs (render.outputs) are turned into per-material shading parameters and the
// G-buffer planes to allocate. Every later stage reads FrameNeeds, never the switches.
#pragma once

#include <array>
#include <vector>

#include "sandref/gbuffer/gbuffer.h"
#include "sandref/scene/scene.h"
#include "sandref/shading/params.h"

namespace sandref {

struct FrameNeeds {
    // Per material: its ShadingParams with the frame's layer switches applied (a layer that is
    // off for the frame is off in every material).
    std::vector<ShadingParams> shading;
    std::array<bool, static_cast<int>(Layer::Count)> layer{}; // on in at least one material
    GBufferLayout gbuffer;
    // What the lighting pass reads besides N, albedo, position and material (a stored G-buffer
    // must hold these, `sandref relight`): roughness for an Oren-Nayar sand material whose
    // diffuse layer runs, the sparkle value for a sand material whose sparkle layer runs.
    bool shadingReadsRoughness = false;
    bool shadingReadsSparkle = false;
    // Layer planes and the shading position kept for a debug view (render.debugViews) without
    // the EXR asking for them: a layer's plane when a view shows the layer and the frame needs
    // it, the position plane for the view "P". The G-buffer planes the views read are in
    // `gbuffer` (docs/debug-views.md).
    std::array<bool, static_cast<int>(Layer::Count)> layerPlane{};
    bool positionPlane = false;
};

[[nodiscard]] FrameNeeds analyseNeeds(const Scene& scene);

} // namespace sandref
