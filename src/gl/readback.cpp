// The read-back of the GL port's frame (frame_passes.h): every target read, then laid out as the
// reference's frame, so that passes/frame_output.h names its channels as for `sandref render`.
#include <algorithm>
#include <cstdint>
#include <thread>

#include "frame_passes.h"
#include "sandref/gbuffer/gbuffer.h"

namespace sandref::gl {

ReadBack readTargets(const GeometryTargets& g, const LightingTargets& lit, GLuint composeFbo, int W,
                     int H, bool rowsDown) {
    ReadBack r;
    for (int i = 0; i < 5; ++i) {
        r.g[static_cast<std::size_t>(i)] = readFloats(g.fbo, i, W, H, rowsDown);
    }
    r.depth = readFloats(g.fbo, -1, W, H, rowsDown);
    for (int i = 0; i < 7; ++i) {
        r.lit[static_cast<std::size_t>(i)] = readFloats(lit.fbo, i, W, H, rowsDown);
    }
    r.display = readFloats(composeFbo, 0, W, H, rowsDown);
    r.srgb = readBytes(composeFbo, 1, W, H, rowsDown);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glUseProgram(0);
    glBindVertexArray(0);
    return r;
}

void fillFrame(const Scene& scene, const HostFrame& host, const ReadBack& r, Frame& f) {
    const int W = scene.render.width, H = scene.render.height;
    const std::size_t n = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
    f.camera = host.cam;
    GBufferLayout all;
    all.viewDepth = all.geoNormal = all.normal = all.albedo = true;
    all.roughness = all.metalness = all.uv = all.sparkle = true;
    all.materialId = all.sandMask = true;
    GBuffer& gb = f.gbuffer;
    gb.allocate(W, H, all);
    f.layers.width = W;
    f.layers.height = H;
    f.layers.beauty.assign(4 * n, 0.0f);
    const bool wantLayers = scene.outputWanted(Output::Layers);
    for (std::size_t l = 0; l < f.layers.layer.size(); ++l) {
        if (wantLayers && host.needs.layer[l]) {
            f.layers.layer[l].assign(3 * n, 0.0f);
        }
    }
    f.display.assign(3 * n, 0.0f);
    f.srgb8.assign(3 * n, 0);
    f.layers.position.assign(3 * n, 0.0f);
    std::fill(gb.materialId.begin(), gb.materialId.end(), -1.0f);
    std::fill(gb.sandMask.begin(), gb.sandMask.end(), 0.0f);
    for (std::size_t i = 0; i < n; ++i) {
        for (int c = 0; c < 4; ++c) {
            f.layers.beauty[4 * i + static_cast<std::size_t>(c)] =
                r.lit[0][4 * i + static_cast<std::size_t>(c)];
        }
        for (int c = 0; c < 3; ++c) {
            const std::size_t k = static_cast<std::size_t>(c);
            for (std::size_t l = 0; l < f.layers.layer.size(); ++l) {
                if (!f.layers.layer[l].empty()) {
                    f.layers.layer[l][3 * i + k] = r.lit[1 + l][4 * i + k];
                }
            }
            f.display[3 * i + k] = r.display[4 * i + k];
            f.srgb8[3 * i + k] = r.srgb[4 * i + k];
        }
        gb.depth[i] = r.depth[i];
        const float id = r.g[1][4 * i + 3];
        if (!(id >= 0.0f)) {
            continue; // nothing drawn: every plane keeps its empty value
        }
        gb.material[i] = static_cast<std::uint16_t>(id);
        gb.materialId[i] = id;
        for (int c = 0; c < 3; ++c) {
            const std::size_t k = static_cast<std::size_t>(c);
            gb.albedo[3 * i + k] = r.g[0][4 * i + k];
            gb.normal[3 * i + k] = r.g[1][4 * i + k];
            gb.geoNormal[3 * i + k] = r.g[3][4 * i + k];
            f.layers.position[3 * i + k] = r.lit[6][4 * i + k];
        }
        gb.sandMask[i] = r.g[0][4 * i + 3];
        gb.roughness[i] = r.g[2][4 * i];
        gb.metalness[i] = r.g[2][4 * i + 1];
        gb.sparkle[i] = r.g[2][4 * i + 2];
        gb.viewDepth[i] = r.g[2][4 * i + 3];
        gb.uv[2 * i] = r.g[4][4 * i];
        gb.uv[2 * i + 1] = r.g[4][4 * i + 1];
    }
    f.stats.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

} // namespace sandref::gl
