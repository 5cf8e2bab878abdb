// Quad derivatives (dFdx/dFdy of the mapping coordinate) against the analytic footprint of a
// known mapping: world-planar (x, z) on a plane, seen by a perspective camera. The coarse
// derivative of a quad is the coordinate at the top-right (bottom-left) pixel centre minus the
// one at the top-left, so the reference intersects those pixels' rays with the plane in double.
#include <cmath>

#include <catch2/catch.hpp>

#include "sandref/passes/frame.h"
#include "sandref/scene/scene_loader.h"
#include "sandref/surface/surface.h"
#include "support/scenes.h"

using namespace sandref;

namespace {

// A 400 m flat plane at 64x48 pixels under the default sun, glitter off.
std::string planeScene(const std::string& camera, const std::string& derivatives) {
    test::FlatPlane p;
    p.width = 64;
    p.height = 48;
    p.renderExtra = R"(, "derivatives": ")" + derivatives + "\"";
    p.camera = camera;
    p.fovYDeg = 50.0;
    p.far = 200.0;
    p.lights.clear();
    p.material = R"("glitter": { "enabled": false })";
    p.size = 400.0;
    p.res = 2;
    return test::flatPlaneScene(p);
}

// The world point on y = 0 seen through the centre of pixel (px, py), computed in double.
DVec2 groundAt(const Camera& cam, int W, int H, double px, double py) {
    const DVec3 f = glm::normalize(cam.target - cam.eye);
    const DVec3 r = glm::normalize(glm::cross(f, cam.up));
    const DVec3 u = glm::cross(r, f);
    const double t = std::tan(glm::radians(cam.fovYDeg) / 2.0);
    const double aspect = static_cast<double>(W) / static_cast<double>(H);
    const double nx = 2.0 * (px + 0.5) / W - 1.0;
    const double ny = 1.0 - 2.0 * (py + 0.5) / H;
    const DVec3 dir = f + r * (nx * t * aspect) + u * (ny * t);
    const double s = -cam.eye.y / dir.y;
    const DVec3 p = cam.eye + dir * s;
    return {p.x, p.z};
}

// Relative tolerance: float interpolation of world positions tens of metres from the origin,
// differenced over one pixel (catastrophic cancellation of ~7 digits down to ~3-4).
constexpr double kDerivRelTol = 2e-3;

void checkDerivatives(const Scene& scene, bool coarse) {
    RenderStats stats;
    const PreparedFrame pf = prepareFrame(scene, stats);
    const ResolveContext ctx = pf.resolveContext(scene);
    const int W = scene.render.width, H = scene.render.height;
    int checked = 0;
    for (int y = 0; y < H; ++y) {
        for (int x = 0; x < W; ++x) {
            const std::uint32_t tri = pf.raster.vis.triangle[static_cast<std::size_t>(y) * W + x];
            if (tri == raster::kNoTriangle) {
                continue;
            }
            const QuadDerivatives d = quadDerivatives(ctx, tri, x, y);
            const int qx = x & ~1, qy = y & ~1;
            const int rowY = coarse ? qy : y, colX = coarse ? qx : x;
            const DVec2 dx =
                groundAt(scene.camera, W, H, qx + 1, rowY) - groundAt(scene.camera, W, H, qx, rowY);
            const DVec2 dy =
                groundAt(scene.camera, W, H, colX, qy + 1) - groundAt(scene.camera, W, H, colX, qy);
            INFO("pixel " << x << "," << y);
            const double sx = glm::length(dx), sy = glm::length(dy);
            CHECK(std::abs(double(d.dx.x) - dx.x) <= kDerivRelTol * sx);
            CHECK(std::abs(double(d.dx.y) - dx.y) <= kDerivRelTol * sx);
            CHECK(std::abs(double(d.dy.x) - dy.x) <= kDerivRelTol * sy);
            CHECK(std::abs(double(d.dy.y) - dy.y) <= kDerivRelTol * sy);
            ++checked;
        }
    }
    CHECK(checked > W * H / 3);
}

} // namespace

TEST_CASE("derivatives: top-down view of a plane has the analytic constant footprint",
          "[render][derivatives]") {
    const Scene scene = parseScene(
        planeScene(R"("eye": [0, 10, 0], "target": [0, 0, 0], "up": [0, 0, -1])", "coarse"),
        "plane.json");
    RenderStats stats;
    const PreparedFrame pf = prepareFrame(scene, stats);
    const ResolveContext ctx = pf.resolveContext(scene);
    // Pixel size on the ground: 2 h tan(fov/2) / H along +x (image right) and +z (image down).
    const double s = 2.0 * 10.0 * std::tan(glm::radians(25.0)) / 48.0;
    const std::uint32_t tri = pf.raster.vis.triangle[static_cast<std::size_t>(20) * 64 + 30];
    REQUIRE(tri != raster::kNoTriangle);
    const QuadDerivatives d = quadDerivatives(ctx, tri, 30, 20);
    CHECK(double(d.dx.x) == Approx(s).epsilon(kDerivRelTol));
    CHECK(double(d.dx.y) == Approx(0.0).margin(kDerivRelTol * s));
    CHECK(double(d.dy.x) == Approx(0.0).margin(kDerivRelTol * s));
    CHECK(double(d.dy.y) == Approx(s).epsilon(kDerivRelTol));
    checkDerivatives(scene, true);
}

TEST_CASE("derivatives: oblique view, coarse and fine, match ray-plane differences",
          "[render][derivatives]") {
    const std::string cam = R"("eye": [3, 6, 20], "target": [0, 0, 0], "up": [0, 1, 0])";
    checkDerivatives(parseScene(planeScene(cam, "coarse"), "oblique.json"), true);
    checkDerivatives(parseScene(planeScene(cam, "fine"), "oblique-fine.json"), false);
}
