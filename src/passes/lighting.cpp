// Deferred lighting pass: G-buffer view -> accumulation buffers (beauty + one plane per layer).
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>

#include <tbb/parallel_for.h>

#include "sandref/core/parallel.h"
#include "sandref/core/tiles.h"
#include "sandref/passes/frame.h"
#include "sandref/passes/lighting.h"
#include "sandref/shading/common.h"
#include "sandref/shading/shader.h"

namespace sandref {

void allocateLayerBuffers(LayerBuffers& out, int width, int height, const FrameNeeds& needs,
                          bool wantLayerPlanes, bool wantPosition, const Vec3& background) {
    out.width = width;
    out.height = height;
    const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    // Beauty starts as the background (alpha 0), layer planes as 0; the lighting pass
    // overwrites covered pixels. resize() keeps an earlier frame's memory; every value is then
    // written by the parallel fill below, so nothing of that frame survives.
    resizeForOverwrite(out.beauty, 4 * n);
    std::array<float*, static_cast<int>(Layer::Count)> planes{};
    for (std::size_t l = 0; l < out.layer.size(); ++l) {
        Buffer<float>& plane = out.layer[l];
        if (wantLayerPlanes && needs.layer[l]) {
            resizeForOverwrite(plane, 3 * n);
            planes[l] = plane.data();
        } else {
            plane.clear();
            plane.shrink_to_fit(); // a layer this frame does not need holds no memory
        }
    }
    if (wantPosition) {
        resizeForOverwrite(out.position, 3 * n);
    } else {
        out.position.clear();
        out.position.shrink_to_fit();
    }
    float* position = wantPosition ? out.position.data() : nullptr;
    parallelFor(tbb::blocked_range<std::size_t>(0, n, 65536),
                [&](const tbb::blocked_range<std::size_t>& r) {
                    if (position != nullptr) {
                        std::fill(position + 3 * r.begin(), position + 3 * r.end(), 0.0f);
                    }
                    for (std::size_t i = r.begin(); i != r.end(); ++i) {
                        out.beauty[4 * i] = background.x;
                        out.beauty[4 * i + 1] = background.y;
                        out.beauty[4 * i + 2] = background.z;
                        out.beauty[4 * i + 3] = 0.0f;
                    }
                    for (float* plane : planes) {
                        if (plane != nullptr) {
                            std::fill(plane + 3 * r.begin(), plane + 3 * r.end(), 0.0f);
                        }
                    }
                });
}

Vec3 reconstructPosition(const CameraSetup& cam, int x, int y, float depth) noexcept {
    // Spec §2: ndc of the pixel centre with the row py counted bottom-up (GL window rows; image
    // rows y run down), each operation in the written order.
    const float W = static_cast<float>(cam.width), H = static_cast<float>(cam.height);
    const float px = static_cast<float>(x);
    const float py = static_cast<float>(cam.height - 1 - y);
    const float nx = (2.0f * (px + 0.5f)) / W - 1.0f;
    const float ny = (2.0f * (py + 0.5f)) / H - 1.0f;
    const float nz = 2.0f * depth - 1.0f;
    // Spec §2: h = ((M[0] ndc.x + M[1] ndc.y) + M[2] ndc.z) + M[3], column by column, per
    // component. GLM's mat4 * vec4 adds the products pairwise, which rounds differently.
    const Mat4& M = cam.invViewProjF;
    Vec4 h{0.0f};
    for (int c = 0; c < 4; ++c) {
        h[c] = ((M[0][c] * nx + M[1][c] * ny) + M[2][c] * nz) + M[3][c];
    }
    return Vec3{h.x / h.w, h.y / h.w, h.z / h.w};
}

GBufferView gbufferView(const GBuffer& gb) noexcept {
    GBufferView v;
    v.width = gb.width;
    v.height = gb.height;
    v.originX = gb.originX;
    v.originY = gb.originY;
    v.material = gb.material.data();
    const auto one = [](const Buffer<float>& b) {
        return GBufferChannel{b.empty() ? nullptr : b.data(), 1};
    };
    const auto three = [](const Buffer<float>& b) {
        std::array<GBufferChannel, 3> c{};
        if (!b.empty()) {
            for (std::size_t k = 0; k < 3; ++k) {
                c[k] = GBufferChannel{b.data() + k, 3};
            }
        }
        return c;
    };
    v.windowDepth = one(gb.depth);
    v.normal = three(gb.normal);
    v.albedo = three(gb.albedo);
    v.roughness = one(gb.roughness);
    v.sparkle = one(gb.sparkle);
    return v;
}

std::vector<FrameLight> frameLights(const Scene& scene) {
    std::vector<FrameLight> out;
    out.reserve(scene.lights.size());
    for (const Light& light : scene.lights) {
        out.push_back(FrameLight{light, light.color * light.intensity}); // spec §2: C I
    }
    return out;
}

LightingFrame makeLightingFrame(const Scene& scene, const FrameNeeds& needs,
                                const CameraSetup& cam) {
    LightingFrame lf;
    lf.camera = cam;
    lf.ambient = scene.ambient;
    lf.lights = frameLights(scene);
    for (const ShadingParams& p : needs.shading) {
        MaterialConstants mc;
        mc.sand = p.sand;
        ShadingParams asMask = p;
        for (int m = 0; m < 2; ++m) {
            asMask.sand = m == 1;
            mc.terms[static_cast<std::size_t>(m)] = materialTerms<float>(asMask);
        }
        lf.materials.push_back(mc);
    }
    return lf;
}

std::size_t gatherLights(std::span<const FrameLight> lights, const Vec3& P, LightSample<float>* out,
                         std::uint64_t& skipped) noexcept {
    std::size_t n = 0;
    for (const FrameLight& fl : lights) {
        const Light& light = fl.light;
        if (light.type == LightType::Directional) {
            const Vec3& E = fl.CI; // spec §2: C I per channel
            if (E.x == 0.0f && E.y == 0.0f && E.z == 0.0f) {
                ++skipped;
                continue;
            }
            out[n++] = LightSample<float>{light.direction, E};
        } else {
            const Vec3 d = light.position - P;
            const float dist = std::sqrt(lengthSq(d));
            const float att = pointLightAttenuation(light, dist);
            const Vec3 E = fl.CI * att; // spec §2: C I first
            if (!(dist > 0.0f) || (E.x == 0.0f && E.y == 0.0f && E.z == 0.0f)) {
                ++skipped; // out of range, zero intensity, or the light sits on the surface
                continue;
            }
            out[n++] = LightSample<float>{d / dist, E};
        }
    }
    return n;
}

std::size_t gatherLights(const Scene& scene, const Vec3& P, LightSample<float>* out,
                         std::uint64_t& skipped) {
    const std::vector<FrameLight> lights = frameLights(scene);
    return gatherLights(lights, P, out, skipped);
}

namespace {

Vec3 channels3(const std::array<GBufferChannel, 3>& c, std::size_t i, float absent) noexcept {
    if (!c[0].present()) {
        return Vec3{absent};
    }
    return Vec3{c[0].at(i), c[1].at(i), c[2].at(i)};
}

} // namespace

ShadedPixel shadeGBufferPixel(const LightingFrame& lf, const GBufferView& gb, int x, int y,
                              std::span<LightSample<float>> lights,
                              ShadeTrace<float>* trace) noexcept {
    ShadedPixel sp;
    const std::size_t i = gb.index(x, y);
    const CameraSetup& cam = lf.camera;
    // Spec §2 / §12.3: a stored world position is used as it is; otherwise P is reconstructed
    // from the window depth.
    sp.P = gb.hasPosition() ? channels3(gb.position, i, 0.0f)
                            : reconstructPosition(cam, x, y, gb.windowDepth.at(i));
    ShadeInput<float> in;
    in.V = viewVector(cam.eye, sp.P, cam.forward);
    in.N = channels3(gb.normal, i, 0.0f);
    in.albedo = channels3(gb.albedo, i, 1.0f);
    in.roughness = gb.roughness.present() ? gb.roughness.at(i) : 1.0f;
    in.sparkle = gb.sparkle.present() ? gb.sparkle.at(i) : 0.0f;
    const MaterialConstants& mc = lf.materials[gb.material[i]];
    sp.sand = gb.sandMask.present() ? gb.sandMask.at(i) >= 0.5f : mc.sand;
    sp.lightsReaching = gatherLights(lf.lights, sp.P, lights.data(), sp.lightsSkipped);
    sp.result = shadePixel<float>(
        in, mc.terms[sp.sand ? 1 : 0], lf.ambient,
        std::span<const LightSample<float>>(lights.data(), sp.lightsReaching), trace);
    return sp;
}

void lightingPass(const LightingFrame& lf, const GBufferView& gb, int tileSize, LayerBuffers& out,
                  RenderStats& stats) {
    const int W = gb.width, H = gb.height;
    const TileGrid grid(W, H, tileSize);
    std::atomic<std::uint64_t> shaded{0}, evals{0}, skippedAll{0}, bad{0}, tiles{0};
    grid.parallelForEach([&](int, const Rect& tile) {
        const auto [x0, y0, x1, y1] = tile;
        std::vector<LightSample<float>> lights(lf.lights.size());
        std::uint64_t nShaded = 0, nEvals = 0, nSkipped = 0, nBad = 0;
        for (int y = y0; y < y1; ++y) {
            for (int x = x0; x < x1; ++x) {
                const std::size_t i = gb.index(x, y);
                if (gb.material[i] == GBuffer::kNoMaterial) {
                    continue; // coverage comes from the G-buffer: no material, nothing drawn
                }
                const ShadedPixel sp = shadeGBufferPixel(lf, gb, x, y, lights, nullptr);
                const ShadeResult<float>& r = sp.result;
                nEvals += sp.lightsReaching;
                nSkipped += sp.lightsSkipped;
                nBad += r.normalFallback ? 1u : 0u;
                out.beauty[4 * i] = r.total.x;
                out.beauty[4 * i + 1] = r.total.y;
                out.beauty[4 * i + 2] = r.total.z;
                out.beauty[4 * i + 3] = 1.0f;
                for (std::size_t l = 0; l < out.layer.size(); ++l) {
                    Buffer<float>& plane = out.layer[l];
                    if (!plane.empty()) {
                        plane[3 * i] = r.layer[l].x;
                        plane[3 * i + 1] = r.layer[l].y;
                        plane[3 * i + 2] = r.layer[l].z;
                    }
                }
                if (!out.position.empty()) {
                    out.position[3 * i] = sp.P.x;
                    out.position[3 * i + 1] = sp.P.y;
                    out.position[3 * i + 2] = sp.P.z;
                }
                ++nShaded;
            }
        }
        if (nShaded == 0) {
            return; // a tile without coverage: nothing shaded, not counted
        }
        shaded += nShaded;
        evals += nEvals;
        skippedAll += nSkipped;
        bad += nBad;
        ++tiles;
    });
    stats.pixelsShaded = shaded.load();
    stats.lightEvaluations = evals.load();
    stats.lightsSkipped = skippedAll.load();
    stats.badNormals = bad.load();
    stats.tilesShaded = tiles.load();
}

} // namespace sandref
