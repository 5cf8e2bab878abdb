// Stress tests of the geometry path: seeded random triangle soups over twelve decades of scale,
// slivers, coincident vertices, triangles crossing w = 0 and the far plane, zero normals. Each
// frame must be finite and non-negative, identical for 1/2 threads and tile sizes 8/16/64, and
// keep the documented counters.
#include <cmath>

#include <catch2/catch.hpp>

#include "stress_util.h"

using namespace sandref;
using namespace sandref::stress;

namespace {

// A random unit vector, uniform on the sphere.
Vec3 randomDirection(Random& rng) {
    const double z = rng.range(-1.0, 1.0);
    const double phi = rng.range(0.0, 2.0 * 3.14159265358979323846);
    const double s = std::sqrt(1.0 - z * z);
    return Vec3{static_cast<float>(s * std::cos(phi)), static_cast<float>(s * std::sin(phi)),
                static_cast<float>(z)};
}

// A point inside the view of baseScene()'s camera (60 degree vertical field of view, aspect
// 4:3) at view depth in [zNear, zFar], at most `spread` of the half-extent from the axis.
Vec3 pointInView(Random& rng, double zNear, double zFar, double spread = 0.9) {
    const double depth = rng.range(zNear, zFar);
    const double halfY = depth * std::tan(3.14159265358979323846 / 6.0) * spread;
    const double halfX = halfY * 4.0 / 3.0;
    return Vec3{static_cast<float>(rng.range(-halfX, halfX)),
                static_cast<float>(rng.range(-halfY, halfY)), static_cast<float>(-depth)};
}

// Normals for the random soups: mostly random unit vectors, every fifth one zero.
Vec3 randomNormal(Random& rng, int i) {
    return i % 5 == 0 ? Vec3{0.0f} : randomDirection(rng);
}

// Nothing reached the tiles: no triangle set up or binned, no pixel covered or shaded.
void checkNothingDrawn(const Frame& f) {
    CHECK(f.stats.raster.setup == 0u);
    CHECK(f.stats.raster.binned == 0u);
    CHECK(f.stats.raster.pixelsCovered == 0u);
    CHECK(f.stats.pixelsShaded == 0u);
}

// Adds `count` triangles whose corners all lie in view between zNear and zFar.
void addTrianglesInView(Soup& soup, Random& rng, int count, double zNear, double zFar) {
    for (int t = 0; t < count; ++t) {
        soup.triangle(pointInView(rng, zNear, zFar), pointInView(rng, zNear, zFar),
                      pointInView(rng, zNear, zFar), randomNormal(rng, t));
    }
}

} // namespace

TEST_CASE("stress: random soups from 1e-6 m to 1e6 m around and in front of the camera",
          "[stress][soup]") {
    for (const std::uint64_t seed : {1u, 2u, 3u}) {
        for (const auto& [nearPlane, farPlane] : {std::pair{0.1, 1000.0}, std::pair{1e-6, 1e6}}) {
            CAPTURE(seed, nearPlane, farPlane);
            Random rng(seed);
            Soup soup;
            for (int t = 0; t < 200; ++t) {
                Vec3 p[3];
                for (Vec3& v : p) {
                    // Half the vertices anywhere around the eye, half in a cone in front of it.
                    Vec3 d = randomDirection(rng);
                    if (rng.unit() < 0.5) {
                        d.z = -std::abs(d.z) - 1.0f;
                    }
                    v = d * static_cast<float>(rng.logRange(1e-6, 1e6));
                }
                soup.triangle(p[0], p[1], p[2], randomNormal(rng, t));
            }
            Scene scene = baseScene();
            scene.camera.near = nearPlane;
            scene.camera.far = farPlane;
            const Frame f = renderChecked(scene, makeGeometry(soup, true));
            CHECK(f.stats.raster.dropped == 0u);
            CHECK(f.stats.raster.culled == 0u); // two-sided: nothing is culled
        }
    }
}

TEST_CASE("stress: random soups in view, one-sided, with back faces culled", "[stress][soup]") {
    Random rng(42);
    Soup soup;
    addTrianglesInView(soup, rng, 300, 1.0, 500.0);
    const Frame f = renderChecked(baseScene(), makeGeometry(soup, false));
    const raster::RasterStats& r = f.stats.raster;
    // Every vertex is inside the view volume, so nothing is clipped, dropped or rejected whole,
    // and about half the triangles face away.
    CHECK(r.clipped == 0u);
    CHECK(r.dropped == 0u);
    CHECK(r.culled > 100u);
    CHECK(r.setup > 100u);
    CHECK(r.trianglesIn == r.outside + r.degenerate + r.culled + r.setup);
    CHECK(r.pixelsCovered > 0u);
}

TEST_CASE("stress: coincident vertices are degenerate and draw nothing", "[stress][degenerate]") {
    Random rng(7);
    Soup soup;
    for (int t = 0; t < 100; ++t) {
        const Vec3 p = pointInView(rng, 0.5, 900.0);
        soup.triangle(p, p, p, Vec3{0.0f}); // one point three times
    }
    for (int t = 0; t < 100; ++t) {
        const Vec3 p = pointInView(rng, 0.5, 900.0), q = pointInView(rng, 0.5, 900.0);
        soup.triangle(p, q, p, randomDirection(rng)); // two corners coincide: a segment
    }
    const Frame f = renderChecked(baseScene(), makeGeometry(soup, true));
    const raster::RasterStats& r = f.stats.raster;
    CHECK(r.trianglesIn == 200u);
    CHECK(r.degenerate == 200u);
    CHECK(r.tilesNonEmpty == 0u);
    checkNothingDrawn(f);
}

TEST_CASE("stress: slivers with near-collinear vertices", "[stress][sliver]") {
    Random rng(11);
    Soup soup;
    for (int t = 0; t < 300; ++t) {
        const Vec3 a = pointInView(rng, 1.0, 200.0), b = pointInView(rng, 1.0, 200.0);
        // The third corner on the segment, pushed off it by a relative 1e-7 .. 1e-2.
        const float s = static_cast<float>(rng.unit());
        const Vec3 off = randomDirection(rng) *
                         (static_cast<float>(rng.logRange(1e-7, 1e-2)) * glm::length(b - a));
        soup.triangle(a, b, a + s * (b - a) + off, randomNormal(rng, t));
    }
    const Frame f = renderChecked(baseScene(), makeGeometry(soup, true));
    const raster::RasterStats& r = f.stats.raster;
    CHECK(r.clipped == 0u);
    CHECK(r.trianglesIn == r.outside + r.degenerate + r.setup);
    CHECK(r.setup > 0u);
}

TEST_CASE("stress: a soup entirely behind the camera is rejected whole", "[stress][clip]") {
    Random rng(5);
    Soup soup;
    for (int t = 0; t < 150; ++t) {
        Vec3 p[3];
        for (Vec3& v : p) {
            v = pointInView(rng, 1e-3, 1e3, 3.0);
            v.z = -v.z; // mirrored behind the eye: w < 0 for every vertex
        }
        soup.triangle(p[0], p[1], p[2], randomNormal(rng, t));
    }
    Scene scene = baseScene();
    scene.render.background = Vec3{0.25f, 0.5f, 0.75f};
    const Frame f = renderChecked(scene, makeGeometry(soup, true));
    const raster::RasterStats& r = f.stats.raster;
    // Behind the eye every vertex is beyond the near plane (z_clip < -w), so each triangle is
    // trivially outside before any clipping.
    CHECK(r.trianglesIn == 150u);
    CHECK(r.outside == 150u);
    CHECK(r.clipped == 0u);
    checkNothingDrawn(f);
    CHECK(f.stats.tilesShaded == 0u);
    std::size_t background = 0;
    for (std::size_t i = 0; i < f.layers.beauty.size(); i += 4) {
        background += (f.layers.beauty[i] == 0.25f && f.layers.beauty[i + 1] == 0.5f &&
                       f.layers.beauty[i + 2] == 0.75f && f.layers.beauty[i + 3] == 0.0f)
                          ? 1u
                          : 0u;
    }
    CHECK(background == 64u * 48u);
}

TEST_CASE("stress: triangles crossing w = 0 are clipped at the near plane", "[stress][clip]") {
    Random rng(9);
    Soup soup;
    for (int t = 0; t < 200; ++t) {
        const Vec3 a = pointInView(rng, 1.0, 100.0), b = pointInView(rng, 1.0, 100.0);
        Vec3 c;
        if (t % 4 == 0) {
            c = Vec3{0.0f}; // exactly at the eye: w = 0
        } else {
            c = pointInView(rng, 1e-3, 100.0, 2.0);
            c.z = -c.z; // behind the eye: w < 0
        }
        soup.triangle(a, b, c, randomNormal(rng, t));
    }
    const Frame f = renderChecked(baseScene(), makeGeometry(soup, true));
    const raster::RasterStats& r = f.stats.raster;
    // Two corners strictly inside the view volume, one beyond the near plane: no plane rejects
    // all three, so every triangle is clipped.
    CHECK(r.trianglesIn == 200u);
    CHECK(r.clipped == 200u);
    CHECK(r.dropped == 0u);
    CHECK(r.setup >= 1u);
    CHECK(r.pixelsCovered > 0u);
}

TEST_CASE("stress: triangles crossing and beyond the far plane", "[stress][clip]") {
    Random rng(13);
    Soup soup;
    for (int t = 0; t < 100; ++t) { // crossing far (and, for every other one, near too)
        const Vec3 a = pointInView(rng, 1.0, 900.0), b = pointInView(rng, 1.0, 900.0);
        Vec3 c = pointInView(rng, 2000.0, 1e6, 0.5);
        if (t % 2 == 1) {
            c = Vec3{c.x, c.y, 0.5f}; // behind the eye instead of beyond far
            soup.triangle(pointInView(rng, 1.5e3, 1e6, 0.5), b, c, randomNormal(rng, t));
            continue;
        }
        soup.triangle(a, b, c, randomNormal(rng, t));
    }
    addTrianglesInView(soup, rng, 50, 1.5e3, 1e6); // entirely beyond far
    const Frame f = renderChecked(baseScene(), makeGeometry(soup, true));
    const raster::RasterStats& r = f.stats.raster;
    CHECK(r.trianglesIn == 150u);
    CHECK(r.clipped == 100u);
    CHECK(r.outside >= 50u);
    CHECK(r.dropped == 0u);
}

TEST_CASE("stress: zero vertex normals are counted as bad normals", "[stress][normals]") {
    // A wall facing the camera that fills the view, with every vertex normal zero, and a second
    // wall whose corner normals cancel at its centroid.
    Soup soup;
    const Vec3 z{0.0f};
    soup.triangle({-100, -100, -10}, {100, -100, -10}, {100, 100, -10}, z);
    soup.triangle({-100, -100, -10}, {100, 100, -10}, {-100, 100, -10}, z);
    Scene scene = baseScene();
    for (const bool detail : {false, true}) {
        CAPTURE(detail);
        scene.materials[0].detail.enabled = detail;
        const Frame f = renderChecked(scene, makeGeometry(soup, false));
        CHECK(f.stats.raster.setup == 2u);
        CHECK(f.stats.pixelsShaded == 64u * 48u);
        // Spec §3: a zero normal shades as (0, 1, 0) and is counted, once per shaded pixel.
        CHECK(f.stats.badNormals == 64u * 48u);
    }
    Soup cancel;
    const Vec3 n{0.0f, 0.0f, 1.0f};
    cancel.indices = {cancel.add({-100, -100, -10}, n), cancel.add({100, -100, -10}, -n),
                      cancel.add({0, 100, -10}, z)};
    const Frame f = renderChecked(baseScene(), makeGeometry(cancel, false));
    CHECK(f.stats.raster.setup == 1u);
    CHECK(f.stats.pixelsShaded > 0u);
}

TEST_CASE("stress: a random soup through a temporary OBJ file", "[stress][obj]") {
    Random rng(21);
    Soup soup;
    for (int t = 0; t < 100; ++t) {
        soup.triangle(pointInView(rng, 0.05, 2e3, 1.5), pointInView(rng, 0.05, 2e3, 1.5),
                      pointInView(rng, 0.05, 2e3, 1.5), randomDirection(rng));
    }
    const TempObj obj(toObj(soup));
    Scene scene = baseScene();
    MeshDesc mesh;
    mesh.kind = MeshKind::Obj;
    mesh.objPath = obj.path();
    scene.meshes.push_back(mesh);
    const Geometry geo = buildGeometry(scene);
    REQUIRE(geo.triangleCount() == 100u);
    RenderOptions one;
    one.threads = 1;
    const Frame a = render(scene, one);
    checkFrame(a, scene, 100u);
    Scene other = scene;
    other.render.tileSize = 64;
    RenderOptions two;
    two.threads = 2;
    const Frame b = render(other, two);
    checkFrame(b, other, 100u);
    checkSameFrame(a, b);
    // The OBJ path and the in-memory geometry agree: same triangles, same pixels.
    checkSameFrame(a, renderGeometry(scene, geo, 1, 16));
}
