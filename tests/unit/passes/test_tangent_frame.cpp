// The tangent frame the geometry pass uses per pixel (spec §8.1): height fields and every
// worldXZ material take the world-planar frame of the interpolated normal, whatever the mesh
// (OBJ with or without UVs); meshUV materials take the mesh's UV tangents. The expected frame
// is computed here by hand from the pixel's geometric normal, in the float order §8.1 writes.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>

#include "sandref/passes/frame.h"
#include "sandref/scene/scene_loader.h"
#include "sandref/surface/surface.h"
#include "support/cli.h"
#include "support/frames.h"
#include "support/scenes.h"

using namespace sandref;
namespace fs = std::filesystem;

namespace {

struct HandFrame {
    Vec3 T, B;
};

// Spec §8.1, step by step in float: t_u = (N.y, -N.x, 0); T = safeNormalize(t_u, x);
// B = cross(N, T), negated when dot(B, (0, -N.z, N.y)) < 0.
HandFrame specFrame(const Vec3& n) {
    const float tx = n.y, ty = -n.x, tz = 0.0f;
    const float len2 = (tx * tx + ty * ty) + tz * tz;
    HandFrame f;
    if (len2 > 1e-12f) {
        const float inv = 1.0f / std::sqrt(len2);
        f.T = Vec3(tx * inv, ty * inv, tz * inv);
    } else {
        f.T = Vec3(1.0f, 0.0f, 0.0f);
    }
    f.B = Vec3(n.y * f.T.z - n.z * f.T.y, n.z * f.T.x - n.x * f.T.z, n.x * f.T.y - n.y * f.T.x);
    const float side = (f.B.x * 0.0f + f.B.y * -n.z) + f.B.z * n.y;
    if (side < 0.0f) {
        f.B = -f.B;
    }
    return f;
}

// Renders up to the visibility buffer and calls `check(x, y, surface, trace)` for every
// covered pixel; returns how many there were.
template <typename F>
int forEachCovered(const Scene& scene, F&& check) {
    RenderStats stats;
    const PreparedFrame pf = prepareFrame(scene, stats);
    const ResolveContext ctx = pf.resolveContext(scene);
    return test::forEachCoveredPixel(pf, [&](int x, int y, std::uint32_t tri) {
        ResolveTrace rt;
        const PixelSurface s = resolvePixel(ctx, tri, x, y, quadDerivatives(ctx, tri, x, y), &rt);
        check(x, y, s, rt);
    });
}

// A 40 m quad on the tilted plane y = a x + b z (N.x N.z != 0), with its exact normal per
// vertex and, optionally, uvs along +x and +z.
std::string tiltedQuadObj(double a, double b, bool withUvs) {
    const DVec3 n = glm::normalize(DVec3(-a, 1.0, -b));
    std::string s;
    for (const auto& [x, z] :
         {std::pair{-20.0, -20.0}, {20.0, -20.0}, {20.0, 20.0}, {-20.0, 20.0}}) {
        s += "v " + std::to_string(x) + " " + std::to_string(a * x + b * z) + " " +
             std::to_string(z) + "\n";
        if (withUvs) {
            s += "vt " + std::to_string(x / 40.0) + " " + std::to_string(z / 40.0) + "\n";
        }
    }
    s += "vn " + std::to_string(n.x) + " " + std::to_string(n.y) + " " + std::to_string(n.z) + "\n";
    // Counter-clockwise seen from above (+y): (-20,-20) -> (-20,20) -> (20,20) -> (20,-20).
    s += withUvs ? "f 1/1/1 4/4/1 3/3/1\nf 1/1/1 3/3/1 2/2/1\n"
                 : "f 1//1 4//1 3//1\nf 1//1 3//1 2//1\n";
    return s;
}

// A scene drawing `obj` (written into `dir`) with material members `material`, seen from
// above and in front, 48x32 pixels, glitter on.
Scene objScene(const fs::path& dir, const std::string& obj, const std::string& material,
               const std::string& rotateDeg = "[0, 0, 0]") {
    std::ofstream(dir / "mesh.obj") << obj;
    const std::string text =
        R"({ "format": "sandref-scene", "version": 1, "render": { "width": 48, "height": 32,
        "tileSize": 16 }, "camera": { "eye": [3, 25, 30], "target": [0, 0, 0], "fovYDeg": 50 },
        "materials": { "m": { )" +
        material + R"( } }, "meshes": [ { "obj": "mesh.obj", "material": "m",
        "transform": { "rotateDeg": )" +
        rotateDeg + R"( } } ] })";
    return parseScene(text, (dir / "scene.json").string(), {});
}

} // namespace

TEST_CASE("tangent frame: a height field uses the spec 8.1 world-planar frame per pixel",
          "[render][tangent]") {
    // Dunes seen obliquely: every covered pixel's T and B equal the frame computed by hand
    // from its interpolated normal, bit for bit (not an interpolated vertex tangent).
    const Scene scene = parseScene(
        R"({ "format": "sandref-scene", "version": 1, "render": { "width": 64, "height": 40,
        "tileSize": 16 }, "camera": { "eye": [0, 12, 50], "target": [0, 2, 0] },
        "materials": { "sand": { "glitter": { "strength": 0.4 } } },
        "meshes": [ { "heightField": { "sizeX": 120, "sizeZ": 120, "resX": 48, "resZ": 48,
        "seed": 7, "duneHeight": 9, "duneWavelength": 30 }, "material": "sand" } ] })",
        "dunes-frame.json", {});
    int tilted = 0;
    const int covered =
        forEachCovered(scene, [&](int x, int y, const PixelSurface& s, const ResolveTrace& rt) {
            const HandFrame f = specFrame(s.geoNormal);
            INFO("pixel " << x << "," << y);
            REQUIRE(rt.T == f.T);
            REQUIRE(rt.B == f.B);
            REQUIRE(rt.T.z == 0.0f); // t_u has no z component
            tilted += s.geoNormal.x * s.geoNormal.z != 0.0f ? 1 : 0;
        });
    CHECK(covered > 64 * 40 / 2);
    CHECK(tilted > covered / 2);                  // the frame is exercised where N.x N.z != 0
    CHECK(buildGeometry(scene).tangents.empty()); // no per-vertex frame is stored
}

TEST_CASE("tangent frame: an OBJ on worldXZ uses the world-planar frame, with or without UVs",
          "[render][tangent]") {
    const fs::path d = test::tempDir("tangent-obj");
    const double a = 0.3, b = -0.45;
    // T is along dP/du = (1, a, 0) of the plane; B is orthogonal to N and T, on the +v side.
    const DVec3 n = glm::normalize(DVec3(-a, 1.0, -b));
    const DVec3 tExact = glm::normalize(DVec3(1.0, a, 0.0));
    for (const bool uvs : {false, true}) {
        const Scene scene = objScene(d, tiltedQuadObj(a, b, uvs), R"("mapping": "worldXZ")");
        INFO("uvs " << uvs);
        const int covered =
            forEachCovered(scene, [&](int, int, const PixelSurface& s, const ResolveTrace& rt) {
                const HandFrame f = specFrame(s.geoNormal);
                REQUIRE(rt.T == f.T);
                REQUIRE(rt.B == f.B);
                REQUIRE(rt.T.x == Approx(tExact.x).margin(1e-6));
                REQUIRE(rt.T.y == Approx(tExact.y).margin(1e-6));
                REQUIRE(rt.T.z == 0.0f);
                REQUIRE(glm::dot(DVec3(rt.B), n) == Approx(0.0).margin(1e-6));
                REQUIRE(glm::dot(DVec3(rt.B), DVec3(0.0, b, 1.0)) > 0.0); // follows +v = +z
            });
        CHECK(covered > 300);
    }
}

TEST_CASE("tangent frame: meshUV keeps the mesh's UV tangents", "[render][tangent]") {
    // The tilted quad turned 90 degrees about y: its uvs no longer run along world x and z, so
    // the UV frame and the world-planar frame differ. u runs along the rotated +x, i.e. world -z.
    const fs::path d = test::tempDir("tangent-meshuv");
    const Scene scene = objScene(d, tiltedQuadObj(0.3, -0.45, true),
                                 R"("mapping": "meshUV", "uvScale": 40)", "[0, 90, 0]");
    const DMat4 m = modelMatrix(scene.meshes[0].transform);
    const DVec3 uAxis = glm::normalize(DVec3(m * DVec4(1.0, 0.3, 0.0, 0.0))); // dP/du, world
    int differing = 0;
    const int covered =
        forEachCovered(scene, [&](int, int, const PixelSurface& s, const ResolveTrace& rt) {
            REQUIRE(glm::dot(DVec3(rt.T), uAxis) == Approx(1.0).margin(1e-5));
            REQUIRE(glm::dot(DVec3(rt.T), DVec3(s.geoNormal)) == Approx(0.0).margin(1e-6));
            differing += rt.T != specFrame(s.geoNormal).T ? 1 : 0;
        });
    CHECK(covered > 300);
    CHECK(differing == covered);
    CHECK(buildGeometry(scene).tangents.size() == 4u); // the quad's UV tangents
}
