#include "sandref/passes/frame_output.h"

#include <glm/gtc/type_ptr.hpp>
#include <algorithm>

#include <OpenImageIO/imageio.h>

#include "sandref/core/error.h"
#include "sandref/core/output_files.h"
#include "sandref/image/image_write.h"

namespace sandref {

namespace {
constexpr int kExrBandRows = 128;
} // namespace

const char* layerName(ELayer l) noexcept {
    switch (l) {
    case ELayer::Diffuse: return "diffuse";
    case ELayer::Ocean: return "ocean";
    case ELayer::Glint: return "glint";
    case ELayer::Sparkle: return "sparkle";
    case ELayer::Rim: return "rim";
    case ELayer::Count: break;
    }
    return "?";
}

std::vector<ExrChannel> exrChannels(const Scene& scene, const Frame& frame) {
    std::vector<ExrChannel> ch;
    const GBuffer& gb = frame.gbuffer;
    auto add3 = [&](const std::string& prefix, const Buffer<float>& v, const char* a,
                    const char* b, const char* c) {
        if (!v.empty()) {
            ch.push_back({prefix + a, v.data(), 3});
            ch.push_back({prefix + b, v.data() + 1, 3});
            ch.push_back({prefix + c, v.data() + 2, 3});
        }
    };
    if (scene.outputWanted(EOutput::Beauty)) {
        const float* b = frame.layers.beauty.data();
        ch.push_back({"R", b, 4});
        ch.push_back({"G", b + 1, 4});
        ch.push_back({"B", b + 2, 4});
        ch.push_back({"A", b + 3, 4});
    }
    if (scene.outputWanted(EOutput::Depth) && !gb.viewDepth.empty()) {
        ch.push_back({"Z", gb.viewDepth.data(), 1});
    }
    if (scene.outputWanted(EOutput::Normal)) {
        add3("N.", gb.geoNormal, "X", "Y", "Z");
    }
    if (scene.outputWanted(EOutput::Albedo)) {
        add3("albedo.", gb.albedo, "R", "G", "B");
    }
    if (scene.outputWanted(EOutput::Roughness) && !gb.roughness.empty()) {
        ch.push_back({"roughness", gb.roughness.data(), 1});
    }
    if (scene.outputWanted(EOutput::Metalness) && !gb.metalness.empty()) {
        ch.push_back({"metalness", gb.metalness.data(), 1});
    }
    if (scene.outputWanted(EOutput::UV) && !gb.uv.empty()) {
        ch.push_back({"uv.U", gb.uv.data(), 2});
        ch.push_back({"uv.V", gb.uv.data() + 1, 2});
    }
    if (scene.outputWanted(EOutput::Layers)) {
        for (int l = 0; l < static_cast<int>(ELayer::Count); ++l) {
            add3(std::string(layerName(static_cast<ELayer>(l))) + ".",
                 frame.layers.layer[static_cast<std::size_t>(l)], "R", "G", "B");
        }
    }
    if (scene.outputWanted(EOutput::ShadingNormal)) {
        add3("Nshade.", gb.normal, "X", "Y", "Z");
    }
    return ch;
}

void writeExrFile(const std::string& file, const std::string& display, const Scene& scene,
                  const Frame& frame) {
    const std::vector<ExrChannel> ch = exrChannels(scene, frame);
    if (ch.empty()) {
        throw RenderError(display + ": no output channels requested (render.outputs is empty)");
    }
    const int W = frame.layers.width, H = frame.layers.height;
    const int nch = static_cast<int>(ch.size());
    OIIO::ImageSpec spec(W, H, nch, OIIO::TypeDesc::FLOAT);
    spec.channelnames.clear();
    for (const ExrChannel& c : ch) {
        spec.channelnames.push_back(c.name);
    }
    spec.alpha_channel = -1;
    spec.z_channel = -1;
    for (int i = 0; i < nch; ++i) {
        if (ch[static_cast<std::size_t>(i)].name == "A") {
            spec.alpha_channel = i;
        } else if (ch[static_cast<std::size_t>(i)].name == "Z") {
            spec.z_channel = i;
        }
    }
    spec.attribute("compression", "zip");
    spec.attribute("Software", std::string("sandref ") + SANDREF_VERSION);
    spec.attribute("sandref:version", SANDREF_VERSION);
    spec.attribute("sandref:scene", scene.file);
    spec.attribute("sandref:sceneSha256", scene.sha256);
    spec.attribute("sandref:settings", scene.resolvedJson);
    spec.attribute("renderTimeSeconds", static_cast<float>(frame.stats.ms.total / 1000.0));
    // GLM stores column-major matrices for column vectors; read row by row that is the same
    // transform in Imath's row-vector convention, which EXR's m44f attributes use.
    const Mat4 w2c(frame.camera.view);
    const Mat4 w2ndc(frame.camera.viewProj);
    spec.attribute("worldToCamera", OIIO::TypeMatrix44, glm::value_ptr(w2c));
    spec.attribute("worldToNDC", OIIO::TypeMatrix44, glm::value_ptr(w2ndc));

    // OpenEXR compresses blocks of 16 scanlines in parallel on its own thread pool.
    OIIO::attribute("threads", std::max(1, frame.stats.threads));
    OIIO::attribute("exr_threads", std::max(1, frame.stats.threads));
    // Interleave a band of scanlines at a time (never the whole image: at 1080p with every
    // channel a full copy would be ~250 MB). A band is a multiple of ZIP's 16-line blocks.
    const int band = std::min(H, kExrBandRows);
    const std::size_t rowValues = static_cast<std::size_t>(W) * ch.size();
    Buffer<float> pixels(rowValues * static_cast<std::size_t>(band));
    writeImageChecked(file, display, "EXR", spec, [&](OIIO::ImageOutput& out) {
        for (int y0 = 0; y0 < H; y0 += band) {
            const int y1 = std::min(H, y0 + band);
            const std::size_t p0 = static_cast<std::size_t>(y0) * static_cast<std::size_t>(W);
            const std::size_t p1 = static_cast<std::size_t>(y1) * static_cast<std::size_t>(W);
            for (std::size_t p = p0; p < p1; ++p) {
                float* dst = pixels.data() + (p - p0) * ch.size();
                for (std::size_t c = 0; c < ch.size(); ++c) {
                    dst[c] = ch[c].plane[p * static_cast<std::size_t>(ch[c].stride)];
                }
            }
            if (!out.write_scanlines(y0, y1, 0, OIIO::TypeDesc::FLOAT, pixels.data())) {
                return false;
            }
        }
        return true;
    });
}

void writePngFile(const std::string& file, const std::string& display, const Frame& frame) {
    const int W = frame.layers.width, H = frame.layers.height;
    OIIO::ImageSpec spec(W, H, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    spec.attribute("Software", std::string("sandref ") + SANDREF_VERSION);
    writeImageChecked(file, display, "PNG", spec, [&](OIIO::ImageOutput& out) {
        return out.write_image(OIIO::TypeDesc::UINT8, frame.srgb8.data());
    });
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
