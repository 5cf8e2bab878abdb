// The resolve's vector stage (surface/surface_lanes.cpp, docs/performance.md "Resolve (SIMD)"): on
// every SIMD target, every covered pixel of the G-buffer holds the bits resolvePixel (one lane,
// what `sandref probe` reports) computes for it, for the shipped scenes that take every path of
// the normal pipeline: glitter only (dunes), glitter + both detail maps + sparkles + an albedo
// map on OBJ meshes (all-layers), mesh-UV tangents (pillar), and every thread count and tile
// size giving the same G-buffer; the planes that hold a material's constants at every pixel.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "sandref/core/parallel.h"
#include "sandref/core/tiles.h"
#include "sandref/passes/frame.h"
#include "sandref/scene/scene_loader.h"
#include "sandref/surface/surface.h"
#include "support/bits.h"
#include "support/cli.h"
#include "support/frames.h"
#include "support/simd.h"

using namespace sandref;

namespace {

bool same2(const Buffer<float>& plane, std::size_t i, const Vec2& v) {
    return test::sameBits(plane[2 * i], v.x) && test::sameBits(plane[2 * i + 1], v.y);
}

bool same3(const Buffer<float>& plane, std::size_t i, const Vec3& v) {
    return test::sameBits(plane[3 * i], v.x) && test::sameBits(plane[3 * i + 1], v.y) &&
           test::sameBits(plane[3 * i + 2], v.z);
}

// A shipped scene at 200x120 in tiles of `tile` pixels, with `extra` overrides after those.
Scene smallScene(const std::string& name, int tile, const std::vector<Override>& extra = {}) {
    std::vector<Override> overrides = {{"render.width", "200"},
                                       {"render.height", "120"},
                                       {"render.tileSize", std::to_string(tile)}};
    overrides.insert(overrides.end(), extra.begin(), extra.end());
    return loadScene(test::kSource + "/scenes/" + name + ".json", overrides);
}

} // namespace

TEST_CASE("resolve: the G-buffer of every SIMD target holds resolvePixel's bits",
          "[resolve][simd]") {
    const std::string name = GENERATE(as<std::string>{}, "dunes", "all-layers", "pillar");
    const std::string derivatives = GENERATE(as<std::string>{}, "coarse", "fine");
    INFO("scene " << name << ", " << derivatives << " derivatives");
    const Scene scene = smallScene(name, 32, {{"render.derivatives", derivatives}});
    RenderStats st;
    const PreparedFrame pf = prepareFrame(scene, st);
    const ResolveContext ctx = pf.resolveContext(scene);
    test::forEachSimdTarget([&](const SimdTarget&) {
        RenderStats rs;
        const Frame f = renderPrepared(scene, pf, RenderOptions{}, rs);
        const GBuffer& gb = f.gbuffer;
        REQUIRE(!gb.normal.empty());
        REQUIRE(!gb.geoNormal.empty());
        // The same resolve into a G-buffer with every plane, the quad derivatives included
        // (the vector stores write runs of whole quads, the rest pixel by pixel).
        GBufferLayout every;
        every.viewDepth = every.geoNormal = every.normal = every.albedo = true;
        every.uv = every.uvDerivatives = every.sparkle = true;
        GBuffer all;
        all.allocate(gb.width, gb.height, every);
        const TileGrid grid(gb.width, gb.height, 32);
        for (int t = 0; t < grid.count(); ++t) {
            resolveRect(ctx, grid.rect(t), all);
        }
        int mismatched = 0, otherPlanes = 0;
        const int covered = test::forEachCoveredPixel(pf, [&](int x, int y, std::uint32_t tri) {
            const std::size_t i = gb.index(x, y);
            // `all` stores the derivatives, so every triangle computes them (the normals do
            // not depend on them where no map is looked up).
            const QuadDerivatives d = needsDerivatives(ctx, tri, all.layout)
                                          ? quadDerivatives(ctx, tri, x, y)
                                          : QuadDerivatives{};
            const PixelSurface s = resolvePixel(ctx, tri, x, y, d, nullptr);
            const bool ok = same3(gb.normal, i, s.normal) && same3(gb.geoNormal, i, s.geoNormal) &&
                            test::sameBits(gb.depth[i], s.depth);
            mismatched += ok ? 0 : 1;
            // Every other per-pixel plane (the vector stores write runs of whole quads, the
            // rest pixel by pixel).
            const bool rest =
                same3(all.normal, i, s.normal) && same3(all.geoNormal, i, s.geoNormal) &&
                test::sameBits(all.depth[i], s.depth) && same2(all.uv, i, s.uv) &&
                same2(all.duvdx, i, s.duvdx) && same2(all.duvdy, i, s.duvdy) &&
                same3(all.albedo, i, s.albedo) && test::sameBits(all.viewDepth[i], s.viewDepth) &&
                test::sameBits(all.sparkle[i], s.sparkle) && all.material[i] == s.material;
            otherPlanes += rest ? 0 : 1;
        });
        CHECK(covered > 5000);
        CHECK(mismatched == 0);
        CHECK(otherPlanes == 0);
    });
}

TEST_CASE(
    "resolve: batches mixing pixels with and without a vertex normal hold resolvePixel's bits",
    "[resolve][simd]") {
    // The normal maps are looked up only for the pixels of a batch whose vertex normal has a
    // direction; a batch with both kinds passes the lookups the columns of the wanted pixels
    // and scatters the results back. The dunes' height field with the normals of every third
    // band of vertices zeroed: the triangles inside a band have no direction, their neighbours
    // do, and batches mix both.
    const Scene scene = smallScene("dunes", 32);
    RenderStats st;
    PreparedFrame pf = prepareFrame(scene, st);
    for (std::size_t k = 0; k < pf.geometry.normals.size(); ++k) {
        if ((k / 97) % 3 == 0) {
            pf.geometry.normals[k] = Vec3(0.0f);
        }
    }
    const ResolveContext ctx = pf.resolveContext(scene);
    test::forEachSimdTarget([&](const SimdTarget&) {
        GBufferLayout every;
        every.viewDepth = every.geoNormal = every.normal = every.albedo = true;
        GBuffer gb;
        gb.allocate(scene.render.width, scene.render.height, every);
        const TileGrid grid(gb.width, gb.height, 32);
        for (int t = 0; t < grid.count(); ++t) {
            resolveRect(ctx, grid.rect(t), gb);
        }
        int mismatched = 0, withNormal = 0, without = 0;
        const int covered = test::forEachCoveredPixel(pf, [&](int x, int y, std::uint32_t tri) {
            const std::size_t i = gb.index(x, y);
            const PixelSurface s =
                resolvePixel(ctx, tri, x, y, quadDerivatives(ctx, tri, x, y), nullptr);
            const bool ok = same3(gb.normal, i, s.normal) && same3(gb.geoNormal, i, s.geoNormal);
            mismatched += ok ? 0 : 1;
            const bool has = s.normal != Vec3(0.0f);
            withNormal += has ? 1 : 0;
            without += has ? 0 : 1;
        });
        CHECK(covered > 5000);
        CHECK(withNormal > 1000);
        CHECK(without > 1000);
        CHECK(mismatched == 0);
    });
}

TEST_CASE("resolve: every target's quad lanes hold evalPixel's values and their quad differences",
          "[resolve][simd]") {
    // The resolve evaluates each 2x2 quad on the planes of every triangle with a pixel in it
    // (four lanes per triangle) and takes the quad derivatives as differences between the
    // lanes. The reference here is evalPixel (the rasterizer's scalar evaluation) at each pixel
    // centre of the quad, the mapping coordinate interpolated in interp's order
    // ((a0 w0 + a1 w1) + a2 w2; mesh UVs times uvScale), and the differences of spec §6:
    // coarse from the quad's top-left pixel, fine within the pixel's row and column.
    const std::string name = GENERATE(as<std::string>{}, "dunes", "pillar");
    const std::string derivatives = GENERATE(as<std::string>{}, "coarse", "fine");
    INFO("scene " << name << ", " << derivatives << " derivatives");
    const Scene scene = smallScene(name, 16, {{"render.derivatives", derivatives}});
    const bool coarse = derivatives == "coarse";
    RenderStats st;
    const PreparedFrame pf = prepareFrame(scene, st);
    const ResolveContext ctx = pf.resolveContext(scene);
    const Geometry& geo = pf.geometry;
    GBufferLayout layout = pf.needs.gbuffer;
    layout.viewDepth = layout.uv = layout.uvDerivatives = true;
    test::forEachSimdTarget([&](const SimdTarget&) {
        GBuffer gb;
        gb.allocate(scene.render.width, scene.render.height, layout, /*fill=*/true);
        const Rect all{0, 0, gb.width, gb.height};
        // Tiles of 16 pixels, as the frame does; the quads never cross them.
        for (int ty = 0; ty < gb.height; ty += 16) {
            for (int tx = 0; tx < gb.width; tx += 16) {
                resolveRect(ctx, Rect{tx, ty, std::min(tx + 16, all.x1), std::min(ty + 16, all.y1)},
                            gb);
            }
        }
        int wrong = 0, mixedQuads = 0, meshUV = 0;
        const int covered = test::forEachCoveredPixel(pf, [&](int x, int y, std::uint32_t tri) {
            const raster::SetupTriangle& t = pf.raster.triangles[tri];
            const Material& m = scene.materials[geo.triangleMaterial[t.sourceTriangle]];
            const std::uint32_t* idx = &geo.indices[3u * t.sourceTriangle];
            const auto uvAt = [&](int px, int py) {
                const Vec3 w = raster::evalPixel(t, px, py).weights;
                if (m.mapping == Mapping::WorldXZ) {
                    const Vec3 p = (geo.positions[idx[0]] * w.x + geo.positions[idx[1]] * w.y) +
                                   geo.positions[idx[2]] * w.z;
                    return Vec2(p.x, p.z);
                }
                return ((geo.uvs[idx[0]] * w.x + geo.uvs[idx[1]] * w.y) + geo.uvs[idx[2]] * w.z) *
                       m.uvScale;
            };
            meshUV += m.mapping == Mapping::MeshUV ? 1 : 0;
            const raster::PixelEval e = raster::evalPixel(t, x, y);
            const int qx = x & ~1, qy = y & ~1;
            const Vec2 dx =
                coarse ? uvAt(qx + 1, qy) - uvAt(qx, qy) : uvAt(qx + 1, y) - uvAt(qx, y);
            const Vec2 dy =
                coarse ? uvAt(qx, qy + 1) - uvAt(qx, qy) : uvAt(x, qy + 1) - uvAt(x, qy);
            const std::size_t i = gb.index(x, y);
            const Vec2 uv = uvAt(x, y);
            const bool ok =
                test::sameBits(gb.depth[i], e.depth) &&
                test::sameBits(gb.viewDepth[i], e.invW > 0.0f ? 1.0f / e.invW : 0.0f) &&
                test::sameBits(gb.uv[2 * i], uv.x) && test::sameBits(gb.uv[2 * i + 1], uv.y) &&
                test::sameBits(gb.duvdx[2 * i], dx.x) &&
                test::sameBits(gb.duvdx[2 * i + 1], dx.y) &&
                test::sameBits(gb.duvdy[2 * i], dy.x) && test::sameBits(gb.duvdy[2 * i + 1], dy.y);
            wrong += ok ? 0 : 1;
            // Quads whose pixels belong to more than one triangle take helper lanes.
            const int ox = x ^ 1;
            if (ox < gb.width &&
                pf.raster.vis
                        .triangle[static_cast<std::size_t>(y) * static_cast<std::size_t>(gb.width) +
                                  static_cast<std::size_t>(ox)] != tri) {
                ++mixedQuads;
            }
        });
        CHECK(covered > 3000);
        CHECK(mixedQuads > 100);
        if (name == "pillar") {
            CHECK(meshUV > 100);
        }
        CHECK(wrong == 0);
    });
}

TEST_CASE("resolve: the G-buffer does not depend on the thread count or the tile size",
          "[resolve]") {
    const std::string name = GENERATE(as<std::string>{}, "dunes", "all-layers");
    INFO("scene " << name);
    std::vector<float> first;
    for (const auto& [threads, tile] : {std::pair{1, 16}, std::pair{2, 64}, std::pair{3, 24}}) {
        INFO("threads " << threads << " tile " << tile);
        const Scene scene = smallScene(name, tile);
        const ThreadLimit limit(threads);
        RenderStats st;
        const PreparedFrame pf = prepareFrame(scene, st);
        const Frame f = renderPrepared(scene, pf, RenderOptions{}, st);
        std::vector<float> planes(f.gbuffer.normal.begin(), f.gbuffer.normal.end());
        planes.insert(planes.end(), f.gbuffer.geoNormal.begin(), f.gbuffer.geoNormal.end());
        if (first.empty()) {
            first = planes;
            continue;
        }
        REQUIRE(planes.size() == first.size());
        std::size_t diff = 0;
        for (std::size_t i = 0; i < planes.size(); ++i) {
            diff += test::sameBits(planes[i], first[i]) ? 0 : 1;
        }
        CHECK(diff == 0);
    }
}

TEST_CASE("resolve: the constant planes hold each pixel's material values, whatever they held",
          "[resolve]") {
    // roughness, metalness, materialId and sandMask are written run by run from the material
    // plane for every pixel of the rect (docs/performance.md): covered pixels get the values
    // resolvePixel gives, uncovered ones the nothing-drawn values, also where fillRect left
    // the planes alone and they held garbage. pillar has a sand and a non-sand material of
    // different roughness.
    const Scene scene = smallScene("pillar", 32);
    RenderStats st;
    const PreparedFrame pf = prepareFrame(scene, st);
    const ResolveContext ctx = pf.resolveContext(scene);
    GBufferLayout layout = pf.needs.gbuffer;
    layout.roughness = layout.metalness = layout.materialId = layout.sandMask = true;
    GBuffer gb;
    gb.allocate(scene.render.width, scene.render.height, layout, /*fill=*/false);
    for (Buffer<float>* p : {&gb.roughness, &gb.metalness, &gb.materialId, &gb.sandMask}) {
        std::fill(p->begin(), p->end(), std::numeric_limits<float>::quiet_NaN());
    }
    const Rect all{0, 0, gb.width, gb.height};
    gb.fillRect(all, /*constantPlanes=*/false);
    // fillRect left them alone.
    CHECK(std::isnan(gb.roughness[0]));
    resolveRect(ctx, all, gb);

    std::vector<std::uint8_t> drawn(gb.material.size(), 0);
    int wrong = 0;
    int materials[2] = {0, 0};
    test::forEachCoveredPixel(pf, [&](int x, int y, std::uint32_t tri) {
        const std::size_t i = gb.index(x, y);
        drawn[i] = 1;
        const PixelSurface s = resolvePixel(ctx, tri, x, y, QuadDerivatives{}, nullptr);
        const bool ok = test::sameBits(gb.roughness[i], s.roughness) &&
                        test::sameBits(gb.metalness[i], s.metalness) &&
                        test::sameBits(gb.materialId[i], static_cast<float>(s.material)) &&
                        test::sameBits(gb.sandMask[i], s.sand);
        wrong += ok ? 0 : 1;
        if (s.material < 2) {
            ++materials[s.material];
        }
    });
    CHECK(wrong == 0);
    // Both materials are on screen, with different values.
    CHECK(materials[0] > 1000);
    CHECK(materials[1] > 100);
    CHECK(scene.materials[0].roughness != scene.materials[1].roughness);
    // Uncovered pixels hold what a filled G-buffer holds there (fillRect's values).
    GBuffer filled;
    filled.allocate(gb.width, gb.height, layout, /*fill=*/true);
    int empty = 0, badEmpty = 0;
    for (std::size_t i = 0; i < drawn.size(); ++i) {
        if (drawn[i] != 0) {
            continue;
        }
        ++empty;
        const bool ok = test::sameBits(gb.roughness[i], filled.roughness[i]) &&
                        test::sameBits(gb.metalness[i], filled.metalness[i]) &&
                        test::sameBits(gb.materialId[i], filled.materialId[i]) &&
                        test::sameBits(gb.sandMask[i], filled.sandMask[i]);
        badEmpty += ok ? 0 : 1;
    }
    CHECK(empty > 1000);
    CHECK(badEmpty == 0);
}
