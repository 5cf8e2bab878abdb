// Triangle meshes in world space, ready for the rasterizer.
#pragma once

#include <cstdint>
#include <vector>

#include "sandref/core/types.h"
#include "sandref/scene/scene.h"

namespace sandref {

// Indexed triangle mesh. All per-vertex arrays have positions.size() entries (normals,
// tangents and uvs may be empty when the source has none). Tangents are xyz = T (unit,
// orthogonal to the normal), w = +-1 handedness such that B = w * cross(N, T) follows +v.
struct Mesh {
    std::vector<Vec3> positions; // world space
    std::vector<Vec3> normals;   // world space, unit
    std::vector<Vec4> tangents;
    std::vector<Vec2> uvs;
    std::vector<std::uint32_t> indices; // 3 per triangle, counter-clockwise front faces
    int material = 0;
    [[nodiscard]] std::size_t triangleCount() const noexcept { return indices.size() / 3; }
};

// Builds the dune height field's mesh in world space (transform applied), with central
// difference normals and the tangent frame of spec section 8.1.
[[nodiscard]] Mesh buildHeightField(const HeightFieldDesc& desc, const Transform& xf, int material);

// The dune height function h(x, z) in the height field's local metres.
[[nodiscard]] double duneHeight(const HeightFieldDesc& desc, double x, double z);

// Loads an OBJ through tinyobjloader, triangulated, transformed to world space; computes
// normals when missing and tangents from UVs when present. Throws InputError on broken files,
// NaN/Inf data or indices out of range, naming the file (and the line where known).
[[nodiscard]] Mesh loadObj(const std::string& path, const Transform& xf, int material);

// Builds every mesh of a scene in scene order (height fields generated, OBJ files loaded), so
// broken OBJ files are reported before rendering starts. Mesh i has scene.meshes[i].material.
[[nodiscard]] std::vector<Mesh> buildMeshes(const Scene& scene);

// Model matrix of a Transform (M = T * Rz * Ry * Rx * S).
[[nodiscard]] DMat4 modelMatrix(const Transform& xf);

// Fills tangents from positions, normals and uvs (per-triangle UV gradients accumulated per
// vertex, Gram-Schmidt against the normal). Leaves tangents empty when there are no uvs.
void computeTangents(Mesh& mesh);

} // namespace sandref
