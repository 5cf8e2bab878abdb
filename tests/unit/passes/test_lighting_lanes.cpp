// The lighting pass on SIMD lanes against the same code at one lane (shadeGBufferPixel, what
// `sandref probe` traces): bit for bit on random G-buffers with every material kind, layer and
// light type, and the edge cases of spec §3, for every SIMD target this CPU runs, several tile
// sizes, with and without a stored position and sand-mask plane.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "sandref/core/simd.h"
#include "sandref/core/tiles.h"
#include "sandref/gbuffer/gbuffer.h"
#include "sandref/passes/camera.h"
#include "sandref/passes/detail/lighting_internal.h"
#include "sandref/passes/lighting.h"
#include "sandref/scene/scene.h"
#include "sandref/shading/detail/shade_pixel.h"
#include "support/bits.h"
#include "support/simd.h"

#include <hwy/highway.h>

#include "sandref/shading/lights-inl.h" // ViewVector at one lane

using namespace sandref;

namespace {

constexpr int kW = 37, kH = 23; // odd sizes: partial vectors at every tile and row end

// Materials covering every diffuse model, the sand mask, disabled layers and edge exponents.
std::vector<ShadingParams> materials() {
    std::vector<ShadingParams> out;
    ShadingParams all; // contrast diffuse, glint, ocean, rim, sparkle, masked specular
    all.sparkle.enabled = true;
    out.push_back(all);
    ShadingParams on = all; // Oren-Nayar, unmasked specular, huge exponents
    on.diffuse.model = DiffuseModel::OrenNayar;
    on.maskSpecByNdotL = false;
    on.glint.exponent = 1e6f;
    on.sparkle.exponent = 0.0f;
    out.push_back(on);
    ShadingParams onc = all; // Oren-Nayar contrast, exponent 0 lobes
    onc.diffuse.model = DiffuseModel::OrenNayarContrast;
    onc.ocean.exponent = 0.0f;
    onc.rim.power = 0.0f;
    out.push_back(onc);
    ShadingParams plain = all; // not sand: plain Lambert only
    plain.sand = false;
    out.push_back(plain);
    ShadingParams noDiffuse = all; // sand without the diffuse layer, Lambert model otherwise
    noDiffuse.diffuse.enabled = false;
    noDiffuse.rim.enabled = false;
    out.push_back(noDiffuse);
    ShadingParams lambert = all;
    lambert.diffuse.model = DiffuseModel::Lambert;
    lambert.glint.enabled = false;
    out.push_back(lambert);
    ShadingParams dark = plain; // not sand and no diffuse: ambient only
    dark.diffuse.enabled = false;
    out.push_back(dark);
    return out;
}

LightingFrame frame(const CameraSetup& cam) {
    LightingFrame lf;
    lf.camera = cam;
    lf.invViewProj = inverseViewProj<float>(cam);
    lf.ambient = Vec3{0.11f, 0.13f, 0.17f};
    Light sun;
    lf.lights.push_back(FrameLight{sun, sun.color * sun.intensity});
    Light grazing; // nearly in the ground plane
    grazing.direction = Vec3{0.9999f, 0.0141418f, 0.0f};
    lf.lights.push_back(FrameLight{grazing, Vec3{0.5f, 0.6f, 0.7f}});
    Light black; // zero irradiance: skipped
    lf.lights.push_back(FrameLight{black, Vec3{0.0f}});
    Light point; // inverse square with a range that cuts part of the image off
    point.type = LightType::Point;
    point.position = Vec3{0.5f, 1.5f, -2.0f};
    point.range = 6.0f;
    lf.lights.push_back(FrameLight{point, Vec3{4.0f, 3.0f, 2.0f}});
    Light flat = point; // no falloff, a hard range
    flat.falloff = Falloff::None;
    flat.position = Vec3{-1.0f, 0.3f, -4.0f};
    flat.range = 3.5f;
    lf.lights.push_back(FrameLight{flat, Vec3{0.3f, 0.2f, 0.1f}});
    Light far = point; // beyond its range everywhere
    far.position = Vec3{0.0f, 500.0f, 0.0f};
    far.range = 1.0f;
    lf.lights.push_back(FrameLight{far, Vec3{1.0f}});
    for (const ShadingParams& p : materials()) {
        lf.materials.push_back(materialConstants(p));
    }
    return lf;
}

// A G-buffer of random pixels: holes, every material, normals that are zero, NaN, grazing,
// back-facing or unnormalised, albedo, roughness and sparkle values in and out of [0, 1].
GBuffer randomGBuffer(std::uint32_t seed, std::size_t materialCount) {
    GBufferLayout l;
    l.roughness = true;
    l.sparkle = true;
    GBuffer gb;
    gb.allocate(kW, kH, l);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f), u01(0.0f, 1.0f);
    std::uniform_int_distribution<int> pick(0, 15);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) {
            const std::size_t i = gb.index(x, y);
            int kind = pick(rng);
            // Every third row is covered by one material from end to end: full vectors of one
            // key that the pass shades during its scan, on every target's lane count.
            const bool wholeRow = y % 3 == 2;
            if (wholeRow && kind < 4) {
                kind += 4;
            }
            if (kind == 0) {
                gb.material[i] = GBuffer::kNoMaterial;
                continue;
            }
            // Long runs of one material (as in a frame), with some pixels of the others.
            gb.material[i] = static_cast<std::uint16_t>(
                wholeRow   ? static_cast<std::size_t>(y / 3) % materialCount
                : kind < 4 ? static_cast<std::size_t>(kind) % materialCount
                           : static_cast<std::size_t>((x / 9 + y / 5)) % materialCount);
            gb.depth[i] = 0.2f + 0.79f * u01(rng);
            Vec3 n{u(rng), u01(rng), u(rng)};
            switch (kind) {
            case 4: n = Vec3{0.0f}; break;                       // zero: (0, 1, 0) fallback
            case 5: n = Vec3{nan, 0.5f, 0.5f}; break;            // NaN guard
            case 6: n = Vec3{1.0f, 0.0f, 0.0f}; break;           // N.L = 0 for a vertical sun
            case 7: n = Vec3{0.0f, -1.0f, 0.0f}; break;          // back-facing
            case 8: n = Vec3{0.0f, 0.0f, 1.0f}; break;           // towards the camera's side
            case 9: n = n * 1e-7f; break;                        // below the normalise epsilon
            case 10: n = Vec3{1e-20f, 1.0f, 0.0f} * 3.0f; break; // unnormalised
            default: break;
            }
            gb.normal[3 * i] = n.x;
            gb.normal[3 * i + 1] = n.y;
            gb.normal[3 * i + 2] = n.z;
            for (int c = 0; c < 3; ++c) {
                gb.albedo[3 * i + static_cast<std::size_t>(c)] = u01(rng);
            }
            gb.roughness[i] = kind == 11 ? 0.0f : u01(rng);
            gb.sparkle[i] = kind == 12 ? 0.0f : 2.0f * u01(rng);
        }
    }
    return gb;
}

CameraSetup camera() {
    Camera c;
    c.eye = DVec3{0.3, 2.0, 6.0};
    c.target = DVec3{0.0, 0.0, -3.0};
    c.fovYDeg = 55.0;
    c.near = 0.1;
    c.far = 100.0;
    return makeCameraSetup(c, kW, kH);
}

struct Mismatch {
    int count = 0;
    std::string first;
};

void compare(const char* what, float got, float want, int x, int y, Mismatch& mm) {
    if (!test::sameBits(got, want)) {
        if (mm.count++ == 0) {
            mm.first = std::string(what) + " at (" + std::to_string(x) + ", " + std::to_string(y) +
                       "): " + std::to_string(got) + " vs " + std::to_string(want);
        }
    }
}

// Runs the pass on `view` and checks every pixel against shadeGBufferPixel.
void checkPass(const LightingFrame& lf, const GBufferView& view, int tileSize) {
    FrameNeeds needs;
    needs.layer.fill(true);
    const Vec3 bg{0.25f, 0.5f, 0.75f};
    LayerBuffers out;
    allocateLayerBuffers(out, kW, kH, needs, true, true, bg);
    RenderStats stats;
    lightingPass(lf, view, tileSize, out, stats);

    // A frame's way (renderPrepared): no fill first; shadeTile writes the nothing-drawn values
    // of each tile's uncovered pixels on its scan. Quiet NaN beforehand shows any pixel left
    // unwritten; the result equals the filled pass's bit for bit.
    LayerBuffers fused;
    allocateLayerBuffers(fused, kW, kH, needs, true, true, bg, /*fill=*/false);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::fill(fused.beauty.begin(), fused.beauty.end(), nan);
    std::fill(fused.position.begin(), fused.position.end(), nan);
    for (Buffer<float>& plane : fused.layer) {
        std::fill(plane.begin(), plane.end(), nan);
    }
    const TileGrid grid(kW, kH, tileSize);
    LightingCounts counts;
    for (int t = 0; t < grid.count(); ++t) {
        shadeTile(lf, view, grid.rect(t), fused, counts, &bg);
    }
    CHECK(test::sameBits(fused.beauty, out.beauty));
    CHECK(test::sameBits(fused.position, out.position));
    for (std::size_t l = 0; l < out.layer.size(); ++l) {
        CHECK(test::sameBits(fused.layer[l], out.layer[l]));
    }
    CHECK(counts.shaded == stats.pixelsShaded);
    CHECK(counts.evaluations == stats.lightEvaluations);
    CHECK(counts.skipped == stats.lightsSkipped);
    CHECK(counts.badNormals == stats.badNormals);
    CHECK(counts.tiles == stats.tilesShaded);

    Mismatch mm;
    std::uint64_t shaded = 0, evals = 0, skipped = 0, bad = 0;
    for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) {
            const std::size_t i = view.index(x, y);
            if (view.material[i] == GBuffer::kNoMaterial) {
                compare("background", out.beauty[4 * i], bg.x, x, y, mm);
                compare("alpha", out.beauty[4 * i + 3], 0.0f, x, y, mm);
                continue;
            }
            const ShadedPixel sp = shadeGBufferPixel(lf, view, x, y, nullptr);
            ShadeTrace<float> tr;
            const ShadedPixel traced = shadeGBufferPixel(lf, view, x, y, &tr);
            ++shaded;
            evals += sp.lightsReaching;
            skipped += sp.lightsSkipped;
            bad += sp.result.normalFallback ? 1u : 0u;
            for (int c = 0; c < 3; ++c) {
                compare("beauty", out.beauty[4 * i + static_cast<std::size_t>(c)],
                        sp.result.total[c], x, y, mm);
                compare("traced total", traced.result.total[c], sp.result.total[c], x, y, mm);
                compare("trace total", tr.total[c], sp.result.total[c], x, y, mm);
                compare("position", out.position[3 * i + static_cast<std::size_t>(c)], sp.P[c], x,
                        y, mm);
                for (std::size_t l = 0; l < out.layer.size(); ++l) {
                    compare("layer", out.layer[l][3 * i + static_cast<std::size_t>(c)],
                            sp.result.layer[l][c], x, y, mm);
                }
            }
            compare("alpha", out.beauty[4 * i + 3], 1.0f, x, y, mm);
            CHECK(tr.lightCount == static_cast<int>(sp.lightsReaching));
        }
    }
    INFO(mm.first);
    CHECK(mm.count == 0);
    CHECK(stats.pixelsShaded == shaded);
    CHECK(stats.lightEvaluations == evals);
    CHECK(stats.lightsSkipped == skipped);
    CHECK(stats.badNormals == bad);
    CHECK(shaded > 0);
    CHECK(bad > 0);
    CHECK(skipped > shaded); // the black and the distant light, and parts of the ranged ones
}

} // namespace

TEST_CASE("lighting pass: SIMD lanes equal the one-lane path bit for bit on every target",
          "[lighting][simd]") {
    const CameraSetup cam = camera();
    const LightingFrame lf = frame(cam);
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
        const GBuffer gb = randomGBuffer(seed, lf.materials.size());
        const GBufferView frameView = gbufferView(gb);
        // A stored G-buffer's view (`sandref relight`): world positions and a per-pixel M.
        std::vector<float> position(3 * gb.depth.size()), mask(gb.depth.size());
        for (int y = 0; y < kH; ++y) {
            for (int x = 0; x < kW; ++x) {
                const std::size_t i = gb.index(x, y);
                const Vec3 P = reconstructPosition(cam, x, y, gb.depth[i]);
                for (int c = 0; c < 3; ++c) {
                    position[3 * i + static_cast<std::size_t>(c)] = P[c];
                }
                mask[i] = (x + 2 * y) % 3 == 0 ? 0.25f : 0.75f;
            }
        }
        GBufferView stored = frameView;
        for (std::size_t c = 0; c < 3; ++c) {
            stored.position[c] = GBufferChannel{position.data() + c, 3};
        }
        stored.sandMask = GBufferChannel{mask.data(), 1};
        GBufferView bare = frameView; // no roughness or sparkle plane: their defaults
        bare.roughness = GBufferChannel{};
        bare.sparkle = GBufferChannel{};
        bare.albedo = {};
        test::forEachSimdTarget([&](const SimdTarget&) {
            for (const int tile : {8, 16, 64}) {
                INFO("tile " << tile << ", seed " << seed);
                checkPass(lf, frameView, tile);
                checkPass(lf, stored, tile);
                checkPass(lf, bare, tile);
            }
        });
    }
}

TEST_CASE("lighting pass: the one-lane path is shadePixel with the gathered lights",
          "[lighting][simd]") {
    const CameraSetup cam = camera();
    const LightingFrame lf = frame(cam);
    const GBuffer gb = randomGBuffer(7, lf.materials.size());
    const GBufferView view = gbufferView(gb);
    int checked = 0;
    for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) {
            const std::size_t i = gb.index(x, y);
            if (!gb.covered(i)) {
                continue;
            }
            const ShadedPixel sp = shadeGBufferPixel(lf, view, x, y, nullptr);
            std::vector<LightSample<float>> lights(lf.lights.size());
            std::uint64_t skipped = 0;
            const std::size_t n = gatherLights(lf.lights, sp.P, lights.data(), skipped);
            REQUIRE(n == sp.lightsReaching);
            REQUIRE(skipped == sp.lightsSkipped);
            ShadeInput<float> in;
            {
                namespace hn = hwy::HWY_NAMESPACE;
                namespace ln = HWY_NAMESPACE::lanes;
                const hn::CappedTag<float, 1> d;
                in.V = ln::Lane0<decltype(d)>(
                    ln::ViewVector(d, cam.eye, cam.forward, ln::Set3(d, sp.P)));
            }
            in.N = Vec3{gb.normal[3 * i], gb.normal[3 * i + 1], gb.normal[3 * i + 2]};
            in.albedo = Vec3{gb.albedo[3 * i], gb.albedo[3 * i + 1], gb.albedo[3 * i + 2]};
            in.roughness = gb.roughness[i];
            in.sparkle = gb.sparkle[i];
            const MaterialConstants& mc = lf.materials[gb.material[i]];
            const ShadeResult<float> r =
                shadePixel<float>(in, mc.terms[mc.sand ? 1 : 0], lf.ambient,
                                  std::span<const LightSample<float>>(lights.data(), n));
            for (int c = 0; c < 3; ++c) {
                REQUIRE(test::sameBits(r.total[c], sp.result.total[c]));
            }
            ++checked;
        }
    }
    CHECK(checked > 500);
}
