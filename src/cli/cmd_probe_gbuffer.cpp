// `sandref probe SCENE X Y --gbuffer FILE`: one pixel of a replayed G-buffer, with the same
// lighting and post report as the probe of a rendered frame (probe_report.h) and the G-buffer
// values read from the file in place of the rasterizer's.
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "gbuffer_options.h"
#include "probe_report.h"
#include "probe_scene.h"
#include "sandref/core/error.h"
#include "sandref/core/parallel.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/frame_output.h"
#include "sandref/passes/lighting.h"

namespace sandref::cli {

int runProbeGBuffer(const SceneOptions& so, const ProbeOptions& po, const GBufferImportOptions& gi,
                    int x, int y) {
    using nlohmann::ordered_json;
    const std::string& gbuffer = po.gbuffer;
    const ThreadLimit limit(so.threads);
    relight::GBufferImage image = relight::readGBufferFile(gbuffer, gi);
    Scene scene;
    if (po.like.empty()) {
        scene = loadReplayScene(so, image);
    } else {
        // The reference's settings; the G-buffer must be of its size.
        scene = loadProbeScene(so, po.like).scene;
        requireOneSample(scene, "a stored G-buffer holds");
        if (scene.render.width != image.width || scene.render.height != image.height) {
            throw InputError(image.file + ": the G-buffer is " + std::to_string(image.width) + "x" +
                             std::to_string(image.height) + ", " + po.like + " is " +
                             std::to_string(scene.render.width) + "x" +
                             std::to_string(scene.render.height));
        }
    }
    if (x < 0 || y < 0 || x >= scene.render.width || y >= scene.render.height) {
        throw InputError("probe: pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                         ") is outside the " + std::to_string(scene.render.width) + "x" +
                         std::to_string(scene.render.height) + " image");
    }
    const FrameNeeds needs = analyseNeeds(scene);
    const relight::ImportedGBuffer g = relight::importGBuffer(std::move(image), scene, needs, gi);
    const GBufferView& v = g.view;

    // The whole frame is relit: Compose's bloom reads every pixel.
    ComposeProbe cp;
    cp.x = x;
    cp.y = y;
    RenderOptions opts;
    opts.composeProbe = &cp;
    Frame frame;
    frame.camera = makeCameraSetup(scene.camera, scene.render.width, scene.render.height);
    shadeFrame(scene, needs, v, opts, frame);

    ordered_json out;
    out["scene"] = scene.file;
    out["gbufferFile"] = gbuffer;
    out["pixel"] = {x, y};
    out["image"] = {scene.render.width, scene.render.height};
    const std::size_t i = v.index(x, y);
    const std::uint16_t m = v.material[i];
    if (m == GBuffer::kNoMaterial) {
        out["covered"] = false;
        out["background"] = vec(scene.render.background);
    } else {
        out["covered"] = true;
        const auto three = [i](const std::array<GBufferChannel, 3>& c) {
            return ordered_json::array({c[0].at(i), c[1].at(i), c[2].at(i)});
        };
        ordered_json gj;
        gj["material"] = scene.materials[m].name;
        if (v.windowDepth.present()) {
            gj["depth"] = v.windowDepth.at(i);
        }
        if (v.hasPosition()) {
            gj["position"] = three(v.position);
        }
        gj["positionSource"] = g.storedPosition ? "stored" : "reconstructed";
        gj["shadingNormal"] = three(v.normal);
        gj["albedo"] = three(v.albedo);
        if (v.sandMask.present()) {
            gj["sandMask"] = v.sandMask.at(i) >= 0.5f;
        }
        if (v.roughness.present()) {
            gj["roughness"] = v.roughness.at(i);
        }
        if (v.sparkle.present()) {
            gj["sparkle"] = v.sparkle.at(i);
        }
        gj["channelsRead"] = g.read;
        out["gbuffer"] = gj;
        out["lighting"] = lightingReport(makeLightingFrame(scene, needs, frame.camera), v, x, y);
    }
    out["post"] = postReport(scene, frame, cp, x, y);
    // Every channel of the relit frame's EXR at the pixel (as sandref relight writes it).
    PixelChannels pc;
    for (const ExrChannel& c : exrChannels(scene, frame)) {
        pc.values.emplace_back(c.name, c.plane[i * static_cast<std::size_t>(c.stride)]);
    }
    if (m != GBuffer::kNoMaterial) {
        const Material& mat = scene.materials[m];
        pc.sand = v.sandMask.present() ? v.sandMask.at(i) >= 0.5f : mat.shading.sand;
        pc.looseOceanSparkle =
            mat.shading.ocean.exponent > 64.0f || mat.shading.sparkle.exponent > 64.0f;
    }
    ordered_json ch;
    for (const auto& [name, value] : pc.values) {
        ch[name] = value;
    }
    out["channels"] = ch;
    if (scene.render.precision == Precision::Double) {
        out["note"] = "channels: the double lighting pass and post; lighting and post traced in "
                      "float";
    }
    if (!po.test.empty()) {
        out["comparison"] = channelReport(pc, po.test, po.testChannelMap(), x, y);
    }
    printReport(out, po.json);
    return kExitOk;
}

} // namespace sandref::cli
