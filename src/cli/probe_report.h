// The parts of `sandref probe`'s report that the rendered-frame probe (cmd_probe.cpp) and the
// replayed-G-buffer probe (cmd_probe_gbuffer.cpp) share: the lighting pass's values for one
// pixel, the post-processing steps, and the text printer.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include <nlohmann/json.hpp>

#include "sandref/core/types.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/lighting.h"

namespace sandref::cli {

template <int N, typename T>
nlohmann::ordered_json vec(const glm::vec<N, T, glm::defaultp>& v) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (int i = 0; i < N; ++i) {
        a.push_back(v[i]);
    }
    return a;
}

// Shades covered pixel (x, y) of `gb` with shadeGBufferPixel, the trace on, and returns every
// value: P, V, N, rim, each light's vectors, dot products and terms, the layers and the total.
[[nodiscard]] nlohmann::ordered_json lightingReport(const LightingFrame& lf, const GBufferView& gb,
                                                    int x, int y);

// A pixel's accumulation value, the Compose (or Copy) steps recorded in `cp`, the display value
// and its 8-bit code.
[[nodiscard]] nlohmann::ordered_json postReport(const Scene& scene,
                                                const std::array<float, 4>& accumulation,
                                                const std::array<float, 3>& display,
                                                const std::array<std::uint8_t, 3>& srgb8,
                                                const ComposeProbe& cp);
// The same for pixel (x, y) of a whole frame.
[[nodiscard]] nlohmann::ordered_json postReport(const Scene& scene, const Frame& frame,
                                                const ComposeProbe& cp, int x, int y);

// Prints nested JSON as indented "key: value" lines.
void printText(const nlohmann::ordered_json& j, int indent);
// Prints a probe's report to stdout: JSON with `asJson`, else as text.
void printReport(const nlohmann::ordered_json& report, bool asJson);

} // namespace sandref::cli
