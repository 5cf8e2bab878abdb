// What the mesh readers (loadObj, loadGltf) promise about a file they accept
// (include/sandref/mesh/mesh.h), checked by both mesh fuzz targets.
#pragma once

#include <cmath>
#include <cstdint>

#include "check.h"
#include "sandref/mesh/mesh.h"

namespace sandref::fuzz {

inline void checkMesh(const sandref::Mesh& mesh) {
    const std::size_t n = mesh.positions.size();
    require(mesh.triangleCount() > 0 && mesh.indices.size() % 3 == 0, "whole triangles");
    require(mesh.normals.size() == n, "one normal per position");
    require(mesh.uvs.empty() || mesh.uvs.size() == n, "no uvs or one per position");
    require(mesh.tangents.empty() || mesh.tangents.size() == n, "no tangents or one per position");
    for (const std::uint32_t i : mesh.indices) {
        require(i < n, "index within the positions");
    }
    for (std::size_t k = 0; k < n; ++k) {
        const sandref::Vec3& p = mesh.positions[k];
        const sandref::Vec3& nr = mesh.normals[k];
        require(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z), "finite position");
        require(std::isfinite(nr.x) && std::isfinite(nr.y) && std::isfinite(nr.z), "finite normal");
    }
}

} // namespace sandref::fuzz
