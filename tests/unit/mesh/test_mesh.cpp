// Dune height field, OBJ loading of the shipped and test files, tangents and the model matrix
// (mesh/mesh.h). Hostile OBJ text is test_obj_parse.cpp.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <string>

#include <tbb/global_control.h>

#include "sandref/core/error.h"
#include "sandref/mesh/mesh.h"
#include "support/errors.h"

using namespace sandref;
using sandref::test::errorOf;

namespace {

const std::string kObjDir = std::string(SANDREF_SOURCE_DIR) + "/tests/data/scene/obj/";
const std::string kPillar = std::string(SANDREF_SOURCE_DIR) + "/scenes/meshes/pillar.obj";
constexpr double kUnitTol = 1e-5;        // float-stored unit vectors
constexpr double kExactTol = 1e-6;       // float results of exact closed forms
constexpr double kReposeLimitDeg = 35.0; // the angle of repose of dry sand is about 30-34 deg

DVec3 geometricNormal(const Mesh& m, std::size_t t) {
    const DVec3 p0(m.positions[m.indices[3 * t]]), p1(m.positions[m.indices[3 * t + 1]]),
        p2(m.positions[m.indices[3 * t + 2]]);
    return glm::cross(p1 - p0, p2 - p0);
}

double maxSlopeDeg(const Mesh& m) {
    double maxDeg = 0.0;
    for (const Vec3& n : m.normals) {
        maxDeg = std::max(maxDeg, std::acos(std::clamp(static_cast<double>(n.y), -1.0, 1.0)) *
                                      180.0 / std::numbers::pi);
    }
    return maxDeg;
}

} // namespace

TEST_CASE("buildHeightField: vertex and triangle counts are exact", "[mesh]") {
    HeightFieldDesc d;
    d.resX = 7;
    d.resZ = 5;
    d.sizeX = 14.0;
    d.sizeZ = 10.0;
    const Mesh m = buildHeightField(d, Transform{}, 3);
    CHECK(m.positions.size() == 8u * 6u);
    CHECK(m.normals.size() == 48u);
    CHECK(m.tangents.empty()); // worldXZ frames are evaluated per pixel (spec §8.1)
    CHECK(m.uvs.size() == 48u);
    CHECK(m.triangleCount() == 7u * 5u * 2u);
    CHECK(m.material == 3);
    // The grid spans [-size/2, size/2] and uvs are the local (x, z) in metres.
    CHECK(m.positions.front().x == -7.0f);
    CHECK(m.positions.back().z == 5.0f);
    CHECK(m.uvs[9] == Vec2(m.positions[9].x, m.positions[9].z));
    for (const std::uint32_t i : m.indices) {
        CHECK(i < 48u);
    }
}

TEST_CASE("buildHeightField: finite positions, unit normals, CCW seen from above", "[mesh]") {
    HeightFieldDesc d; // defaults: 6 m dunes, 40 m apart, on 200 m
    d.resX = 200;
    d.resZ = 150;
    const Mesh m = buildHeightField(d, Transform{}, 0);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        REQUIRE(std::isfinite(m.positions[i].y));
        REQUIRE(glm::length(m.normals[i]) == Approx(1.0).margin(kUnitTol));
    }
    std::size_t up = 0;
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
        up += geometricNormal(m, t).y > 0.0 ? 1 : 0;
    }
    CHECK(up == m.triangleCount());
}

TEST_CASE("buildHeightField: flat ground has normals (0, 1, 0) at every vertex", "[mesh]") {
    HeightFieldDesc d;
    d.duneHeight = 0.0;
    d.resX = 4;
    d.resZ = 4;
    const Mesh m = buildHeightField(d, Transform{}, 0);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        REQUIRE(m.positions[i].y == 0.0f);
        REQUIRE(m.normals[i] == Vec3(0.0f, 1.0f, 0.0f));
    }
}

TEST_CASE("buildHeightField: normals are the central differences of spec 8.1", "[mesh]") {
    HeightFieldDesc d;
    d.resX = 32;
    d.resZ = 24;
    const Mesh m = buildHeightField(d, Transform{}, 0);
    const double dx = d.sizeX / d.resX, dz = d.sizeZ / d.resZ;
    const std::size_t nx = static_cast<std::size_t>(d.resX) + 1;
    for (std::size_t i = 0; i < m.positions.size(); i += 29) {
        // The grid coordinates as the builder computes them, in double.
        const double x = -0.5 * d.sizeX + static_cast<double>(i % nx) * dx;
        const double z = -0.5 * d.sizeZ + static_cast<double>(i / nx) * dz;
        const double hx = (duneHeight(d, x + dx, z) - duneHeight(d, x - dx, z)) / (2.0 * dx);
        const double hz = (duneHeight(d, x, z + dz) - duneHeight(d, x, z - dz)) / (2.0 * dz);
        const DVec3 n = glm::normalize(DVec3(-hx, 1.0, -hz));
        REQUIRE(m.normals[i].x == Approx(n.x).margin(1e-6));
        REQUIRE(m.normals[i].y == Approx(n.y).margin(1e-6));
        REQUIRE(m.normals[i].z == Approx(n.z).margin(1e-6));
    }
}

TEST_CASE("duneHeight: slip faces stay below the angle of repose", "[mesh]") {
    for (const std::uint32_t seed : {1u, 7u, 0x6C17u}) {
        for (const double height : {6.0, 20.0}) {
            HeightFieldDesc d;
            d.seed = seed;
            d.duneHeight = height;
            d.resX = 400; // 0.5 m cells: a 12 m slip face spans many of them
            d.resZ = 400;
            const Mesh m = buildHeightField(d, Transform{}, 0);
            const double maxDeg = maxSlopeDeg(m);
            INFO("seed " << seed << " height " << height << " max slope " << maxDeg);
            CHECK(maxDeg < kReposeLimitDeg);
            CHECK(maxDeg > 22.0); // real slip faces, not a gentle sine swell
        }
    }
}

TEST_CASE("duneHeight: profiles are asymmetric (long windward, short lee)", "[mesh]") {
    HeightFieldDesc d;
    d.wind = DVec2(1.0, 0.0);
    std::size_t lee = 0, total = 0;
    constexpr double kStep = 0.1; // metres, well below the slip face length
    for (double z = -90.0; z <= 90.0; z += 15.0) {
        for (double x = -100.0; x < 100.0; x += kStep) {
            const double dh = duneHeight(d, x + kStep, z) - duneHeight(d, x, z);
            lee += dh < 0.0 ? 1 : 0;
            ++total;
        }
    }
    // Falling slopes along the wind are the slip faces (<= 30% of a period) plus swell.
    CHECK(static_cast<double>(lee) / static_cast<double>(total) < 0.4);
}

TEST_CASE("duneHeight: deterministic per seed, different between seeds", "[mesh]") {
    HeightFieldDesc a;
    HeightFieldDesc b = a;
    b.seed = 2;
    double maxDiff = 0.0;
    for (int i = 0; i < 200; ++i) {
        const double x = -100.0 + i, z = 37.0 - 0.5 * i;
        CHECK(duneHeight(a, x, z) == duneHeight(a, x, z));
        maxDiff = std::max(maxDiff, std::abs(duneHeight(a, x, z) - duneHeight(b, x, z)));
    }
    CHECK(maxDiff > 1.0);
    // The same mesh for one thread and for many.
    HeightFieldDesc d;
    d.resX = 96;
    d.resZ = 80;
    Mesh single;
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        single = buildHeightField(d, Transform{}, 0);
    }
    const Mesh many = buildHeightField(d, Transform{}, 0);
    CHECK(single.positions == many.positions);
    CHECK(single.normals == many.normals);
}

TEST_CASE("buildHeightField: the transform moves positions and normals", "[mesh]") {
    HeightFieldDesc d;
    d.resX = 16;
    d.resZ = 16;
    Transform xf;
    xf.translate = DVec3(5.0, -1.0, 2.0);
    xf.rotateDeg = DVec3(0.0, 90.0, 0.0);
    const Mesh local = buildHeightField(d, Transform{}, 0);
    const Mesh world = buildHeightField(d, xf, 0);
    const DMat4 m = modelMatrix(xf);
    for (std::size_t i = 0; i < local.positions.size(); i += 37) {
        const DVec3 p = DVec3(m * DVec4(DVec3(local.positions[i]), 1.0));
        CHECK(world.positions[i].x == Approx(p.x).margin(1e-4));
        CHECK(world.positions[i].z == Approx(p.z).margin(1e-4));
        // A rotation about +y takes (nx, ny, nz) to (nz, ny, -nx).
        CHECK(world.normals[i].x == Approx(local.normals[i].z).margin(kUnitTol));
        CHECK(world.normals[i].z == Approx(-local.normals[i].x).margin(kUnitTol));
    }
    // A mirror keeps front faces counter-clockwise seen from above.
    Transform mirror;
    mirror.scale = DVec3(-1.0, 1.0, 1.0);
    const Mesh mirrored = buildHeightField(d, mirror, 0);
    for (std::size_t t = 0; t < mirrored.triangleCount(); ++t) {
        REQUIRE(geometricNormal(mirrored, t).y > 0.0);
    }
}

TEST_CASE("modelMatrix: scale, then X, Y, Z rotations, then translation", "[mesh]") {
    Transform xf;
    xf.translate = DVec3(1.0, 2.0, 3.0);
    xf.rotateDeg = DVec3(90.0, 90.0, 0.0);
    xf.scale = DVec3(2.0, 1.0, 1.0);
    const DMat4 m = modelMatrix(xf);
    const DVec3 a = DVec3(m * DVec4(1.0, 0.0, 0.0, 1.0)); // S: (2,0,0); Rx: same; Ry: (0,0,-2)
    const DVec3 b = DVec3(m * DVec4(0.0, 1.0, 0.0, 1.0)); // Rx: (0,0,1); Ry: (1,0,0)
    constexpr double kTrigTol = 1e-12;                    // cos(pi/2) is not exactly 0
    CHECK(a.x == Approx(1.0).margin(kTrigTol));
    CHECK(a.y == Approx(2.0).margin(kTrigTol));
    CHECK(a.z == Approx(1.0).margin(kTrigTol));
    CHECK(b.x == Approx(2.0).margin(kTrigTol));
    CHECK(b.y == Approx(2.0).margin(kTrigTol));
    CHECK(b.z == Approx(3.0).margin(kTrigTol));
    CHECK(modelMatrix(Transform{}) == DMat4(1.0));
}

TEST_CASE("loadObj: the pillar loads with its counts, uvs, normals and tangents", "[mesh]") {
    const Mesh m = loadObj(kPillar, Transform{}, 2);
    // The file lists 306 vertices, each face corner using equal v/vt/vn indices, and 512
    // triangles (15 ring bands x 16 segments x 2, plus two 16-triangle caps).
    CHECK(m.positions.size() == 306u);
    CHECK(m.triangleCount() == 512u);
    CHECK(m.uvs.size() == 306u);
    CHECK(m.tangents.size() == 306u);
    CHECK(m.material == 2);
    Vec3 lo(1e9f), hi(-1e9f);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        lo = glm::min(lo, m.positions[i]);
        hi = glm::max(hi, m.positions[i]);
        REQUIRE(glm::length(m.normals[i]) == Approx(1.0).margin(kUnitTol));
        REQUIRE(std::abs(m.tangents[i].w) == 1.0f);
        REQUIRE(std::abs(static_cast<double>(glm::dot(Vec3(m.tangents[i]), m.normals[i]))) <
                kUnitTol);
    }
    CHECK(lo.y == 0.0f);
    CHECK(hi.y > 5.8f);
    CHECK(hi.y <= 6.0f);
    CHECK(hi.x - lo.x == Approx(1.0).margin(0.05)); // "about 1 m wide"
    // The winding agrees with the stored normals: front faces are the outside.
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
        const DVec3 avg = DVec3(m.normals[m.indices[3 * t]]) +
                          DVec3(m.normals[m.indices[3 * t + 1]]) +
                          DVec3(m.normals[m.indices[3 * t + 2]]);
        REQUIRE(glm::dot(geometricNormal(m, t), avg) > 0.0);
    }
}

TEST_CASE("loadObj: missing normals are exact face normals", "[mesh]") {
    const Mesh quad = loadObj(kObjDir + "quad_no_normals.obj", Transform{}, 0);
    CHECK(quad.positions.size() == 4u); // de-duplicated: the two triangles share two corners
    CHECK(quad.triangleCount() == 2u);
    for (std::size_t i = 0; i < 4; ++i) {
        CHECK(quad.normals[i].x == Approx(0.0).margin(kExactTol));
        CHECK(quad.normals[i].y == Approx(0.6).margin(kExactTol));
        CHECK(quad.normals[i].z == Approx(0.8).margin(kExactTol));
        // uv u runs along +x, v along (0, 0.8, -0.6) = cross(N, T): w = +1
        CHECK(quad.tangents[i].x == Approx(1.0).margin(kExactTol));
        CHECK(quad.tangents[i].w == 1.0f);
    }
    // Area weighting: the shared corners get normalize(cross1 + cross2) = normalize(1, 3, 0).
    const Mesh tent = loadObj(kObjDir + "tent.obj", Transform{}, 0);
    REQUIRE(tent.positions.size() == 4u);
    CHECK(tent.uvs.empty());
    CHECK(tent.tangents.empty());
    const double r10 = std::sqrt(10.0);
    for (std::size_t i = 0; i < 4; ++i) {
        const Vec3 p = tent.positions[i];
        const Vec3 n = tent.normals[i];
        if (p.x == 0.0f && p.y == 0.0f) { // on the shared edge
            CHECK(n.x == Approx(1.0 / r10).margin(kExactTol));
            CHECK(n.y == Approx(3.0 / r10).margin(kExactTol));
        } else if (p.x == 2.0f) {
            CHECK(n == Vec3(0.0f, 1.0f, 0.0f));
        } else {
            CHECK(n.x == Approx(std::sqrt(0.5)).margin(kExactTol));
            CHECK(n.y == Approx(std::sqrt(0.5)).margin(kExactTol));
        }
    }
    const Mesh rel = loadObj(kObjDir + "relative_indices.obj", Transform{}, 0);
    CHECK(rel.triangleCount() == 1u);
    CHECK(rel.normals[0] == Vec3(0.0f, -1.0f, 0.0f));
}

TEST_CASE("loadObj: broken files are InputErrors with file and line", "[mesh]") {
    const auto err = [](const std::string& name) {
        std::string msg = errorOf([&] { (void)loadObj(kObjDir + name, Transform{}, 0); });
        return msg.substr(msg.find(name));
    };
    CHECK(err("missing_vt.obj") == "missing_vt.obj:5: face refers to texture coordinate 2, but 1 "
                                   "texture coordinate is defined before it");
    CHECK(err("inf.obj") == "inf.obj:4: vertex: non-finite value 'inf'");
    CHECK(err("bad_arity.obj") == "bad_arity.obj:3: vertex: expected 3, 4, 6 or 7 numbers, got 5");
    CHECK(err("does_not_exist.obj") ==
          "does_not_exist.obj: cannot read OBJ file: No such file or directory");
    // A folder is not a file.
    const std::string dirMsg = errorOf([&] { (void)loadObj(kObjDir, Transform{}, 0); });
    CHECK(dirMsg == kObjDir + ": cannot read OBJ file: is a directory");
}

TEST_CASE("computeTangents: empty without uvs, unit and orthogonal with them", "[mesh]") {
    Mesh m;
    m.positions = {Vec3(0.0f), Vec3(1.0f, 0.0f, 0.0f), Vec3(0.0f, 0.0f, -1.0f)};
    m.normals = {Vec3(0.0f, 1.0f, 0.0f), Vec3(0.0f, 1.0f, 0.0f), Vec3(0.0f, 1.0f, 0.0f)};
    m.indices = {0, 1, 2};
    computeTangents(m);
    CHECK(m.tangents.empty());
    // u along +x and v along -z: B = +1 * cross(+y, +x) = -z.
    m.uvs = {Vec2(0.0f), Vec2(1.0f, 0.0f), Vec2(0.0f, 1.0f)};
    computeTangents(m);
    REQUIRE(m.tangents.size() == 3u);
    for (const Vec4& t : m.tangents) {
        CHECK(t == Vec4(1.0f, 0.0f, 0.0f, 1.0f));
    }
    // Mirrored v: w flips.
    m.uvs = {Vec2(0.0f), Vec2(1.0f, 0.0f), Vec2(0.0f, -1.0f)};
    computeTangents(m);
    CHECK(m.tangents[0].w == -1.0f);
}
