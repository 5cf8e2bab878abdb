// The shared parts of `sandref probe`'s report (probe_report.h).
#include "probe_report.h"

#include <iostream>
#include <string>
#include <vector>

#include "sandref/passes/frame_output.h"
#include "sandref/shading/shader.h"

namespace sandref::cli {

using nlohmann::ordered_json;

ordered_json lightingReport(const LightingFrame& lf, const GBufferView& gb, int x, int y) {
    ShadeTrace<float> tr;
    const ShadedPixel sp = shadeGBufferPixel(lf, gb, x, y, &tr);
    const ShadeResult<float>& r = sp.result;
    ordered_json l;
    l["P"] = vec(sp.P);
    l["V"] = vec(tr.V);
    l["N"] = vec(tr.N);
    l["normalFallback"] = tr.normalFallback;
    l["sandMask"] = sp.sand;
    l["NoV"] = tr.NoV;
    l["ambient"] = vec(tr.ambient);
    l["rimRaw"] = tr.rimRaw;
    l["rim"] = vec(tr.rim);
    l["lightsReaching"] = sp.lightsReaching;
    l["lightsSkipped"] = sp.lightsSkipped;
    ordered_json la = ordered_json::array();
    for (int k = 0; k < tr.tracedLights; ++k) {
        const LightTerms<float>& t = tr.lights[k];
        la.push_back(ordered_json{{"L", vec(t.L)},
                                  {"E", vec(t.E)},
                                  {"NoL", t.NoL},
                                  {"mask", t.mask},
                                  {"H", vec(t.H)},
                                  {"hValid", t.hValid},
                                  {"NoH", t.NoH},
                                  {"R", vec(t.R)},
                                  {"VoR", t.VoR},
                                  {"diffuseRaw", t.diffuse.raw},
                                  {"diffuse", vec(t.diffuse.contribution)},
                                  {"oceanRaw", t.ocean.raw},
                                  {"oceanWeighted", vec(t.ocean.weighted)},
                                  {"ocean", vec(t.ocean.contribution)},
                                  {"glintRaw", t.glint.raw},
                                  {"glintWeighted", vec(t.glint.weighted)},
                                  {"glint", vec(t.glint.contribution)},
                                  {"sparkleRaw", t.sparkle.raw},
                                  {"sparkleWeighted", vec(t.sparkle.weighted)},
                                  {"sparkle", vec(t.sparkle.contribution)}});
    }
    l["lights"] = la;
    if (tr.lightCount > tr.tracedLights) {
        l["lightsNotListed"] = tr.lightCount - tr.tracedLights;
    }
    ordered_json layers;
    for (int k = 0; k < static_cast<int>(Layer::Count); ++k) {
        layers[layerName(static_cast<Layer>(k))] = vec(r.layer[k]);
    }
    l["layers"] = layers;
    l["total"] = vec(r.total);
    return l;
}

ordered_json postReport(const Scene& scene, const std::array<float, 4>& accumulation,
                        const std::array<float, 3>& display,
                        const std::array<std::uint8_t, 3>& srgb8, const ComposeProbe& cp) {
    ordered_json c;
    c["accumulation"] = accumulation;
    c["mode"] = scene.render.compose.enabled ? "compose" : "copy";
    if (cp.filled) {
        const ComposeTrace<float>& t = cp.trace;
        c["bloom"] = vec(t.bloom);
        c["inputWithBloom"] = vec(t.c);
        if (scene.render.compose.enabled) {
            c["toneMapped"] = vec(t.c1);
            c["contrast"] = vec(t.c2);
            c["hsv"] = vec(t.hsv);
            c["hueShifted"] = vec(t.c3);
            c["luminance"] = t.Y;
            c["saturated"] = vec(t.c4);
            c["filtered"] = vec(t.c5);
        }
    }
    c["display"] = display;
    c["srgb8"] = srgb8;
    return c;
}

ordered_json postReport(const Scene& scene, const Frame& frame, const ComposeProbe& cp, int x,
                        int y) {
    const std::size_t p =
        static_cast<std::size_t>(y) * static_cast<std::size_t>(frame.layers.width) +
        static_cast<std::size_t>(x);
    const std::array<float, 4> acc = {frame.layers.beauty[4 * p], frame.layers.beauty[4 * p + 1],
                                      frame.layers.beauty[4 * p + 2],
                                      frame.layers.beauty[4 * p + 3]};
    const std::array<float, 3> display = {frame.display[3 * p], frame.display[3 * p + 1],
                                          frame.display[3 * p + 2]};
    const std::array<std::uint8_t, 3> srgb8 = {frame.srgb8[3 * p], frame.srgb8[3 * p + 1],
                                               frame.srgb8[3 * p + 2]};
    return postReport(scene, acc, display, srgb8, cp);
}

// Prints nested JSON as indented "key: value" lines.
void printText(const ordered_json& j, int indent) {
    for (auto it = j.begin(); it != j.end(); ++it) {
        const std::string pad(static_cast<std::size_t>(indent), ' ');
        const std::string key =
            j.is_array() ? "[" + std::to_string(it - j.begin()) + "]" : it.key();
        if (it->is_object() || (it->is_array() && !it->empty() && it->front().is_structured())) {
            std::cout << pad << key << ":\n";
            printText(*it, indent + 2);
        } else {
            std::cout << pad << key << ": " << it->dump() << '\n';
        }
    }
}

void printReport(const ordered_json& report, bool asJson) {
    if (asJson) {
        std::cout << report.dump(2) << '\n';
    } else {
        printText(report, 0);
    }
}

} // namespace sandref::cli
