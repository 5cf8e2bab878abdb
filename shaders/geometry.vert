// Geometry pass, vertex stage. The clip position comes from the host, computed in double from
// the double view-projection matrix and rounded to float once (raster spec §2), so the snapped
// window positions, and with them coverage, are the reference's. The other attributes are the
// world-space vertex data of the scene's meshes, interpolated perspective-correctly
// (raster spec §4.4).
layout(location = 0) in vec4 aClip;
layout(location = 1) in vec3 aPosition;
layout(location = 2) in vec3 aNormal;
layout(location = 3) in vec4 aTangent; // xyz = T, w = handedness (0: no UV frame)
layout(location = 4) in vec2 aUv;

out vec3 vPosition;
out vec3 vNormal;
out vec4 vTangent;
out vec2 vUv;

void main() {
    vPosition = aPosition;
    vNormal = aNormal;
    vTangent = aTangent;
    vUv = aUv;
    gl_Position = aClip;
}
