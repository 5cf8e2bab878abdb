// Triangle meshes in world space, ready for the rasterizer.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "sandref/core/types.h"
#include "sandref/scene/scene.h"

namespace sandref {

// A statement of an OBJ file that sandref does not read (`vw`, `cstype`, `usemap`, any unknown
// word): skipped, and counted for `--stats` and one warning line.
struct SkippedStatement {
    std::string statement; // the word, printable ASCII, at most 32 characters ("..." for the
                           // names past the 32nd different one)
    long long count = 0;
    int firstLine = 0;
};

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
    std::vector<SkippedStatement> skipped; // an OBJ file's, in order of first appearance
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
// normals when missing and tangents from UVs when present. Normals are renormalised (in double)
// and transformed, except that under the identity transform a normal already unit to float
// precision (|n.n - 1| <= 2^-22) is kept as written, bit for bit. Throws InputError on broken
// files, NaN/Inf data or indices out of range, naming the file (and the line where known):
// "<file>:<line>: <what>", "<file>: cannot read OBJ file: <reason>" when the file cannot be
// read. Statements sandref does not read are skipped (Mesh::skipped), whatever they hold;
// malformed v, vt, vn, f, l or p statements are errors. Reads the file and calls parseObj.
[[nodiscard]] Mesh loadObj(const std::string& path, const Transform& xf, int material);

// The same as loadObj on a file's bytes held in memory (`name` stands for the file in
// messages). A line ends at LF, CRLF or a lone CR; '#' starts a comment to the end of its line;
// NUL bytes are refused. Limits: 256 MiB of text, 16 million triangles, 16 million each of
// v / vt / vn statements, 48 million vertex references in f / l / p statements. Every index
// tinyobjloader returns is checked against the arrays it returned before any is used, so no
// input can make it read out of bounds.
[[nodiscard]] Mesh parseObj(std::string_view bytes, const std::string& name, const Transform& xf,
                            int material);

// Loads a glTF 2.0 file (.gltf, buffers embedded or beside it, or .glb) through tinygltf: every
// triangle primitive of the nodes of the default scene (of every mesh when the file has no
// scene), each transformed by its node's world matrix and then by `xf`, concatenated in node
// order into one mesh. Where the combined matrix is the identity the stored positions, normals,
// tangents and uvs are kept bit for bit (so a file `sandref export-mesh` wrote renders exactly
// as the scene it came from); otherwise as transformMesh does for OBJ. Attributes read:
// POSITION, NORMAL (unit length within 1e-3; area-weighted face normals where absent),
// TEXCOORD_0 (stored as is: sandref's v points up, docs/export.md), TANGENT (kept only when
// every primitive has one; otherwise the tangents are computed where a material needs them).
// All must be FLOAT accessors (not normalized, not sparse). glTF materials, images, skins and
// morph targets are ignored (the material comes from the scene). Throws InputError
// "<file>: <place>: <what>" naming the accessor or node, e.g.
// "<file>: meshes[0].primitives[0].attributes.NORMAL (accessor 2): expected VEC3 of FLOAT, ...".
[[nodiscard]] Mesh loadGltf(const std::string& path, const Transform& xf, int material);

// The same on a file's bytes (GLB when they start with "glTF", else glTF JSON); external
// buffers are looked up in baseDir. Limits: 256 MiB per file, 16 million vertices and
// triangles, node hierarchies 64 deep and 100000 node instances.
[[nodiscard]] Mesh parseGltf(std::string_view bytes, const std::string& name,
                             const std::string& baseDir, const Transform& xf, int material);

// Model matrix of a Transform (M = T * Rz * Ry * Rx * S).
[[nodiscard]] DMat4 modelMatrix(const Transform& xf);

// Fills tangents from positions, normals and uvs (per-triangle UV gradients accumulated per
// vertex, Gram-Schmidt against the normal). Leaves tangents empty when there are no uvs.
void computeTangents(Mesh& mesh);

} // namespace sandref
