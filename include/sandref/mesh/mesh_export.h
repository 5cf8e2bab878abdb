// Scene meshes written as files an engine loads (docs/export.md): glTF 2.0 (.glb, .gltf) and
// OBJ, holding exactly the vertex data sandref rasterizes.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sandref/core/types.h"
#include "sandref/mesh/geometry.h"
#include "sandref/scene/scene.h"

namespace sandref {

// One scene mesh as the rasterizer and the resolve read it: its draw's slice of Geometry, in
// world space, indices relative to its first vertex.
struct ExportedMesh {
    std::string name;     // meshExportName
    std::string material; // the scene material's name
    bool twoSided = false;
    Vec3 albedo{1.0f};
    float roughness = 1.0f, metalness = 0.0f;
    std::vector<Vec3> positions, normals;
    std::vector<Vec4> tangents; // UV tangents (w = +-1); empty where the mesh has no UV frame
    std::vector<Vec2> uvs;
    std::vector<std::uint32_t> indices; // 3 per triangle, counter-clockwise front faces
};

// The scene's name of mesh i, or "mesh<i>" when it has none.
[[nodiscard]] std::string meshExportName(const Scene& scene, std::size_t i);

// Every mesh of `scene` (geo = buildGeometry(scene)), in scene order.
[[nodiscard]] std::vector<ExportedMesh> exportedMeshes(const Scene& scene, const Geometry& geo);

// A glTF 2.0 asset: one node per mesh (no node transform: positions are in world space), one
// triangle primitive each with float32 POSITION, NORMAL, TEXCOORD_0 (and TANGENT where the mesh
// has a UV frame), uint32 indices, and one material per scene material (name, doubleSided,
// baseColorFactor = albedo, roughness, metalness). binary: GLB; otherwise glTF JSON with the
// buffer embedded as a base64 data URI (one self-contained file).
[[nodiscard]] std::string gltfFileBytes(std::span<const ExportedMesh> meshes, bool binary);

// Wavefront OBJ text: one object per mesh ("o", "usemtl"), every float printed with 9
// significant digits (exact for float32); no tangents (OBJ has none). The text is parsed back
// with the OBJ loader before it is returned; throws RenderError when anything it reads differs
// from `meshes` by one bit (a normal that is not unit to float precision, which the loader
// renormalises, loadObj).
[[nodiscard]] std::string objFileText(std::span<const ExportedMesh> meshes);

} // namespace sandref
