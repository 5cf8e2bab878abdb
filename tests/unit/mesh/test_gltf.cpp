// glTF loading and the mesh writers (mesh/mesh.h, mesh/mesh_export.h): what is written reads
// back bit for bit, node transforms apply, bad files name the place.
#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "sandref/core/error.h"
#include "sandref/mesh/mesh.h"
#include "sandref/mesh/mesh_export.h"
#include "support/cli.h"
#include "support/errors.h"

using namespace sandref;
using sandref::test::errorOf;

namespace {

template <typename T>
bool sameBits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// A small dune field as export-mesh writes one, with UV tangents (a meshUV material's mesh).
ExportedMesh duneMesh() {
    HeightFieldDesc hf;
    hf.sizeX = 20.0;
    hf.sizeZ = 10.0;
    hf.resX = 24;
    hf.resZ = 12;
    hf.duneHeight = 2.0;
    hf.duneWavelength = 7.0;
    Transform xf;
    xf.translate = DVec3(1.0, -0.5, 2.0);
    xf.rotateDeg = DVec3(3.0, 20.0, -2.0);
    Mesh m = buildHeightField(hf, xf, 0);
    computeTangents(m);
    ExportedMesh e;
    e.name = "dunes";
    e.material = "sand";
    e.positions = m.positions;
    e.normals = m.normals;
    e.tangents = m.tangents;
    e.uvs = m.uvs;
    e.indices = m.indices;
    return e;
}

} // namespace

TEST_CASE("gltf: glb and gltf files read back bit for bit", "[mesh][gltf]") {
    const ExportedMesh e = duneMesh();
    for (const bool binary : {true, false}) {
        CAPTURE(binary);
        const std::string bytes = gltfFileBytes({&e, 1}, binary);
        CHECK((bytes.compare(0, 4, "glTF") == 0) == binary);
        const Mesh m = parseGltf(bytes, "mem.glb", "", Transform{}, 3);
        CHECK(m.material == 3);
        CHECK(sameBits(m.positions, e.positions));
        CHECK(sameBits(m.normals, e.normals));
        CHECK(sameBits(m.tangents, e.tangents));
        CHECK(sameBits(m.uvs, e.uvs));
        CHECK(m.indices == e.indices);
    }
}

TEST_CASE("gltf: a scene transform applies as for OBJ meshes", "[mesh][gltf]") {
    ExportedMesh e = duneMesh();
    e.tangents.clear();
    const std::string bytes = gltfFileBytes({&e, 1}, true);
    Transform xf;
    xf.translate = DVec3(0.0, 10.0, 0.0);
    xf.scale = DVec3(-1.0, 1.0, 1.0); // a mirror: winding reversed
    const Mesh m = parseGltf(bytes, "mem.glb", "", xf, 0);
    REQUIRE(m.positions.size() == e.positions.size());
    CHECK(m.positions[5].x == -e.positions[5].x);
    CHECK(m.positions[5].y == e.positions[5].y + 10.0f);
    CHECK(m.indices[1] == e.indices[2]);
    CHECK(m.indices[2] == e.indices[1]);
    CHECK(m.tangents.empty()); // none stored: computed later where a material needs them
}

TEST_CASE("obj export: every value reads back exactly through the OBJ loader", "[mesh][obj]") {
    const ExportedMesh e = duneMesh();
    const std::string text = objFileText({&e, 1});
    const Mesh m = parseObj(text, "mem.obj", Transform{}, 0);
    // The loader numbers vertices by first use; the height field's triangles use them out of
    // order, so compare through the corners.
    REQUIRE(m.indices.size() == e.indices.size());
    std::size_t differ = 0;
    for (std::size_t c = 0; c < e.indices.size(); ++c) {
        const std::uint32_t a = e.indices[c], b = m.indices[c];
        differ += std::memcmp(&e.positions[a], &m.positions[b], sizeof(Vec3)) != 0 ||
                          std::memcmp(&e.normals[a], &m.normals[b], sizeof(Vec3)) != 0 ||
                          std::memcmp(&e.uvs[a], &m.uvs[b], sizeof(Vec2)) != 0
                      ? 1u
                      : 0u;
    }
    CHECK(differ == 0u);
    CHECK(m.positions.size() == e.positions.size());
}

TEST_CASE("gltf: bad files name the file and the place", "[mesh][gltf][bad-input]") {
    CHECK(errorOf([] {
              (void)parseGltf("{", "x.gltf", "", Transform{}, 0);
          }).rfind("x.gltf: cannot read glTF file: tinygltf: ", 0) == 0);
    CHECK(errorOf([] {
              (void)parseGltf("glTF\x02", "x.glb", "", Transform{}, 0);
          }).rfind("x.glb: cannot read glTF file: ", 0) == 0);
    CHECK(errorOf([] { (void)loadGltf("/nonexistent/x.glb", Transform{}, 0); }) ==
          "/nonexistent/x.glb: cannot read glTF file: No such file or directory");
    // No triangles at all.
    const std::string empty = R"({"asset": {"version": "2.0"}})";
    CHECK(errorOf([&] { (void)parseGltf(empty, "e.gltf", "", Transform{}, 0); }) ==
          "e.gltf: no triangles");
}

TEST_CASE("gltf: a buffer in a file beside the .gltf is read", "[mesh][gltf]") {
    const std::filesystem::path d = sandref::test::tempDir("gltf-external");
    const float xyz[9] = {0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 0.0f, -1.0f};
    std::ofstream(d / "tri.bin", std::ios::binary)
        .write(reinterpret_cast<const char*>(xyz), sizeof xyz);
    std::ofstream(d / "tri.gltf") << R"({"asset": {"version": "2.0"},
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [{"byteLength": 36, "uri": "tri.bin"}]})";
    const Mesh m = loadGltf((d / "tri.gltf").string(), Transform{}, 0);
    REQUIRE(m.positions.size() == 3u);
    CHECK(m.positions[1] == Vec3(1.0f, 0.0f, 0.0f));
    CHECK(m.normals[0] == Vec3(0.0f, 1.0f, 0.0f)); // face normal of a CCW triangle seen from +Y
    std::filesystem::remove(d / "tri.bin");
    const std::string missing =
        errorOf([&] { (void)loadGltf((d / "tri.gltf").string(), Transform{}, 0); });
    CAPTURE(missing);
    CHECK(missing.rfind((d / "tri.gltf").string() + ": cannot read glTF file: tinygltf: ", 0) == 0);
    CHECK(missing.find("tri.bin") != std::string::npos);
    std::filesystem::remove_all(d);
}
