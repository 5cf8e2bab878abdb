// The camera of a frame in the matrices the passes use, and the vertex transform.
#pragma once

#include <vector>

#include "sandref/core/types.h"
#include "sandref/mesh/geometry.h"
#include "sandref/scene/scene.h"

namespace sandref {

struct CameraSetup {
    DMat4 view{1.0};        // world -> camera (right-handed, camera looks down -z)
    DMat4 proj{1.0};        // camera -> clip (OpenGL, z_ndc in [-1, 1])
    DMat4 viewProj{1.0};    // world -> clip
    DMat4 invViewProj{1.0}; // clip -> world, unrounded (inverseViewProj<T> gives it per pipeline)
    Vec3 eye{0.0f};
    Vec3 forward{0.0f, 0.0f, -1.0f};
    int width = 0, height = 0;
};

template <typename T>
using Mat4T = glm::mat<4, 4, T, glm::defaultp>;

// The clip -> world inverse in the precision of a pipeline: for float rounded once, the matrix
// of the spec's position reconstruction (§2) that the GL port uploads too; for double as it is.
template <typename T>
[[nodiscard]] Mat4T<T> inverseViewProj(const CameraSetup& cam) {
    return Mat4T<T>(cam.invViewProj);
}

// `jitter` (pixels, x right, y down) moves the image so that each pixel centre sees the point
// `jitter` away from it: the projection is followed by a translation of
// (-2 jitter.x / width, 2 jitter.y / height) in NDC, as supersampling does (passes/samples.h).
[[nodiscard]] CameraSetup makeCameraSetup(const Camera& camera, int width, int height,
                                          DVec2 jitter = DVec2{0.0});

// Clip-space positions of every vertex (computed in double, rounded to float once).
[[nodiscard]] std::vector<Vec4> transformVertices(const Geometry& geo, const CameraSetup& cam);

} // namespace sandref
