// Helpers shared by the height-field and OBJ builders.
#pragma once

#include "sandref/mesh/mesh.h"

namespace sandref::detail {

// Applies a Transform to a mesh built in local space: positions by M, normals by the inverse
// transpose of M's upper 3x3, tangents by M (all renormalised, in double). A mirroring
// transform (det M < 0) flips the tangent handedness and reverses the triangle winding, so
// front faces stay counter-clockwise.
void transformMesh(Mesh& mesh, const Transform& xf);

} // namespace sandref::detail
