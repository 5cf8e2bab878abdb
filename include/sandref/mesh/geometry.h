// Every mesh of a scene built and concatenated in world space: the rasterizer's and the
// geometry pass's vertex input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sandref/core/types.h"
#include "sandref/mesh/mesh.h"
#include "sandref/raster/raster.h"
#include "sandref/scene/scene.h"

namespace sandref {

struct Geometry {
    std::vector<Vec3> positions;
    std::vector<Vec3> normals; // unit; +Y where a mesh has none
    // UV tangents of meshUV meshes: xyz = T, w = handedness (B = w * cross(N, T)); w = 0: no UV
    // frame. Empty when no mesh has one (worldXZ frames are evaluated per pixel, spec §8.1).
    std::vector<Vec4> tangents;
    std::vector<Vec2> uvs; // mesh UVs (zero where the mesh has none)
    std::vector<std::uint32_t> indices;
    std::vector<std::uint16_t> triangleMaterial; // per triangle
    std::vector<raster::DrawRange> draws;        // one per mesh, in scene order
    // The statements each OBJ file had that sandref does not read (files with none left out).
    struct SkippedInFile {
        std::string file;
        std::vector<SkippedStatement> statements;
    };
    std::vector<SkippedInFile> skipped;
    [[nodiscard]] std::size_t triangleCount() const noexcept { return indices.size() / 3; }
};

// The skipped statements as one line: "a.obj: vw 2 (first at line 13), cstype 1 (line 20);
// b.obj: ..." ("" when there are none), for `--stats` and the one warning line.
[[nodiscard]] std::string describeSkipped(const std::vector<Geometry::SkippedInFile>& skipped);

// One mesh of the scene: the height field generated, or the OBJ file loaded.
[[nodiscard]] Mesh buildMesh(const MeshDesc& desc);

// Every mesh in scene order (draws[i] is scene.meshes[i]), so broken OBJ files are reported
// before rendering starts. Throws InputError when the total passes 2^32 vertices.
[[nodiscard]] Geometry buildGeometry(const Scene& scene);

} // namespace sandref
