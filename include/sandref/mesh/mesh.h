// Triangle meshes in world space, ready for the rasterizer.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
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
// difference normals (spec §8.1) and uvs = local (x, z). No tangents: a worldXZ material
// evaluates its frame per pixel from the normal (spec §8.1); buildGeometry computes UV
// tangents for a height field only when its material maps by meshUV.
[[nodiscard]] Mesh buildHeightField(const HeightFieldDesc& desc, const Transform& xf, int material);

// The dune height function h(x, z) in the height field's local metres.
[[nodiscard]] double duneHeight(const HeightFieldDesc& desc, double x, double z);

// Loads an OBJ through tinyobjloader, triangulated, transformed to world space; computes
// normals when missing and tangents from UVs when present. Throws InputError on broken files,
// NaN/Inf data or indices out of range, naming the file (and the line where known):
// "<file>:<line>: <what>", "<file>: cannot read OBJ file: <reason>" when the file cannot be
// read. Reads the file and calls parseObj.
[[nodiscard]] Mesh loadObj(const std::string& path, const Transform& xf, int material);

// The same as loadObj on a file's bytes held in memory (`name` stands for the file in
// messages). A line ends at LF, CRLF or a lone CR; '#' starts a comment to the end of its line;
// NUL bytes are refused. Limits: 256 MiB of text, 16 million triangles, 16 million each of
// v / vt / vn statements, 48 million vertex references in f / l / p statements. Every index
// tinyobjloader returns is checked against the arrays it returned before any is used, so no
// input can make it read out of bounds.
[[nodiscard]] Mesh parseObj(std::string_view bytes, const std::string& name, const Transform& xf,
                            int material);

// Model matrix of a Transform (M = T * Rz * Ry * Rx * S).
[[nodiscard]] DMat4 modelMatrix(const Transform& xf);

// Fills tangents from positions, normals and uvs (per-triangle UV gradients accumulated per
// vertex, Gram-Schmidt against the normal). Leaves tangents empty when there are no uvs.
void computeTangents(Mesh& mesh);

} // namespace sandref
