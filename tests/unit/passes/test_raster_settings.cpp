// The rasterizer settings a scene selects: render.fillRule (raster spec §4.2) and
// render.interpolation (raster spec §4.4, spec §12.3), end to end through the frame.
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>

#include "sandref/passes/frame.h"
#include "sandref/scene/scene_loader.h"
#include "support/cli.h"

using namespace sandref;
namespace fs = std::filesystem;

namespace {

// Two triangles on y = 0 sharing the edge z = 0 from x = -3.3 to 3.3: A on the -z side (the top
// of the image), B on the +z side. Seen straight down from 10 m with image up = -z, the edge
// projects onto window y = H/2 exactly; with H odd that is the centre of row (H - 1)/2.
Scene sharedEdgeScene(const fs::path& dir, const std::string& renderExtra) {
    std::ofstream(dir / "pair.obj") << "v -3.3 0 0\nv 3.3 0 0\nv 0 0 -4\nv 0 0 4\n"
                                       "f 1 2 3\nf 1 4 2\n";
    const std::string text =
        R"({ "format": "sandref-scene", "version": 1, "render": { "width": 33, "height": 33,
        "tileSize": 8)" +
        renderExtra +
        R"( }, "camera": { "eye": [0, 10, 0], "target": [0, 0, 0], "up": [0, 0, -1],
        "fovYDeg": 60 }, "materials": { "m": { "glitter": { "enabled": false } } },
        "meshes": [ { "obj": "pair.obj", "material": "m" } ] })";
    return parseScene(text, (dir / "scene.json").string(), {});
}

struct Counts {
    int a = 0, b = 0, edgeA = 0, edgeB = 0; // pixels per source triangle; those on the edge row
};

Counts countCoverage(const Scene& scene) {
    RenderStats stats;
    const PreparedFrame pf = prepareFrame(scene, stats);
    Counts c;
    const int W = scene.render.width, edgeRow = (scene.render.height - 1) / 2;
    for (int y = 0; y < scene.render.height; ++y) {
        for (int x = 0; x < W; ++x) {
            const std::uint32_t t = pf.raster.vis.triangle[static_cast<std::size_t>(y) * W + x];
            if (t == raster::kNoTriangle) {
                continue;
            }
            const bool isA = pf.raster.triangles[t].sourceTriangle == 0;
            (isA ? c.a : c.b) += 1;
            if (y == edgeRow) {
                (isA ? c.edgeA : c.edgeB) += 1;
            }
        }
    }
    return c;
}

} // namespace

TEST_CASE("render.fillRule: the shared horizontal edge's row changes owner", "[render][raster]") {
    const fs::path d = test::tempDir("fill-rule");
    const Counts topLeft = countCoverage(sharedEdgeScene(d, ""));
    const Counts bottomLeft = countCoverage(sharedEdgeScene(d, R"(, "fillRule": "bottomLeft")"));
    // Top-left: the edge is B's top edge (interior below it), so B owns the row; bottom-left:
    // A owns it. Nothing else changes, and no pixel is lost or doubled.
    REQUIRE(topLeft.edgeB > 10);
    CHECK(topLeft.edgeA == 0);
    CHECK(bottomLeft.edgeB == 0);
    CHECK(bottomLeft.edgeA == topLeft.edgeB);
    CHECK(bottomLeft.a == topLeft.a + topLeft.edgeB);
    CHECK(bottomLeft.b == topLeft.b - topLeft.edgeB);
    CHECK(bottomLeft.a + bottomLeft.b == topLeft.a + topLeft.b);
}

TEST_CASE("render.interpolation: unsnapped moves attributes, not coverage or depth",
          "[render][raster]") {
    const fs::path d = test::tempDir("interpolation");
    const Scene snapped = sharedEdgeScene(d, "");
    const Scene unsnapped = sharedEdgeScene(d, R"(, "interpolation": "unsnapped")");
    CHECK(unsnapped.render.interpolation == InterpolationMode::Unsnapped);
    RenderStats s1, s2;
    const PreparedFrame a = prepareFrame(snapped, s1);
    const PreparedFrame b = prepareFrame(unsnapped, s2);
    CHECK(a.raster.vis.triangle == b.raster.vis.triangle);
    CHECK(std::memcmp(a.raster.vis.depth.data(), b.raster.vis.depth.data(),
                      a.raster.vis.depth.size() * sizeof(float)) == 0);
    int differ = 0;
    for (std::size_t t = 0; t < a.raster.triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) {
            differ += a.raster.triangles[t].lc[k] != b.raster.triangles[t].lc[k] ? 1 : 0;
        }
    }
    CHECK(differ > 0); // the vertices at x = +-3.3 m are off the 1/256 grid
}
