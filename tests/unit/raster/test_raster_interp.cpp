// Interpolation: perspective-correct weights, window depth, the depth test, helper pixels and
// near-plane clipping.
#include <algorithm>
#include <cmath>
#include <cstring>

#include <catch2/catch.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "raster_test_util.h"

using namespace sandref;
using namespace sandref::raster;
using namespace sandref::raster::test;

namespace {

// Weights are float results of a few float operations on values of order 1.
constexpr double kWeightTol = 2e-6;
// Window depth is one rounding to float of an exactly planar double value (ulp(1) = 1.2e-7).
constexpr double kDepthTol = 2.5e-7;
// NDC reconstructed from interpolated clip positions: float weights times float positions.
constexpr double kNdcTol = 1e-5;

DVec4 interpolate(const Scene& s, std::uint32_t sourceTri, const Vec3& w) {
    const std::size_t b = static_cast<std::size_t>(sourceTri) * 3;
    return DVec4(s.clip[s.indices[b]]) * double(w.x) +
           DVec4(s.clip[s.indices[b + 1]]) * double(w.y) +
           DVec4(s.clip[s.indices[b + 2]]) * double(w.z);
}

double pixelNdcX(int px, int width) {
    return (px + 0.5) / width * 2.0 - 1.0;
}
double pixelNdcY(int py, int height) {
    return 1.0 - (py + 0.5) / height * 2.0;
}

} // namespace

TEST_CASE("interpolation: perspective-correct weights reproduce the pixel ray",
          "[raster][interp]") {
    Scene s;
    // Exact window positions with w = 1, 2, 4 (powers of two keep clip = ndc * w exact).
    s.addTriangle(s.addVertex(centre(10) + 51, centre(8) + 3, 0.2f, 1.0f),
                  s.addVertex(centre(120) - 17, centre(30) + 99, 0.7f, 2.0f),
                  s.addVertex(centre(40) + 5, centre(118) - 11, 0.9f, 4.0f));
    s.singleDraw();
    const RasterResult r = rasterize(s.input());
    REQUIRE(r.triangles.size() == 1);
    const SetupTriangle& t = r.triangles[0];
    int checked = 0;
    for (int y = 0; y < s.height; ++y) {
        for (int x = 0; x < s.width; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * s.width + x;
            if (r.vis.triangle[i] == kNoTriangle)
                continue;
            const PixelEval e = evalPixel(t, x, y);
            INFO("pixel " << x << "," << y);
            REQUIRE_THAT(double(e.weights.x + e.weights.y + e.weights.z),
                         Catch::WithinAbs(1.0, kWeightTol));
            const DVec4 p = interpolate(s, 0, e.weights);
            // The interpolated clip position lies on the ray through the pixel centre.
            REQUIRE_THAT(p.x / p.w, Catch::WithinAbs(pixelNdcX(x, s.width), kNdcTol));
            REQUIRE_THAT(p.y / p.w, Catch::WithinAbs(pixelNdcY(y, s.height), kNdcTol));
            REQUIRE_THAT(double(e.invW), Catch::WithinRel(1.0 / p.w, kNdcTol));
            // Window depth is affine in screen space: equals the interpolated z/w mapped to [0,1].
            REQUIRE_THAT(double(e.depth), Catch::WithinAbs(0.5 * p.z / p.w + 0.5, kNdcTol));
            // The stored depth is evalPixel's, bit for bit.
            REQUIRE(std::memcmp(&e.depth, &r.vis.depth[i], sizeof(float)) == 0);
            ++checked;
        }
    }
    CHECK(checked > 3000);
}

TEST_CASE("interpolation: window depth is the screen-space plane through the vertices",
          "[raster][depth]") {
    Scene s;
    // Vertices on pixel centres so the analytic plane is known exactly.
    const double z0 = 0.125, z1 = 0.75, z2 = 0.5;
    s.addTriangle(s.addVertex(centre(4), centre(4), float(z0)),
                  s.addVertex(centre(100), centre(10), float(z1)),
                  s.addVertex(centre(20), centre(110), float(z2)));
    s.singleDraw();
    const RasterResult r = rasterize(s.input());
    REQUIRE(r.triangles.size() == 1);
    // Solve the plane z = z0 + a (x - 4) + b (y - 4) through the three centres.
    const double ax = 96, ay = 6, bx = 16, by = 106;
    const double det = ax * by - ay * bx;
    const double a = ((z1 - z0) * by - ay * (z2 - z0)) / det;
    const double b = (ax * (z2 - z0) - (z1 - z0) * bx) / det;
    std::uint64_t n = 0;
    for (int y = 0; y < s.height; ++y) {
        for (int x = 0; x < s.width; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * s.width + x;
            if (r.vis.triangle[i] == kNoTriangle)
                continue;
            const double expected = z0 + a * (x - 4) + b * (y - 4);
            INFO("pixel " << x << "," << y);
            REQUIRE_THAT(double(r.vis.depth[i]), Catch::WithinAbs(expected, kDepthTol));
            ++n;
        }
    }
    CHECK(n == r.stats.pixelsCovered);
    // At a vertex centre the plane gives the vertex depth exactly (z0 = 1/8 is a float), even
    // though that pixel is not covered (both edges through it are exclusive there).
    CHECK(evalDepth(r.triangles[0], 4, 4) == 0.125f);
}

TEST_CASE("depth test: nearer wins in any order, equal depth keeps the first", "[raster][depth]") {
    for (const bool nearFirst : {true, false}) {
        Scene s;
        auto quad = [&](float z) {
            const std::uint32_t a = s.addVertex(centre(10), centre(10), z),
                                b = s.addVertex(centre(50), centre(10), z);
            const std::uint32_t c = s.addVertex(centre(10), centre(50), z),
                                d = s.addVertex(centre(50), centre(50), z);
            s.addTriangle(a, c, b);
            s.addTriangle(b, c, d);
        };
        quad(nearFirst ? 0.25f : 0.75f);
        quad(nearFirst ? 0.75f : 0.25f);
        quad(0.25f); // same depth as the near quad, drawn last: must not replace it
        s.singleDraw();
        const RasterResult r = rasterize(s.input(16));
        const std::uint32_t nearSource = nearFirst ? 0u : 2u;
        for (int y = 10; y < 50; ++y) {
            for (int x = 10; x < 50; ++x) {
                const std::size_t i = static_cast<std::size_t>(y) * s.width + x;
                REQUIRE(r.vis.depth[i] == 0.25f);
                const std::uint32_t src = r.triangles[r.vis.triangle[i]].sourceTriangle;
                REQUIRE((src == nearSource || src == nearSource + 1));
            }
        }
        CHECK(r.stats.pixelsCovered == 40 * 40);
    }
}

TEST_CASE("evalPixel: helper pixels outside the triangle extrapolate the planes",
          "[raster][interp]") {
    Scene s;
    s.addTriangle(s.addVertex(centre(10), centre(10), 0.25f),
                  s.addVertex(centre(30), centre(10), 0.5f),
                  s.addVertex(centre(10), centre(30), 0.75f));
    s.singleDraw();
    const RasterResult r = rasterize(s.input());
    REQUIRE(r.triangles.size() == 1);
    const SetupTriangle& t = r.triangles[0];
    // w = 1 everywhere, so weights are the affine barycentrics of the pixel centre: at (40, 5)
    // they are (1 - u - v, u, v) with u = (40 - 10)/20, v = (5 - 10)/20.
    const PixelEval e = evalPixel(t, 40, 5);
    CHECK_THAT(double(e.weights.y), Catch::WithinAbs(1.5, kWeightTol));
    CHECK_THAT(double(e.weights.z), Catch::WithinAbs(-0.25, kWeightTol));
    CHECK_THAT(double(e.weights.x), Catch::WithinAbs(-0.25, kWeightTol));
    CHECK(e.invW == 1.0f);
    // Depth extrapolates too: 0.25 + 1.5 * 0.25 - 0.25 * 0.5 = 0.5.
    CHECK_THAT(double(e.depth), Catch::WithinAbs(0.5, kDepthTol));
    CHECK(r.vis.triangle[5 * 128 + 40] == kNoTriangle);
}

TEST_CASE("clipping: a quad crossing the near plane has no cracks and exact clip weights",
          "[raster][clip]") {
    Scene s;
    s.width = 160;
    s.height = 96;
    const float nearZ = 2.0f, farZ = 200.0f; // the near cut of the ground is on screen
    const glm::mat4 proj = glm::perspective(glm::radians(70.0f), 160.0f / 96.0f, nearZ, farZ);
    // Ground plane y = -1 from 10 m behind the camera to 40 m ahead, so wide that its near cut
    // also crosses the guard band (|x_ndc| = P00 * 1000 / 2 > 205).
    const Vec3 world[4] = {{-1000.0f, -1.0f, 10.0f},
                           {1000.0f, -1.0f, 10.0f},
                           {-1000.0f, -1.0f, -40.0f},
                           {1000.0f, -1.0f, -40.0f}};
    for (const Vec3& p : world)
        s.clip.push_back(proj * Vec4(p, 1.0f));
    // Shared diagonal (0, 3) runs from behind the camera to the far edge, crossing z = -near.
    s.addTriangle(0, 3, 2);
    s.addTriangle(0, 1, 3);
    s.singleDraw(CullMode::Back);

    const RasterResult all = rasterize(s.input(32));
    CHECK(all.stats.clipped == 2);
    CHECK(all.stats.culled == 0);
    const std::vector<int> count = coverageCounts(s, FillRule::TopLeft, 32);
    // The far edge z = -40 projects to the row y_ndc = -P11 / 40 and the near cut z = -2 to
    // y_ndc = -P11 / 2; every pixel centre more than one pixel between them is on the ground
    // and must be covered exactly once.
    const double farEdgeRow = (0.5 + 0.5 * double(proj[1][1]) / 40.0) * s.height;
    const double nearEdgeRow = (0.5 + 0.5 * double(proj[1][1]) / 2.0) * s.height;
    REQUIRE(nearEdgeRow < s.height - 10);
    int covered = 0;
    for (int y = 0; y < s.height; ++y) {
        for (int x = 0; x < s.width; ++x) {
            const int c = count[static_cast<std::size_t>(y) * s.width + x];
            INFO("pixel " << x << "," << y);
            REQUIRE(c <= 1);
            if (y + 0.5 > farEdgeRow + 1.0 && y + 0.5 < nearEdgeRow - 1.0)
                REQUIRE(c == 1);
            if (y + 0.5 < farEdgeRow - 1.0 || y + 0.5 > nearEdgeRow + 1.0)
                REQUIRE(c == 0);
            covered += c;
        }
    }
    CHECK(std::uint64_t(covered) == all.stats.pixelsCovered);

    // Every set-up vertex is the srcWeights combination of its source triangle's clip vertices.
    int onNear = 0;
    for (const SetupTriangle& t : all.triangles) {
        for (int k = 0; k < 3; ++k) {
            const Vec3& w = t.srcWeights[k];
            REQUIRE_THAT(double(w.x + w.y + w.z), Catch::WithinAbs(1.0, kWeightTol));
            const DVec4 p = interpolate(s, t.sourceTriangle, w);
            REQUIRE(p.w > 0.0);
            const double xw = (p.x / p.w * 0.5 + 0.5) * s.width;
            const double yw = (0.5 - p.y / p.w * 0.5) * s.height;
            // Guard-band vertices lie up to 2^14 px away; allow the float weights' rounding.
            const double tolFixed = 1.0 + 1e-6 * (std::abs(xw) + std::abs(yw)) * 256.0;
            REQUIRE_THAT(xw * 256.0, Catch::WithinAbs(double(t.x[k]), tolFixed));
            REQUIRE_THAT(yw * 256.0, Catch::WithinAbs(double(t.y[k]), tolFixed));
            REQUIRE_THAT(double(t.invW[k]), Catch::WithinRel(1.0 / p.w, kNdcTol));
            // Float weights times clip coordinates of up to ~900 leave ~1e-4 of absolute error.
            if (std::abs(p.z + p.w) < 1e-3) {
                ++onNear;                // a vertex made by the near clip: window depth 0
                REQUIRE(t.z[k] == 0.0f); // placed exactly on z = -w before the divide
            }
        }
    }
    CHECK(onNear >= 2);
    // A covered pixel's weights interpolate to a point on its ray, also for clipped pieces.
    for (int y = 0; y < s.height; y += 7) {
        for (int x = 0; x < s.width; x += 5) {
            const std::uint32_t id = all.vis.triangle[static_cast<std::size_t>(y) * s.width + x];
            if (id == kNoTriangle)
                continue;
            const PixelEval e = evalPixel(all.triangles[id], x, y);
            const DVec4 p = interpolate(s, all.triangles[id].sourceTriangle, e.weights);
            INFO("pixel " << x << "," << y);
            REQUIRE_THAT(p.x / p.w, Catch::WithinAbs(pixelNdcX(x, s.width), 1e-4));
            REQUIRE_THAT(p.y / p.w, Catch::WithinAbs(pixelNdcY(y, s.height), 1e-4));
        }
    }
}

namespace {

// Triangles with vertices off the 1/256 grid (so snapping moves them) and w = 1, in a 64x64
// window; front and back faces.
Scene offGridScene() {
    Scene s;
    s.width = 64;
    s.height = 64;
    const double v[][2] = {{3.3141, 5.7182},   {58.913, 9.4417},  {20.6667, 60.1234},
                           {61.077, 40.333},   {33.3333, 2.171},  {7.777, 44.444},
                           {30.0101, 30.5055}, {45.4545, 55.5151}};
    for (const auto& p : v) {
        // Window -> NDC in double, rounded to float once: the rasterizer's window position is
        // then this float's image, which the expected values below start from.
        s.clip.emplace_back(static_cast<float>(p[0] / 32.0 - 1.0),
                            static_cast<float>(1.0 - p[1] / 32.0), 0.25f, 1.0f);
    }
    s.addTriangle(0, 1, 2);
    s.addTriangle(3, 4, 5);
    s.addTriangle(6, 7, 3);
    s.addTriangle(5, 2, 6);
    s.singleDraw(CullMode::None);
    return s;
}

// The window position the rasterizer computes from a clip position (raster spec §2, in double),
// rounded to float: the unsnapped vertex of raster spec §4.4.
DVec2 floatWindow(const Vec4& c, int W, int H) {
    const double rw = 1.0 / static_cast<double>(c.w);
    const double x = (static_cast<double>(c.x) * rw * 0.5 + 0.5) * W;
    const double y = (0.5 - static_cast<double>(c.y) * rw * 0.5) * H;
    return DVec2(static_cast<float>(x), static_cast<float>(y));
}

// Unsnapped barycentrics with w = 1 are screen barycentrics divided by their float sum: a few
// float roundings of values of order 1 (the double plane itself is exact to ~1e-15).
constexpr double kUnsnappedTol = 4e-7;

} // namespace

TEST_CASE("interpolation: unsnapped changes attributes only, never coverage or depth",
          "[raster][interp]") {
    Scene s = offGridScene();
    DrawInput snapped = s.input(16);
    DrawInput unsnapped = snapped;
    unsnapped.interpolation = Interpolation::Unsnapped;
    const RasterResult a = rasterize(snapped);
    const RasterResult b = rasterize(unsnapped);
    REQUIRE(a.triangles.size() == b.triangles.size());
    CHECK(a.vis.triangle == b.vis.triangle);
    CHECK(std::memcmp(a.vis.depth.data(), b.vis.depth.data(), a.vis.depth.size() * sizeof(float)) ==
          0);
    CHECK(a.stats.pixelsCovered == b.stats.pixelsCovered);
    CHECK(a.stats.pixelsCovered > 1500);
    for (std::size_t t = 0; t < a.triangles.size(); ++t) {
        CHECK(std::memcmp(a.triangles[t].x, b.triangles[t].x, sizeof a.triangles[t].x) == 0);
        CHECK(std::memcmp(a.triangles[t].y, b.triangles[t].y, sizeof a.triangles[t].y) == 0);
        CHECK(a.triangles[t].zdx == b.triangles[t].zdx);
        CHECK(a.triangles[t].zdy == b.triangles[t].zdy);
    }
    // The same with perspective (w != 1) and near-plane clipping.
    for (std::size_t i = 0; i < s.clip.size(); ++i) {
        const float w = 0.5f + 0.37f * static_cast<float>(i);
        s.clip[i] *= w;
    }
    s.clip[1].z = -1.5f * s.clip[1].w; // beyond the near plane
    const DrawInput ps = s.input(16);
    DrawInput pu = ps;
    pu.interpolation = Interpolation::Unsnapped;
    const RasterResult c = rasterize(ps);
    const RasterResult d = rasterize(pu);
    CHECK(c.stats.clipped > 0);
    CHECK(c.vis.triangle == d.vis.triangle);
    CHECK(std::memcmp(c.vis.depth.data(), d.vis.depth.data(), c.vis.depth.size() * sizeof(float)) ==
          0);
}

TEST_CASE("interpolation: unsnapped barycentrics are those of the float window positions",
          "[raster][interp]") {
    const Scene s = offGridScene();
    DrawInput in = s.input(16);
    in.interpolation = Interpolation::Unsnapped;
    const RasterResult r = rasterize(in);
    const RasterResult snapped = rasterize(s.input(16));
    int checked = 0, snappedFar = 0;
    for (int y = 0; y < s.height; ++y) {
        for (int x = 0; x < s.width; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * s.width + x;
            const std::uint32_t tri = r.vis.triangle[i];
            if (tri == kNoTriangle) {
                continue;
            }
            const SetupTriangle& t = r.triangles[tri];
            const std::size_t base = static_cast<std::size_t>(t.sourceTriangle) * 3;
            DVec2 p[3];
            for (int k = 0; k < 3; ++k) {
                p[k] = floatWindow(s.clip[s.indices[base + k]], s.width, s.height);
            }
            // Analytic barycentrics of the pixel centre against the float vertices, in double.
            const DVec2 c(x + 0.5, y + 0.5);
            const auto cross2 = [](DVec2 u, DVec2 v) { return u.x * v.y - u.y * v.x; };
            const double area = cross2(p[1] - p[0], p[2] - p[0]);
            const double l[3] = {cross2(p[1] - c, p[2] - c) / area,
                                 cross2(p[2] - c, p[0] - c) / area,
                                 cross2(p[0] - c, p[1] - c) / area};
            const Vec3 w = evalPixel(t, x, y).weights;
            const Vec3 ws = evalPixel(snapped.triangles[tri], x, y).weights;
            INFO("pixel " << x << "," << y);
            double snappedErr = 0.0;
            for (int k = 0; k < 3; ++k) {
                REQUIRE_THAT(double(w[k]), Catch::WithinAbs(l[k], kUnsnappedTol));
                snappedErr = std::max(snappedErr, std::abs(double(ws[k]) - l[k]));
            }
            snappedFar += snappedErr > 10.0 * kUnsnappedTol ? 1 : 0;
            ++checked;
        }
    }
    CHECK(checked > 1500);
    // The snapped convention is measurably different on these vertices (the test can tell).
    CHECK(snappedFar > checked / 2);
}
