// Helpers shared by the height-field and OBJ builders.
#pragma once

#include "sandref/mesh/mesh.h"

namespace sandref::detail {

// Applies a Transform to a mesh built in local space: positions by M, normals by the inverse
// transpose of M's upper 3x3, tangents by M (all renormalised, in double). A mirroring
// transform (det M < 0) flips the tangent handedness and reverses the triangle winding, so
// front faces stay counter-clockwise.
void transformMesh(Mesh& mesh, const Transform& xf);
// The same with the model matrix given (glTF node matrices composed with the scene's).
void transformMesh(Mesh& mesh, const DMat4& m);

// One normal as transformMesh transforms it by the inverse transpose `nm`: renormalised in
// double, +Y where it vanishes.
[[nodiscard]] Vec3 transformNormal(const glm::dmat3& nm, Vec3 n);

// Area-weighted face normals per vertex (sequential in index order), +Y where they vanish: the
// normals of a mesh file that has none.
[[nodiscard]] std::vector<Vec3> faceNormals(const Mesh& mesh);

} // namespace sandref::detail
