// The resolve's vector stage (surface/surface.cpp, docs/performance.md "Resolve (SIMD)"): on
// every SIMD target, every covered pixel of the G-buffer holds the bits resolvePixel (one lane,
// what `sandref probe` reports) computes for it, for the shipped scenes that take every path of
// the normal pipeline: glitter only (dunes), glitter + both detail maps + sparkles + an albedo
// map on OBJ meshes (all-layers), mesh-UV tangents (pillar), and every thread count and tile
// size giving the same G-buffer.
#include <bit>
#include <cstdint>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "sandref/core/parallel.h"
#include "sandref/passes/frame.h"
#include "sandref/scene/scene_loader.h"
#include "sandref/surface/surface.h"
#include "support/bits.h"
#include "support/cli.h"
#include "support/frames.h"
#include "support/simd.h"

using namespace sandref;

namespace {

bool same3(const Buffer<float>& plane, std::size_t i, const Vec3& v) {
    return test::sameBits(plane[3 * i], v.x) && test::sameBits(plane[3 * i + 1], v.y) &&
           test::sameBits(plane[3 * i + 2], v.z);
}

Scene smallScene(const std::string& name, int tile) {
    return loadScene(test::kSource + "/scenes/" + name + ".json",
                     {{"render.width", "200"},
                      {"render.height", "120"},
                      {"render.tileSize", std::to_string(tile)}});
}

} // namespace

TEST_CASE("resolve: the G-buffer of every SIMD target holds resolvePixel's bits",
          "[resolve][simd]") {
    const std::string name = GENERATE(as<std::string>{}, "dunes", "all-layers", "pillar");
    INFO("scene " << name);
    const Scene scene = smallScene(name, 32);
    RenderStats st;
    const PreparedFrame pf = prepareFrame(scene, st);
    const ResolveContext ctx = pf.resolveContext(scene);
    test::forEachSimdTarget([&](const SimdTarget&) {
        RenderStats rs;
        const Frame f = renderPrepared(scene, pf, RenderOptions{}, rs);
        const GBuffer& gb = f.gbuffer;
        REQUIRE(!gb.normal.empty());
        REQUIRE(!gb.geoNormal.empty());
        int mismatched = 0;
        const int covered = test::forEachCoveredPixel(pf, [&](int x, int y, std::uint32_t tri) {
            const std::size_t i = gb.index(x, y);
            const QuadDerivatives d = needsDerivatives(ctx, tri, gb)
                                          ? quadDerivatives(ctx, tri, x, y)
                                          : QuadDerivatives{};
            const PixelSurface s = resolvePixel(ctx, tri, x, y, d, nullptr);
            const bool ok = same3(gb.normal, i, s.normal) && same3(gb.geoNormal, i, s.geoNormal) &&
                            test::sameBits(gb.depth[i], s.depth);
            mismatched += ok ? 0 : 1;
        });
        CHECK(covered > 5000);
        CHECK(mismatched == 0);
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
