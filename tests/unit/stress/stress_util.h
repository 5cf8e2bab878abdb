// Shared helpers of the numerical stress tests: seeded random numbers, triangle soups fed to
// the renderer as a Geometry (so zero normals reach the G-buffer resolve unchanged) or through
// a temporary OBJ file, a small in-code scene, and the checks every stressed frame must pass.
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include <catch2/catch.hpp>

#include "sandref/core/parallel.h"
#include "sandref/core/tiles.h"
#include "sandref/passes/frame.h"

namespace sandref::stress {

// Uniform doubles from a 64-bit Mersenne Twister, mapped by hand so the sequence does not
// depend on the standard library's distribution algorithms.
class Random {
public:
    explicit Random(std::uint64_t seed) : engine_(seed) {}
    // [0, 1)
    double unit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
    double range(double lo, double hi) { return lo + (hi - lo) * unit(); }
    // Magnitude spread evenly over the decades between lo and hi (both > 0).
    double logRange(double lo, double hi) { return std::exp(range(std::log(lo), std::log(hi))); }
    double sign() { return unit() < 0.5 ? -1.0 : 1.0; }

private:
    std::mt19937_64 engine_;
};

// Indexed triangles in world space; `normals` may hold zero vectors on purpose.
struct Soup {
    std::vector<Vec3> positions;
    std::vector<Vec3> normals;
    std::vector<std::uint32_t> indices;

    std::uint32_t add(const Vec3& p, const Vec3& n = Vec3{0.0f, 1.0f, 0.0f}) {
        positions.push_back(p);
        normals.push_back(n);
        return static_cast<std::uint32_t>(positions.size() - 1);
    }
    void triangle(const Vec3& a, const Vec3& b, const Vec3& c,
                  const Vec3& n = Vec3{0.0f, 1.0f, 0.0f}) {
        indices.push_back(add(a, n));
        indices.push_back(add(b, n));
        indices.push_back(add(c, n));
    }
    [[nodiscard]] std::uint64_t triangleCount() const { return indices.size() / 3; }
};

// The soup as one mesh of material 0: no tangent frame (w = 0, the resolve then uses its
// world-planar frame) and zero UVs, as buildGeometry stores an OBJ without them.
[[nodiscard]] inline Geometry makeGeometry(const Soup& soup, bool twoSided) {
    Geometry g;
    g.positions = soup.positions;
    g.normals = soup.normals;
    g.tangents.assign(soup.positions.size(), Vec4{0.0f});
    g.uvs.assign(soup.positions.size(), Vec2{0.0f});
    g.indices = soup.indices;
    g.triangleMaterial.assign(soup.triangleCount(), 0);
    raster::DrawRange d;
    d.triangleCount = static_cast<std::uint32_t>(soup.triangleCount());
    d.cull = twoSided ? raster::CullMode::None : raster::CullMode::Back;
    g.draws.push_back(d);
    return g;
}

// 64x48 pixels, camera at the origin looking down -z, one sun, one sand material with every
// layer on (sparkles too) and small procedural maps so each render stays cheap.
[[nodiscard]] inline Scene baseScene() {
    Scene s;
    s.file = "stress.json";
    s.render.width = 64;
    s.render.height = 48;
    s.render.tileSize = 16;
    s.camera.eye = DVec3{0.0};
    s.camera.target = DVec3{0.0, 0.0, -1.0};
    s.camera.up = DVec3{0.0, 1.0, 0.0};
    s.camera.fovYDeg = 60.0;
    s.camera.near = 0.1;
    s.camera.far = 1000.0;
    s.ambient = Vec3{0.1f, 0.1f, 0.1f};
    Light sun;
    sun.direction = Vec3{0.0f, 0.6f, 0.8f};
    s.lights.push_back(sun);
    Material m;
    m.name = "sand";
    m.twoSided = true;
    m.shading.sparkle.enabled = true;
    m.glitter.map.size = 64;
    m.sparkleMap.map.size = 64;
    m.detail.wavy.size = 64;
    m.detail.small.size = 64;
    s.materials.push_back(m);
    return s;
}

// Everything prepareFrame does, with the given geometry in place of the scene's meshes.
[[nodiscard]] inline Frame renderGeometry(const Scene& scene, const Geometry& geo, int threads,
                                          int tileSize) {
    Scene s = scene;
    s.render.tileSize = tileSize;
    const ThreadLimit limit(threads);
    PreparedFrame pf;
    pf.geometry = geo;
    pf.needs = analyseNeeds(s);
    pf.textures = prepareTextures(s, pf.needs);
    pf.camera = makeCameraSetup(s.camera, s.render.width, s.render.height);
    const std::vector<Vec4> clip = transformVertices(pf.geometry, pf.camera);
    raster::DrawInput in;
    in.width = s.render.width;
    in.height = s.render.height;
    in.tileSize = tileSize;
    in.clipPositions = clip;
    in.indices = pf.geometry.indices;
    in.draws = pf.geometry.draws;
    const TileGrid grid(in.width, in.height, tileSize);
    pf.tileHasCoverage.assign(static_cast<std::size_t>(grid.count()), 0);
    raster::rasterizeInto(in, pf.raster, [&](const Rect& r) {
        pf.tileHasCoverage[static_cast<std::size_t>(grid.indexAt(r.x0, r.y0))] = 1;
    });
    RenderStats stats;
    stats.raster = pf.raster.stats;
    RenderOptions o;
    o.threads = threads;
    return renderPrepared(s, pf, o, stats);
}

// A uniquely named OBJ file in the temporary folder, removed when it goes out of scope.
class TempObj {
public:
    explicit TempObj(const std::string& text) {
        static std::atomic<int> counter{0};
        path_ = std::filesystem::temp_directory_path() /
                ("sandref-stress-" + std::to_string(::getpid()) + "-" +
                 std::to_string(counter.fetch_add(1)) + ".obj");
        std::ofstream f(path_, std::ios::binary);
        f << text;
    }
    TempObj(const TempObj&) = delete;
    TempObj& operator=(const TempObj&) = delete;
    ~TempObj() {
        std::error_code ec;
        std::filesystem::remove(path_, ec);
    }
    [[nodiscard]] std::string path() const { return path_.string(); }

private:
    std::filesystem::path path_;
};

// The soup written as OBJ text ("v" and "vn" lines, faces v//vn), coordinates printed with
// enough digits to read back the same floats.
[[nodiscard]] inline std::string toObj(const Soup& soup) {
    std::string s;
    char line[160];
    for (const Vec3& p : soup.positions) {
        std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", static_cast<double>(p.x),
                      static_cast<double>(p.y), static_cast<double>(p.z));
        s += line;
    }
    for (const Vec3& n : soup.normals) {
        std::snprintf(line, sizeof line, "vn %.9g %.9g %.9g\n", static_cast<double>(n.x),
                      static_cast<double>(n.y), static_cast<double>(n.z));
        s += line;
    }
    for (std::size_t i = 0; i + 2 < soup.indices.size(); i += 3) {
        const unsigned a = soup.indices[i] + 1, b = soup.indices[i + 1] + 1,
                       c = soup.indices[i + 2] + 1;
        std::snprintf(line, sizeof line, "f %u//%u %u//%u %u//%u\n", a, a, b, b, c, c);
        s += line;
    }
    return s;
}

// How many values of a plane are NaN, infinite or negative (0 for an empty plane).
[[nodiscard]] inline std::size_t countBadValues(const Buffer<float>& v) {
    std::size_t bad = 0;
    for (const float x : v) {
        bad += (std::isfinite(x) && x >= 0.0f) ? 0u : 1u;
    }
    return bad;
}

// Finite, non-negative beauty, layer planes and display image, and the counters' promises
// (docs/rasterizer.md "What is counted", renderer.h RenderStats).
inline void checkFrame(const Frame& f, const Scene& scene, std::uint64_t trianglesIn) {
    CHECK(countBadValues(f.layers.beauty) == 0u);
    for (std::size_t l = 0; l < f.layers.layer.size(); ++l) {
        CAPTURE(l);
        CHECK(countBadValues(f.layers.layer[l]) == 0u);
    }
    CHECK(countBadValues(f.display) == 0u);

    const raster::RasterStats& r = f.stats.raster;
    const std::uint64_t pixels = static_cast<std::uint64_t>(scene.render.width) *
                                 static_cast<std::uint64_t>(scene.render.height);
    const int tile = scene.render.tileSize;
    const std::uint64_t tiles = static_cast<std::uint64_t>(
        ((scene.render.width + tile - 1) / tile) * ((scene.render.height + tile - 1) / tile));
    CHECK(r.trianglesIn == trianglesIn);
    CHECK(r.clipped + r.dropped <= r.trianglesIn);
    // Every source triangle is dropped, rejected whole, or yields at least one piece counted
    // once; a clipped triangle yields at most 7 pieces (a triangle cut by six planes has at
    // most nine corners). Without clipping each triangle is exactly one piece.
    const std::uint64_t accounted = r.dropped + r.outside + r.degenerate + r.culled + r.setup;
    CHECK(accounted >= r.trianglesIn);
    CHECK(accounted <= r.trianglesIn + 6u * r.clipped);
    if (r.clipped == 0) {
        CHECK(accounted == r.trianglesIn);
    }
    CHECK(r.pixelsCovered <= pixels);
    CHECK(r.tilesNonEmpty <= tiles);
    CHECK(r.binned >= r.tilesNonEmpty);
    CHECK((r.binned == 0) == (r.tilesNonEmpty == 0));
    if (r.setup == 0) {
        CHECK(r.binned == 0u);
        CHECK(r.pixelsCovered == 0u);
    }
    std::uint64_t covered = 0;
    for (std::size_t i = 0; i < f.gbuffer.material.size(); ++i) {
        covered += f.gbuffer.covered(i) ? 1u : 0u;
    }
    CHECK(covered == r.pixelsCovered);
    CHECK(f.stats.pixelsShaded == r.pixelsCovered);
    CHECK(f.stats.tilesShaded <= r.tilesNonEmpty);
    CHECK(f.stats.lightEvaluations + f.stats.lightsSkipped ==
          f.stats.pixelsShaded * scene.lights.size());
    CHECK(f.stats.badNormals <= f.stats.pixelsShaded);
}

// Bit-for-bit equality of everything a frame outputs, and of its counters.
inline void checkSameFrame(const Frame& a, const Frame& b) {
    const auto same = [](const auto& x, const auto& y) {
        return x.size() == y.size() &&
               (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0);
    };
    CHECK(same(a.layers.beauty, b.layers.beauty));
    for (std::size_t l = 0; l < a.layers.layer.size(); ++l) {
        CAPTURE(l);
        CHECK(same(a.layers.layer[l], b.layers.layer[l]));
    }
    CHECK(same(a.gbuffer.depth, b.gbuffer.depth));
    CHECK(same(a.gbuffer.normal, b.gbuffer.normal));
    CHECK(same(a.display, b.display));
    CHECK(same(a.srgb8, b.srgb8));
    const raster::RasterStats &ra = a.stats.raster, &rb = b.stats.raster;
    CHECK(ra.trianglesIn == rb.trianglesIn);
    CHECK(ra.culled == rb.culled);
    CHECK(ra.clipped == rb.clipped);
    CHECK(ra.outside == rb.outside);
    CHECK(ra.degenerate == rb.degenerate);
    CHECK(ra.dropped == rb.dropped);
    CHECK(ra.setup == rb.setup);
    CHECK(ra.pixelsCovered == rb.pixelsCovered);
    CHECK(a.stats.pixelsShaded == b.stats.pixelsShaded);
    // Lights are culled per tile (docs/performance.md), so which (pixel, light) pairs are
    // evaluated and which skipped depends on the tile size; their sum does not.
    CHECK(a.stats.lightEvaluations + a.stats.lightsSkipped ==
          b.stats.lightEvaluations + b.stats.lightsSkipped);
    CHECK(a.stats.badNormals == b.stats.badNormals);
}

// Renders with 1 thread and tile 16, then 2 threads with tiles 64 and 8; checks each frame and
// that all three agree bit for bit. Returns the first frame for case-specific checks.
[[nodiscard]] inline Frame renderChecked(const Scene& scene, const Geometry& geo) {
    Scene s16 = scene, s64 = scene, s8 = scene;
    s16.render.tileSize = 16;
    s64.render.tileSize = 64;
    s8.render.tileSize = 8;
    const std::uint64_t n = geo.triangleCount();
    Frame ref = renderGeometry(s16, geo, 1, 16);
    {
        INFO("1 thread, tile 16");
        checkFrame(ref, s16, n);
    }
    {
        INFO("2 threads, tile 64");
        const Frame f = renderGeometry(s64, geo, 2, 64);
        checkFrame(f, s64, n);
        checkSameFrame(ref, f);
    }
    {
        INFO("2 threads, tile 8");
        const Frame f = renderGeometry(s8, geo, 2, 8);
        checkFrame(f, s8, n);
        checkSameFrame(ref, f);
    }
    {
        // The double pipeline (docs/accuracy.md) on the same geometry: finite, non-negative,
        // the same counters, and the same bits for 1 thread and tile 16 as for 2 and 64.
        INFO("double precision");
        Scene d16 = s16, d64 = s64;
        d16.render.precision = Precision::Double;
        d64.render.precision = Precision::Double;
        const Frame a = renderGeometry(d16, geo, 1, 16);
        checkFrame(a, d16, n);
        const Frame b = renderGeometry(d64, geo, 2, 64);
        checkFrame(b, d64, n);
        checkSameFrame(a, b);
        CHECK(a.stats.pixelsShaded == ref.stats.pixelsShaded);
    }
    return ref;
}

} // namespace sandref::stress
