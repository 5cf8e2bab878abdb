// Per-tile light culling (docs/performance.md, "Lights culled per tile"): the lights that
// provably add nothing to a tile are dropped before it is shaded, which leaves every bit as it is.
#pragma once

#include <cstdint>
#include <vector>

#include "sandref/passes/lighting.h"

namespace sandref::detail {

// The lights that may reach some covered pixel of `r`, in scene order, into `kept`; returns how
// many were culled. A point light with a range is culled when the tile's box lies beyond the
// range (with a margin for the float reconstruction of P: its attenuation is then exactly 0 in
// every pixel); a directional light when every covered pixel's normal faces away from it (and
// the material masks its lobes by N.L). Zero-irradiance lights are left to the per-pixel skip;
// zero is the float C I's, for the double pipeline too, so that both pipelines cull alike.
template <typename T>
std::uint64_t cullTileLights(const LightingFrameT<T>& lf, const GBufferViewT<T>& gb, const Rect& r,
                             std::vector<FrameLightT<T>>& kept);

} // namespace sandref::detail
