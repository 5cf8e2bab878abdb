// libFuzzer target for the OBJ reader: the input is the whole OBJ file.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "check.h"
#include "sandref/core/error.h"
#include "sandref/mesh/mesh.h"

namespace {

// The one place that hands the bytes to the reader: parseObj is loadObj after the file was read.
sandref::Mesh readObj(std::string_view bytes, const sandref::Transform& xf) {
    return sandref::parseObj(bytes, "fuzz.obj", xf, 0);
}

// What loadObj promises about an accepted file (include/sandref/mesh/mesh.h).
void checkMesh(const sandref::Mesh& mesh) {
    using sandref::fuzz::require;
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

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    // A non-trivial transform, so the world-space and tangent code sees scaled, rotated data.
    sandref::Transform xf;
    xf.translate = sandref::DVec3(1.0, -2.0, 0.5);
    xf.rotateDeg = sandref::DVec3(10.0, 20.0, 30.0);
    xf.scale = sandref::DVec3(2.0, 0.5, 1.0);
    try {
        const sandref::Mesh mesh = readObj(bytes, xf);
        checkMesh(mesh);
    } catch (const sandref::InputError&) {
        // The documented answer to bad input; anything else escaping is a finding.
    } catch (const sandref::RenderError&) {
    }
    return 0;
}
