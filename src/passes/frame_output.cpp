#include "sandref/passes/frame_output.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>

#include <glm/gtc/type_ptr.hpp>

#include "sandref/core/error.h"
#include "sandref/core/output_files.h"
#include "sandref/scene/scene_loader.h"

namespace sandref {

const char* layerName(Layer l) noexcept {
    switch (l) {
    case Layer::Diffuse: return "diffuse";
    case Layer::Ocean: return "ocean";
    case Layer::Glint: return "glint";
    case Layer::Sparkle: return "sparkle";
    case Layer::Rim: return "rim";
    case Layer::Count: break;
    }
    return "?";
}

std::vector<ExrChannel> exrChannels(const Scene& scene, const Frame& frame) {
    std::vector<ExrChannel> ch;
    const GBuffer& gb = frame.gbuffer;
    auto add3 = [&](const std::string& prefix, const Buffer<float>& v, const char* a, const char* b,
                    const char* c) {
        if (!v.empty()) {
            ch.push_back({prefix + a, v.data(), 3});
            ch.push_back({prefix + b, v.data() + 1, 3});
            ch.push_back({prefix + c, v.data() + 2, 3});
        }
    };
    if (scene.outputWanted(Output::Beauty)) {
        const float* b = frame.layers.beauty.data();
        ch.push_back({"R", b, 4});
        ch.push_back({"G", b + 1, 4});
        ch.push_back({"B", b + 2, 4});
        ch.push_back({"A", b + 3, 4});
    }
    if (scene.outputWanted(Output::Depth) && !gb.viewDepth.empty()) {
        ch.push_back({"Z", gb.viewDepth.data(), 1});
    }
    if (scene.outputWanted(Output::Normal)) {
        add3("N.", gb.geoNormal, "X", "Y", "Z");
    }
    if (scene.outputWanted(Output::Albedo)) {
        add3("albedo.", gb.albedo, "R", "G", "B");
    }
    if (scene.outputWanted(Output::Roughness) && !gb.roughness.empty()) {
        ch.push_back({"roughness", gb.roughness.data(), 1});
    }
    if (scene.outputWanted(Output::Metalness) && !gb.metalness.empty()) {
        ch.push_back({"metalness", gb.metalness.data(), 1});
    }
    if (scene.outputWanted(Output::UV) && !gb.uv.empty()) {
        ch.push_back({"uv.U", gb.uv.data(), 2});
        ch.push_back({"uv.V", gb.uv.data() + 1, 2});
    }
    if (scene.outputWanted(Output::Layers)) {
        for (int l = 0; l < static_cast<int>(Layer::Count); ++l) {
            add3(std::string(layerName(static_cast<Layer>(l))) + ".",
                 frame.layers.layer[static_cast<std::size_t>(l)], "R", "G", "B");
        }
    }
    if (scene.outputWanted(Output::ShadingNormal)) {
        add3("Nshade.", gb.normal, "X", "Y", "Z");
    }
    // The G-buffer contract's remaining planes (spec §2; docs/gpu-porting.md §2). An empty plane
    // (a replayed frame has no G-buffer of its own) gives no channel.
    if (scene.outputWanted(Output::WindowDepth) && !gb.depth.empty()) {
        ch.push_back({"windowDepth", gb.depth.data(), 1});
    }
    if (scene.outputWanted(Output::Position)) {
        add3("P.", frame.layers.position, "X", "Y", "Z");
    }
    if (scene.outputWanted(Output::Material) && !gb.materialId.empty()) {
        ch.push_back({"materialId", gb.materialId.data(), 1});
    }
    if (scene.outputWanted(Output::SparkleValue) && !gb.sparkle.empty()) {
        ch.push_back({"sparkleValue", gb.sparkle.data(), 1});
    }
    if (scene.outputWanted(Output::SandMask) && !gb.sandMask.empty()) {
        ch.push_back({"sandMask", gb.sandMask.data(), 1});
    }
    if (scene.outputWanted(Output::Compose)) {
        add3("compose.", frame.display, "R", "G", "B");
    }
    return ch;
}

std::vector<ExrAttribute> exrAttributes(const Scene& scene, const Frame& frame) {
    // GLM stores column-major matrices for column vectors; read row by row that is the same
    // transform in Imath's row-vector convention, which EXR's m44f attributes use.
    const auto matrix = [](const DMat4& m) {
        const Mat4 f(m);
        ExrMatrix out{};
        std::copy_n(glm::value_ptr(f), out.size(), out.begin());
        return out;
    };
    const int n = scene.render.samplesPerPixel;
    std::string sampling = "1 sample at the pixel centre";
    if (n > 1) {
        const PixelFilter& f = scene.render.pixelFilter;
        char radius[32];
        std::snprintf(radius, sizeof radius, "%g", f.radius);
        sampling = std::to_string(n) + " samples per pixel, " +
                   (f.type == PixelFilterType::Box
                        ? std::string("box filter over the pixel")
                        : "gaussian filter of radius " + std::string(radius) + " px");
    }
    // The operating mode (docs/accuracy.md): the truth preset is double, 256 samples, box.
    const bool dbl = scene.render.precision == Precision::Double;
    std::string mode = "custom";
    if (!dbl && n == 1) {
        mode = "match";
    } else if (dbl && n == 256 && scene.render.pixelFilter.type == PixelFilterType::Box) {
        mode = "truth";
    }
    return {{"sandref:version", std::string(SANDREF_VERSION)},
            {"sandref:scene", scene.file},
            {"sandref:sceneSha256", scene.sha256},
            {"sandref:settings", scene.resolvedJson},
            {"sandref:samplesPerPixel", static_cast<float>(n)},
            {"sandref:pixelSampling", sampling},
            {"sandref:precision", std::string(dbl ? "double" : "float")},
            {"sandref:mode", mode},
            {"renderTimeSeconds", static_cast<float>(frame.stats.ms.total / 1000.0)},
            {"worldToCamera", matrix(frame.camera.view)},
            {"worldToNDC", matrix(frame.camera.viewProj)}};
}

std::string regionText(const Rect& r) {
    return std::to_string(r.x0) + "," + std::to_string(r.y0) + "," + std::to_string(r.x1) + "," +
           std::to_string(r.y1);
}

std::vector<ExrAttribute> renderExrAttributes(const Scene& scene, const Frame& frame,
                                              const Rect& region) {
    std::vector<ExrAttribute> a = exrAttributes(scene, frame);
    a.push_back({"sandref:renderKey", renderKey(scene)});
    if (!region.empty()) {
        a.push_back({"sandref:region", regionText(region)});
    }
    return a;
}

void writeExrFile(const std::string& file, const std::string& display, const Scene& scene,
                  const Frame& frame, const Rect& region) {
    const std::vector<ExrChannel> ch = exrChannels(scene, frame);
    if (ch.empty()) {
        throw RenderError(display + ": no output channels requested (render.outputs is empty)");
    }
    writeExrFile(file, display, frame.layers.width, frame.layers.height, ch,
                 renderExrAttributes(scene, frame, region), frame.stats.threads,
                 scene.render.exrCompression, region);
}

void writePngFile(const std::string& file, const std::string& display, const Frame& frame,
                  const Rect& region) {
    if (region.empty()) {
        writePngFile(file, display, frame.layers.width, frame.layers.height, frame.srgb8.data());
        return;
    }
    // The region's rows, side by side.
    const std::size_t rw = 3 * static_cast<std::size_t>(region.width());
    std::vector<std::uint8_t> rgb(rw * static_cast<std::size_t>(region.height()));
    for (int y = region.y0; y < region.y1; ++y) {
        std::copy_n(frame.srgb8.data() + 3 * (static_cast<std::size_t>(y) *
                                                  static_cast<std::size_t>(frame.layers.width) +
                                              static_cast<std::size_t>(region.x0)),
                    rw, rgb.data() + rw * static_cast<std::size_t>(y - region.y0));
    }
    writePngFile(file, display, region.width(), region.height(), rgb.data());
}

void writeExr(const std::string& path, const Scene& scene, const Frame& frame) {
    OutputSet outs;
    writeExrFile(outs.add(path), path, scene, frame);
    outs.commit();
}

void writePng(const std::string& path, const Frame& frame) {
    OutputSet outs;
    writePngFile(outs.add(path), path, frame);
    outs.commit();
}

} // namespace sandref
