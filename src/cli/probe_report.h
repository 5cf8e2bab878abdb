// The parts of `sandref probe`'s report that the rendered-frame probe (cmd_probe.cpp) and the
// replayed-G-buffer probe (cmd_probe_gbuffer.cpp) share: the lighting pass's values for one
// pixel, the post-processing steps, and the text printer.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "sandref/core/types.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/lighting.h"
#include "sandref/texture/sampler_trace.h"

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

// One texture lookup's trace (texture/sampler_trace.h) as JSON (docs/probe.md, "Texture
// lookups"): `map` names the material's map, `tile` the scale its coordinate was divided by.
template <typename T>
[[nodiscard]] nlohmann::ordered_json lookupReport(const std::string& map, const Texture& tex,
                                                  const SamplerDesc& s, float tile,
                                                  const LookupTraceT<T>& t);

// The pixel's channels as sandref computes them (`ours`, the EXR's names) beside the same
// pixel of a test image (docs/probe.md, "Comparing with a GPU frame: --test"): for each
// channel both have, the difference test - sandref and whether it is within the spec §12.3
// strict and loose rows, and which row the channel is judged by. `map` is --map's text.
struct PixelChannels {
    std::vector<std::pair<std::string, float>> values;
    bool sand = false;              // the pixel's sand mask (the beauty's row where glint is on)
    bool looseOceanSparkle = false; // the material's ocean or sparkle exponent is above 64
};
[[nodiscard]] nlohmann::ordered_json channelReport(const PixelChannels& ours,
                                                   const std::string& testFile,
                                                   const std::string& map, int x, int y);

// Prints nested JSON as indented "key: value" lines.
void printText(const nlohmann::ordered_json& j, int indent);
// Prints a probe's report to stdout: JSON with `asJson`, else as text.
void printReport(const nlohmann::ordered_json& report, bool asJson);

} // namespace sandref::cli
